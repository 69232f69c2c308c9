#include "fluid/linear/banded_cholesky.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace bedmix::fluid::linear {
namespace {
constexpr std::size_t simd_width = 8;  // doubles per AVX-512 vector; a multiple of narrower ones
std::size_t round_up(std::size_t v) { return (v + simd_width - 1) / simd_width * simd_width; }
constexpr std::size_t pad = simd_width;  // zeros before row 0 of rows_ (the blocked backward solve reads 3 back)

// The two triangular solves on y in place (y[-width..-1] and y[n..n + width] zero), with the
// factor stored as T (double, or float for the single-precision copy; the arithmetic is double).
constexpr double wide(double v) { return v; }
constexpr double wide(float v) { return static_cast<double>(v); }

template <class T>
void solve_in_place(const T* const base, const T* const rows_storage, const double* const ip, std::size_t n_,
                    std::size_t width_, std::size_t stride_, double* const y) {
  // L y = b, four columns at a time: the four unknowns of a block are resolved in registers, then
  // the rest of the band is updated in one sweep with all four columns (a quarter of the loads and
  // stores of y that column-by-column updates make; the reads past a column's band hit its zero
  // padding). The tail of fewer than four columns goes column by column.
  std::size_t j = 0;
  for (; j + 4 <= n_; j += 4) {
    const T* __restrict c0 = base + j * stride_;
    const T* __restrict c1 = c0 + stride_;
    const T* __restrict c2 = c1 + stride_;
    const T* __restrict c3 = c2 + stride_;
    const double v0 = y[j] * ip[j];
    const double v1 = (y[j + 1] - wide(c0[0]) * v0) * ip[j + 1];
    const double v2 = (y[j + 2] - wide(c0[1]) * v0 - wide(c1[0]) * v1) * ip[j + 2];
    const double v3 = (y[j + 3] - wide(c0[2]) * v0 - wide(c1[1]) * v1 - wide(c2[0]) * v2) * ip[j + 3];
    y[j] = v0;
    y[j + 1] = v1;
    y[j + 2] = v2;
    y[j + 3] = v3;
    double* __restrict rest = y + j + 4;
#pragma omp simd
    for (std::size_t t = 0; t < width_; ++t) rest[t] -= wide(c0[t + 3]) * v0 + wide(c1[t + 2]) * v1 + wide(c2[t + 1]) * v2 + wide(c3[t]) * v3;
  }
  for (; j < n_; ++j) {
    const double v = y[j] * ip[j];
    y[j] = v;
    const T* __restrict col = base + j * stride_;
    double* __restrict rest = y + j + 1;
#pragma omp simd
    for (std::size_t t = 0; t < width_; ++t) rest[t] -= wide(col[t]) * v;
  }
  // L^T x = y, four rows of L (columns of L^T) at a time from the last, as above; row r of L is
  // rows_[pad + r * stride_ + u] = L(r, r - width_ + u), zero for u < 0 (the leading padding).
  const T* const rows = rows_storage + pad;
  j = n_;
  for (; j >= 4; j -= 4) {
    const std::size_t r = j - 1;  // rows r, r-1, r-2, r-3
    const T* __restrict w0 = rows + r * stride_;
    const T* __restrict w1 = w0 - stride_;
    const T* __restrict w2 = w1 - stride_;
    const T* __restrict w3 = w2 - stride_;
    const std::size_t last = width_ - 1;  // w_k[last] = L(r - k, r - k - 1)
    const double v0 = y[r] * ip[r];
    const double v1 = (y[r - 1] - wide(w0[last]) * v0) * ip[r - 1];
    const double v2 = (y[r - 2] - wide(w0[last - 1]) * v0 - wide(w1[last]) * v1) * ip[r - 2];
    const double v3 = (y[r - 3] - wide(w0[last - 2]) * v0 - wide(w1[last - 1]) * v1 - wide(w2[last]) * v2) * ip[r - 3];
    y[r] = v0;
    y[r - 1] = v1;
    y[r - 2] = v2;
    y[r - 3] = v3;
    // y[r - 3 - width_ + s] for s = 0..width_-1, i.e. the rows of x below the block: L(r - k, i)
    // = w_k[i - r + k + width_] = w_k[s - 3 + k].
    double* __restrict rest = y + r - 3 - width_;
#pragma omp simd
    for (std::size_t s = 0; s < width_; ++s) rest[s] -= wide(w0[s - 3]) * v0 + wide(w1[s - 2]) * v1 + wide(w2[s - 1]) * v2 + wide(w3[s]) * v3;
  }
  for (; j-- > 0;) {
    const double v = y[j] * ip[j];
    y[j] = v;
    const T* __restrict row = rows + j * stride_;
    double* __restrict rest = y + j - width_;
#pragma omp simd
    for (std::size_t u = 0; u < width_; ++u) rest[u] -= wide(row[u]) * v;
  }
}
}  // namespace

BandedCholesky::BandedCholesky(std::size_t n, std::size_t bandwidth)
    : n_(n),
      b_(std::min(bandwidth, n > 0 ? n - 1 : 0)),
      width_(round_up(b_)),
      stride_(round_up(b_ + 11)),  // the blocked loops read up to b + 10 past a column start
      diagonal_(n, 0.0),
      inverse_pivot_(n, 0.0),
      below_(n * stride_, 0.0),
      rows_(n * stride_ + pad, 0.0),
      work_(n + 2 * width_ + 1, 0.0) {}

void BandedCholesky::keep_single_precision_copy(bool keep) {
  single_ = keep;
  below_single_.assign(keep ? below_.size() : 0, 0.0f);
  rows_single_.assign(keep ? rows_.size() : 0, 0.0f);
}

void BandedCholesky::clear() {
  std::fill(diagonal_.begin(), diagonal_.end(), 0.0);
  std::fill(below_.begin(), below_.end(), 0.0);
  factorized_ = false;
}

bool BandedCholesky::factorize() {
  factorized_ = false;
  double* const base = below_.data();
  // Column c of L from its updated column of A: the pivot, the scaling, and the copy into the rows
  // of L (a sliding window of b rows, in cache, rather than a pass over the whole factor after).
  const auto finish_column = [&](std::size_t c) {
    if (!(diagonal_[c] > 0.0)) return false;
    const double pivot = std::sqrt(diagonal_[c]);
    diagonal_[c] = pivot;
    const double inv = 1.0 / pivot;
    inverse_pivot_[c] = inv;
    double* __restrict col = base + c * stride_;  // col[t] = A(c + 1 + t, c), then L(c + 1 + t, c)
#pragma omp simd
    for (std::size_t t = 0; t < width_; ++t) col[t] *= inv;
    const std::size_t m = std::min(b_, n_ - 1 - c);
    for (std::size_t t = 0; t < m; ++t) rows_[(c + 1 + t) * stride_ + pad + (width_ - 1 - t)] = col[t];
    return true;
  };
  // Rank-one update of columns c + first .. c + last by L(., c):
  // A(c + k + 1 + t, c + k) -= L(c + k + 1 + t, c) L(c + k, c) = col[k + t] col[k - 1].
  const auto update_from = [&](std::size_t c, std::size_t first, std::size_t last) {
    const double* const col = base + c * stride_;
    for (std::size_t k = first; k <= last; ++k) {
      const double l_k = col[k - 1];
      if (l_k == 0.0) continue;
      diagonal_[c + k] -= l_k * l_k;
      double* __restrict target = base + (c + k) * stride_;
      const double* __restrict source = col + k;
      const std::size_t length = round_up(b_ - k);  // entries t >= b - k of source are zero
#pragma omp simd
      for (std::size_t t = 0; t < length; ++t) target[t] -= source[t] * l_k;
    }
  };
  // Four columns j..j+3 at a time (right-looking, blocked): each is finished and updates the
  // others of its block; then the columns below the block get one rank-four update, so each of
  // them is loaded and stored once per block rather than four times.
  std::size_t j = 0;
  for (; j + 4 <= n_; j += 4) {
    for (std::size_t q = 0; q < 4; ++q) {
      if (!finish_column(j + q)) return false;
      update_from(j + q, 1, std::min(3 - q, b_));
    }
    const double* __restrict c0 = base + j * stride_;
    const double* __restrict c1 = c0 + stride_;
    const double* __restrict c2 = c1 + stride_;
    const double* __restrict c3 = c2 + stride_;
    // Column j + 4 + k gets L(j + 4 + k + 1 + t, j + q) L(j + 4 + k, j + q) summed over q, with
    // L(j + 4 + k, j + q) = c_q[3 + k - q] and L(j + 5 + k + t, j + q) = c_q[4 + k + t - q]
    // (zero past the band: the reads end at entry b + 9, inside the column's padded stride).
    const std::size_t columns = std::min(b_, n_ - j - 4);
    for (std::size_t k = 0; k < columns; ++k) {
      const double l0 = c0[3 + k], l1 = c1[2 + k], l2 = c2[1 + k], l3 = c3[k];
      diagonal_[j + 4 + k] -= l0 * l0 + l1 * l1 + l2 * l2 + l3 * l3;
      double* __restrict target = base + (j + 4 + k) * stride_;
      const double* __restrict s0 = c0 + 4 + k;
      const double* __restrict s1 = c1 + 3 + k;
      const double* __restrict s2 = c2 + 2 + k;
      const double* __restrict s3 = c3 + 1 + k;
      const std::size_t length = round_up(b_ - 1 - k);  // c3 (the longest reach) is zero past it
#pragma omp simd
      for (std::size_t t = 0; t < length; ++t) target[t] -= s0[t] * l0 + s1[t] * l1 + s2[t] * l2 + s3[t] * l3;
    }
  }
  for (; j < n_; ++j) {
    if (!finish_column(j)) return false;
    update_from(j, 1, std::min(b_, n_ - 1 - j));
  }
  if (single_) {
    std::copy(below_.begin(), below_.end(), below_single_.begin());
    std::copy(rows_.begin(), rows_.end(), rows_single_.begin());
  }
  factorized_ = true;
  return true;
}

void BandedCholesky::solve(std::span<const double> b, std::span<double> x) const {
  double* const y = work_.data() + width_;
  std::copy(b.begin(), b.end(), y);
  solve_in_place(below_.data(), rows_.data(), inverse_pivot_.data(), n_, width_, stride_, y);
  std::copy(y, y + n_, x.begin());
}

void BandedCholesky::solve_single(std::span<const double> b, std::span<double> x) const {
  assert(single_ && factorized_);
  double* const y = work_.data() + width_;
  std::copy(b.begin(), b.end(), y);
  solve_in_place(below_single_.data(), rows_single_.data(), inverse_pivot_.data(), n_, width_, stride_, y);
  std::copy(y, y + n_, x.begin());
}

}  // namespace bedmix::fluid::linear
