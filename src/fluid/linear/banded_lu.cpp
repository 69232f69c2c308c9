#include "fluid/linear/banded_lu.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace bedmix::fluid::linear {

BandedLU::BandedLU(std::size_t n, std::size_t half_bandwidth)
    : n_(n),
      b_(std::min(half_bandwidth, n > 0 ? n - 1 : 0)),
      upper_((b_ + 7) / 8 * 8),
      w_(b_ + 1 + upper_),
      band_(n * w_, 0.0),
      inverse_pivot_(n, 0.0) {}

void BandedLU::clear() { std::fill(band_.begin(), band_.end(), 0.0); }

bool BandedLU::factorize() {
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
    inverse_pivot_[k] = inv;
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

void BandedLU::solve(std::span<const double> r, std::span<double> x) const {
  const std::size_t n = n_, b = b_, w = w_, upper = upper_;
  const double* band = band_.data();
  if (b < latest) {  // too narrow for the split below: plain substitutions
    if (x.data() != r.data()) std::copy(r.begin(), r.end(), x.begin());
    for (std::size_t i = 0; i < n; ++i) {  // L y = r (unit lower triangle)
      const std::size_t first = i > b ? i - b : 0;
      const double* row = band + i * w + (first + b - i);
      double s = x[i];
      for (std::size_t j = first; j < i; ++j) s -= row[j - first] * x[j];
      x[i] = s;
    }
    for (std::size_t i = n; i-- > 0;) {  // U x = y
      const std::size_t last = std::min(n - 1, i + b);
      const double* row = band + i * w + b;
      double s = x[i];
      for (std::size_t j = i + 1; j <= last; ++j) s -= row[j - i] * x[j];
      x[i] = s * inverse_pivot_[i];
    }
    return;
  }
  // The unknowns with b zeros before and `upper` zeros after them, so that every row's dot product
  // runs over its whole slot range: the slots of columns outside 0 .. n-1 hold zeros.
  work_.assign(b + n + upper, 0.0);
  double* v = work_.data() + b;
  // A row's dot product splits in two: the columns solved at least `latest` rows earlier, read
  // from memory in 8-wide blocks (independent of the rows just solved, so consecutive rows
  // overlap), and the `latest` most recent ones, held in registers; the chain from one row to the
  // next is then one multiply-add (and one multiply by the stored inverse pivot going up), not a
  // serial dot product of b terms through a just-written memory location.
  auto far_sum = [](const double* row, const double* col, std::size_t count) {
    std::array<double, 8> acc{};
    std::size_t s = 0;
    for (; s + 8 <= count; s += 8)
      for (std::size_t u = 0; u < 8; ++u) acc[u] += row[s + u] * col[s + u];
    double t = ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7]));
    for (; s < count; ++s) t += row[s] * col[s];
    return t;
  };
  static_assert(latest == 4);
  // L y = r: row i's slots 0 .. b-1 are the columns i-b .. i-1
  double y1 = 0.0, y2 = 0.0, y3 = 0.0, y4 = 0.0;  // y(i-1) .. y(i-4)
  for (std::size_t i = 0; i < n; ++i) {
    const double* row = band + i * w;
    double t = r[i] - far_sum(row, v + i - b, b - latest);
    t -= row[b - 4] * y4 + row[b - 3] * y3 + row[b - 2] * y2;
    t -= row[b - 1] * y1;
    v[i] = t;
    y4 = y3;
    y3 = y2;
    y2 = y1;
    y1 = t;
  }
  // U x = y: row i's slots b, b+1, ..., b+upper are the columns i, i+1, ..., i+upper
  double x1 = 0.0, x2 = 0.0, x3 = 0.0, x4 = 0.0;  // x(i+1) .. x(i+4)
  for (std::size_t i = n; i-- > 0;) {
    const double* row = band + i * w + b;
    double t = v[i] - far_sum(row + 1 + latest, v + i + 1 + latest, upper - latest);
    t -= row[4] * x4 + row[3] * x3 + row[2] * x2;
    t -= row[1] * x1;
    t *= inverse_pivot_[i];
    v[i] = t;
    x4 = x3;
    x3 = x2;
    x2 = x1;
    x1 = t;
  }
  std::copy(v, v + n, x.begin());
}

}  // namespace bedmix::fluid::linear
