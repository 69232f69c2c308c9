#pragma once
// Cholesky factorisation A = L L^T of a symmetric positive definite band matrix, for the gas
// solver's pressure-correction system on a structured grid. With the cells numbered along the
// shortest axes first, the 5- or 7-point matrix has bandwidth b = nx (2D) or nx ny (3D) and the
// factor has no fill outside the band: the factorisation is n b^2 / 2 multiply-adds, a solve 2 n b
// (Golub & Van Loan, Matrix Computations, 4th ed., section 4.3.5, right-looking form).
// Storage: the diagonal, and per column j the entries below it, A(j+1+t, j) for t = 0..b-1,
// zero-padded to a multiple of 8 and beyond, so that every inner loop runs over whole SIMD
// vectors (the padding stays zero and adds nothing). On the paper's 20 x 120 grid this is several
// times faster than a general sparse factor (bench/results/fluid.md).
#include <cassert>
#include <cstddef>
#include <span>
#include <vector>

namespace bedmix::fluid::linear {

class BandedCholesky {
 public:
  BandedCholesky() = default;
  /// An n x n matrix whose entries (i, j) are zero for |i - j| > bandwidth; all entries zero.
  BandedCholesky(std::size_t n, std::size_t bandwidth);

  std::size_t size() const { return n_; }
  std::size_t bandwidth() const { return b_; }

  /// Sets every entry to zero (keeps the storage) and marks the matrix as not factorised.
  void clear();
  /// A(i, j) += value for i >= j, i - j <= bandwidth (the lower triangle only; A is symmetric).
  void add_lower(std::size_t i, std::size_t j, double value) {
    assert(i < n_ && i >= j && i - j <= b_);
    if (i == j)
      diagonal_[j] += value;
    else
      below_[j * stride_ + (i - j - 1)] += value;
  }
  /// A(i, j) before factorize(), L(i, j) after (i >= j).
  double lower(std::size_t i, std::size_t j) const {
    assert(i < n_ && i >= j && i - j <= b_);
    return i == j ? diagonal_[j] : below_[j * stride_ + (i - j - 1)];
  }

  /// Overwrites the stored matrix by its factor L. Returns false (and marks the matrix as not
  /// factorised) if a pivot is not positive, i.e. the matrix is not positive definite.
  bool factorize();
  bool factorized() const { return factorized_; }
  /// x = A^-1 b with the factor (x may alias b).
  void solve(std::span<const double> b, std::span<double> x) const;

  /// Keep a single-precision copy of the factor, written by every factorize(), for
  /// solve_single(): half the memory traffic of solve() (the solves stream the whole factor: on
  /// 10 x 10 x 60 it is 2 x 5.8 MB in double), with the factor's entries rounded to float (relative
  /// 6e-8) and the arithmetic in double. For a preconditioner, not for a direct solve.
  void keep_single_precision_copy(bool keep);
  bool has_single_precision_copy() const { return single_; }
  /// x ~ A^-1 b with the single-precision copy (x may alias b).
  void solve_single(std::span<const double> b, std::span<double> x) const;

 private:
  std::size_t n_ = 0, b_ = 0;
  std::size_t width_ = 0;   // b rounded up to a multiple of 8
  std::size_t stride_ = 0;  // per column: b + 11 rounded up to 8 (room for the padded reads, >= width_ + 4)
  std::vector<double> diagonal_;  // A(j, j), then L(j, j)
  std::vector<double> inverse_pivot_;  // 1 / L(j, j)
  std::vector<double> below_;  // column j at j * stride_
  // Row j of L left of the diagonal, L(j, j - width_ + u) at 8 + j * stride_ + u (zero outside
  // the band, and zero for u = -8..-1, read by the blocked backward solve: the padding of the
  // row before, or the 8 leading zeros):
  // the backward solve then runs as contiguous updates too, not as dot products whose sums wait
  // for the previous row (measured 2x faster solves on 20 x 120).
  std::vector<double> rows_;
  std::vector<float> below_single_, rows_single_;  // keep_single_precision_copy
  bool single_ = false;
  mutable std::vector<double> work_;  // the solution, zero-padded by width_ on both sides
  bool factorized_ = false;
};

}  // namespace bedmix::fluid::linear
