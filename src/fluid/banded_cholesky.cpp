#include "fluid/banded_cholesky.hpp"

#include <algorithm>
#include <cmath>

namespace bedmix::fluid {
namespace {
constexpr std::size_t simd_width = 8;  // doubles per AVX-512 vector; a multiple of narrower ones
std::size_t round_up(std::size_t v) { return (v + simd_width - 1) / simd_width * simd_width; }
}  // namespace

BandedCholesky::BandedCholesky(std::size_t n, std::size_t bandwidth)
    : n_(n),
      b_(std::min(bandwidth, n > 0 ? n - 1 : 0)),
      width_(round_up(b_)),
      stride_(width_ + simd_width),
      diagonal_(n, 0.0),
      inverse_pivot_(n, 0.0),
      below_(n * stride_, 0.0),
      rows_(n * width_, 0.0),
      work_(n + 2 * width_ + 1, 0.0) {}

void BandedCholesky::clear() {
  std::fill(diagonal_.begin(), diagonal_.end(), 0.0);
  std::fill(below_.begin(), below_.end(), 0.0);
  factorized_ = false;
}

bool BandedCholesky::factorize() {
  factorized_ = false;
  double* const base = below_.data();
  for (std::size_t j = 0; j < n_; ++j) {
    if (!(diagonal_[j] > 0.0)) return false;
    const double pivot = std::sqrt(diagonal_[j]);
    diagonal_[j] = pivot;
    const double inv = 1.0 / pivot;
    inverse_pivot_[j] = inv;
    double* __restrict col = base + j * stride_;  // col[t] = A(j + 1 + t, j)
#pragma omp simd
    for (std::size_t t = 0; t < width_; ++t) col[t] *= inv;
    // Column j of L is final: copy it into the rows of L (a sliding window of b rows, in cache,
    // rather than a pass over the whole factor afterwards).
    const std::size_t m = std::min(b_, n_ - 1 - j);
    for (std::size_t t = 0; t < m; ++t) rows_[(j + 1 + t) * width_ + (width_ - 1 - t)] = col[t];
    // Rank-one update of the trailing band with L(j + k, j) = col[k - 1]:
    // A(j + k + 1 + t, j + k) -= L(j + k + 1 + t, j) L(j + k, j) = col[k + t] col[k - 1].
    for (std::size_t k = 1; k <= m; ++k) {
      const double l_k = col[k - 1];
      if (l_k == 0.0) continue;
      diagonal_[j + k] -= l_k * l_k;
      double* __restrict target = base + (j + k) * stride_;
      const double* __restrict source = col + k;
      const std::size_t length = round_up(b_ - k);  // entries t >= b - k of source are zero
#pragma omp simd
      for (std::size_t t = 0; t < length; ++t) target[t] -= source[t] * l_k;
    }
  }
  factorized_ = true;
  return true;
}

void BandedCholesky::solve(std::span<const double> b, std::span<double> x) const {
  double* const y = work_.data() + width_;  // y[-width_..-1] and y[n..] stay zero
  std::copy(b.begin(), b.end(), y);
  const double* const base = below_.data();
  for (std::size_t j = 0; j < n_; ++j) {  // L y = b, column by column
    const double v = y[j] * inverse_pivot_[j];
    y[j] = v;
    const double* __restrict col = base + j * stride_;
    double* __restrict rest = y + j + 1;
#pragma omp simd
    for (std::size_t t = 0; t < width_; ++t) rest[t] -= col[t] * v;
  }
  const double* const rows = rows_.data();
  for (std::size_t j = n_; j-- > 0;) {  // L^T x = y, row by row of L (the columns of L^T)
    const double v = y[j] * inverse_pivot_[j];
    y[j] = v;
    const double* __restrict row = rows + j * width_;
    double* __restrict rest = y + j - width_;
#pragma omp simd
    for (std::size_t u = 0; u < width_; ++u) rest[u] -= row[u] * v;
  }
  std::copy(y, y + n_, x.begin());
}

}  // namespace bedmix::fluid
