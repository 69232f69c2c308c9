#pragma once
// Direct solver for the banded, non-symmetric matrix of the two-fluid solver's granular
// temperature (the symmetric positive definite pressure matrix uses banded_cholesky.hpp). On the
// structured grid with cell index i + nx (j + ny k) every cell couples only to cells within nx ny
// places of its own, so the matrix is banded with half-bandwidth b = nx ny (2D x-z: nx). Gaussian
// elimination inside the band costs about n b^2 operations without fill outside it
// (Golub & Van Loan, Matrix Computations, 4th ed., section 4.3), which for the paper's 20 x 120
// grid is a fraction of a general sparse factorisation, is exact (to round-off) and depends on
// nothing but the matrix (so a run resumed from a checkpoint repeats a straight run bit for bit).
#include <cstddef>
#include <span>
#include <vector>

namespace bedmix::fluid::linear {

/// A square matrix with half-bandwidth `b` (entry (i, j) is zero for |i - j| > b), stored by rows:
/// row i holds columns i - b .. i + u with u = b rounded up to a multiple of 8 (the slots beyond
/// i + b stay zero), so that the elimination updates whole 8-wide blocks without a remainder
/// loop. add() accumulates entries; factorize() then solve() solves A x = r by
/// LU without pivoting, which is stable for the diagonally dominant matrices the solver assembles
/// (GVL 4.3.5; the granular-temperature matrix is strictly diagonally dominant by rows).
class BandedLU {
 public:
  BandedLU() = default;
  BandedLU(std::size_t n, std::size_t half_bandwidth);

  std::size_t size() const { return n_; }
  std::size_t half_bandwidth() const { return b_; }
  /// Sets every entry to zero (keeps the shape).
  void clear();
  /// A(i, j) += value; |i - j| <= half_bandwidth().
  void add(std::size_t i, std::size_t j, double value) { band_[i * w_ + (j + b_ - i)] += value; }
  double get(std::size_t i, std::size_t j) const { return band_[i * w_ + (j + b_ - i)]; }

  /// LU factorisation in place (A is overwritten). Returns false at a zero or non-finite pivot.
  bool factorize();
  /// x = A^-1 r with the factors (r and x may be the same span). Not safe to call concurrently
  /// on one matrix (it uses the matrix's workspace).
  void solve(std::span<const double> r, std::span<double> x) const;


 private:
  std::size_t n_ = 0, b_ = 0;
  std::size_t upper_ = 0;  // b rounded up to a multiple of 8
  std::size_t w_ = 1;      // slots per row, b + 1 + upper_
  std::vector<double> band_;
  std::vector<double> inverse_pivot_;  // 1 / U(k, k), written by factorize()
  static constexpr std::size_t latest = 4;  // unknowns the solve keeps in registers
  mutable std::vector<double> work_;   // solve()'s padded unknowns (solve is not reentrant)
};

}  // namespace bedmix::fluid::linear
