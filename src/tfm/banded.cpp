#include "tfm/banded.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace bedmix::tfm {

BandedMatrix::BandedMatrix(std::size_t n, std::size_t half_bandwidth)
    : n_(n),
      b_(std::min(half_bandwidth, n > 0 ? n - 1 : 0)),
      upper_((b_ + 7) / 8 * 8),
      w_(b_ + 1 + upper_),
      band_(n * w_, 0.0) {}

void BandedMatrix::clear() { std::fill(band_.begin(), band_.end(), 0.0); }

bool BandedMatrix::factorize() {
  // Row k is the pivot row; rows k+1 .. k+b lose their entries in column k. Row i's slot for
  // column j is i w + (j + b - i), so row k's columns k .. k+b and row i's same columns are both
  // contiguous. The update runs over columns k+1 .. k+upper: beyond k+b (or the last column) the
  // pivot row holds zeros, which change nothing (row i's slots reach column i + upper >= k+upper).
  const std::size_t n = n_, b = b_, w = w_, upper = upper_;  // locals: the stores below cannot change them
  double* band = band_.data();
  for (std::size_t k = 0; k < n; ++k) {
    const double* pivot_row = band + k * w + b + 1;  // (k, k+1), (k, k+2), ...
    const double pivot = pivot_row[-1];
    if (!(std::abs(pivot) > 0.0) || !std::isfinite(pivot)) return false;
    const std::size_t last = std::min(n - 1, k + b);
    const double inv = 1.0 / pivot;
    for (std::size_t i = k + 1; i <= last; ++i) {
      double* row = band + i * w + (k + b - i);  // (i, k), (i, k+1), ...
      const double l = row[0] * inv;
      row[0] = l;
      if (l == 0.0) continue;
      for (std::size_t block = 0; block < upper; block += 8) {
        // all loads before the stores: the rows share one array, and this order lets the
        // compiler use vector loads and stores without proving that they do not overlap
        std::array<double, 8> updated;
        for (std::size_t u = 0; u < 8; ++u) updated[u] = row[1 + block + u] - l * pivot_row[block + u];
        std::copy(updated.begin(), updated.end(), row + 1 + block);
      }
    }
  }
  return true;
}

void BandedMatrix::solve(std::span<const double> r, std::span<double> x) const {
  if (x.data() != r.data()) std::copy(r.begin(), r.end(), x.begin());
  // L y = r (unit lower triangle)
  for (std::size_t i = 0; i < n_; ++i) {
    const std::size_t first = i > b_ ? i - b_ : 0;
    const double* row = &band_[i * w_ + (first + b_ - i)];
    double s = x[i];
    for (std::size_t j = first; j < i; ++j) s -= row[j - first] * x[j];
    x[i] = s;
  }
  // U x = y
  for (std::size_t i = n_; i-- > 0;) {
    const std::size_t last = std::min(n_ - 1, i + b_);
    const double* row = &band_[i * w_ + b_];
    double s = x[i];
    for (std::size_t j = i + 1; j <= last; ++j) s -= row[j - i] * x[j];
    x[i] = s / row[0];
  }
}

}  // namespace bedmix::tfm
