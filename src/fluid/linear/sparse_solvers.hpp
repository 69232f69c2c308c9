#pragma once
// The sparse linear solvers of the gas solver's pressure correction (fluid/pressure_correction.hpp)
// and the two-fluid model's solids fraction (tfm/two_fluid.cpp), behind one interface: compute(A)
// (or analyse and factorise) once per matrix, then solve(b, x), which reports iterations, relative
// residual |A x - b| / |b| and success the same way for every solver. Eigen's solvers inside; the
// band factors (banded_cholesky.hpp, banded_lu.hpp) are used directly where the matrix is
// assembled in band storage.
//
// The member functions are compiled once, in sparse_solvers.cpp, with EIGEN_DONT_PARALLELIZE: Eigen
// would spread the sparse products of these small systems over OpenMP threads, while the solvers
// parallelise their own loops (GasSolverSettings::threads, TwoFluidSettings::threads).
#include <Eigen/IterativeLinearSolvers>
#include <Eigen/OrderingMethods>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <Eigen/SparseLU>
#include <string>

#include "fluid/linear/banded_cholesky.hpp"

namespace bedmix::fluid::linear {

using SparseMatrix = Eigen::SparseMatrix<double>;  // column-major: what the factorisations take
using Vector = Eigen::VectorXd;

/// What one solve did.
struct SolveReport {
  int iterations = 0;              ///< 1 for a direct solve
  double relative_residual = 0.0;  ///< |A x - b| / |b| (the iterative solvers' own estimate)
  bool success = true;             ///< converged to the tolerance (iterative) or factorised (direct)
};

/// A preconditioner for Eigen's ConjugateGradient that applies a Cholesky factor computed for an
/// earlier (nearby) matrix: a sparse LDL^T or a band factor (its single-precision copy if it keeps
/// one). It holds a pointer to the factor, which its owner keeps.
class LaggedFactor {
 public:
  using Ldlt = Eigen::SimplicialLDLT<SparseMatrix, Eigen::Lower, Eigen::AMDOrdering<int>>;
  LaggedFactor() = default;
  template <class M>
  explicit LaggedFactor(const M&) {}
  template <class M>
  LaggedFactor& analyzePattern(const M&) { return *this; }
  template <class M>
  LaggedFactor& factorize(const M&) { return *this; }
  template <class M>
  LaggedFactor& compute(const M&) { return *this; }
  template <class R>
  Vector solve(const Eigen::MatrixBase<R>& r) const {
    if (ldlt_) return ldlt_->solve(r);
    Vector x = r;
    const std::span<double> v{x.data(), static_cast<std::size_t>(x.size())};
    if (band_->has_single_precision_copy())
      band_->solve_single(v, v);
    else
      band_->solve(v, v);
    return x;
  }
  Eigen::ComputationInfo info() const { return Eigen::Success; }
  void use(const Ldlt* factor) { ldlt_ = factor; band_ = nullptr; }
  void use(const BandedCholesky* factor) { band_ = factor; ldlt_ = nullptr; }

 private:
  const Ldlt* ldlt_ = nullptr;
  const BandedCholesky* band_ = nullptr;
};

/// Eigen's preconditioned Krylov solvers with one interface.
template <class EigenSolver>
class Iterative {
 public:
  void set_tolerance(double tolerance) { solver_.setTolerance(tolerance); }
  void set_max_iterations(int iterations) { solver_.setMaxIterations(iterations); }
  /// Builds the preconditioner of `a` (a is referenced, not copied: keep it alive and unchanged).
  void compute(const SparseMatrix& a);
  /// x = A^-1 b from x = 0.
  SolveReport solve(const Vector& b, Vector& x);
  /// x = A^-1 b from the initial guess.
  SolveReport solve_with_guess(const Vector& b, const Vector& guess, Vector& x);
  /// The preconditioner (e.g. to point a LaggedFactor at its factor after compute()).
  auto& preconditioner() { return solver_.preconditioner(); }

 private:
  EigenSolver solver_;
};

/// CG with an incomplete Cholesky factor in natural ordering (on a structured grid it makes a
/// better incomplete factor than AMD); the matrix symmetric, both triangles stored.
using ConjugateGradientIchol =
    Iterative<Eigen::ConjugateGradient<SparseMatrix, Eigen::Lower | Eigen::Upper,
                                       Eigen::IncompleteCholesky<double, Eigen::Lower, Eigen::NaturalOrdering<int>>>>;
/// CG preconditioned by an earlier matrix's factor (LaggedFactor).
using ConjugateGradientLagged = Iterative<Eigen::ConjugateGradient<SparseMatrix, Eigen::Lower | Eigen::Upper, LaggedFactor>>;
/// BiCGSTAB with an incomplete LU (threshold) factor.
using BiCgStabIlut = Iterative<Eigen::BiCGSTAB<SparseMatrix, Eigen::IncompleteLUT<double>>>;
/// BiCGSTAB with the diagonal (Jacobi) preconditioner.
using BiCgStabJacobi = Iterative<Eigen::BiCGSTAB<SparseMatrix, Eigen::DiagonalPreconditioner<double>>>;

extern template class Iterative<Eigen::ConjugateGradient<SparseMatrix, Eigen::Lower | Eigen::Upper,
                                                         Eigen::IncompleteCholesky<double, Eigen::Lower, Eigen::NaturalOrdering<int>>>>;
extern template class Iterative<Eigen::ConjugateGradient<SparseMatrix, Eigen::Lower | Eigen::Upper, LaggedFactor>>;
extern template class Iterative<Eigen::BiCGSTAB<SparseMatrix, Eigen::IncompleteLUT<double>>>;
extern template class Iterative<Eigen::BiCGSTAB<SparseMatrix, Eigen::DiagonalPreconditioner<double>>>;

/// Eigen's sparse direct factorisations with one interface: the pattern analysed at the first
/// factorize() (the matrices keep their pattern from step to step; reset_pattern() if not).
/// solve() reports the residual it leaves: |A x - b| / |b| with the matrix last factorised.
template <class EigenFactor>
class Direct {
 public:
  /// Analyses the pattern (the first time) and factorises `a` (referenced until the next call).
  /// False if the factorisation failed.
  bool factorize(const SparseMatrix& a);
  /// Analyses the pattern again at the next factorize().
  void reset_pattern() { analysed_ = false; }
  bool factorized() const { return factor_.info() == Eigen::Success; }
  /// x = A^-1 b and the residual (iterations 1; success false if not factorised, x unchanged).
  SolveReport solve(const Vector& b, Vector& x) const;
  /// x = A^-1 b only (no residual; x unchanged if not factorised).
  void solve_only(const Vector& b, Vector& x) const;
  /// Eigen's message for a failed factorisation (empty where Eigen has none).
  std::string last_error() const;
  const EigenFactor& factor() const { return factor_; }

 private:
  EigenFactor factor_;
  const SparseMatrix* matrix_ = nullptr;
  bool analysed_ = false;
};

/// Sparse LDL^T with AMD ordering (symmetric positive definite; the lower triangle is read).
using SparseLdlt = Direct<LaggedFactor::Ldlt>;
/// Sparse LU with COLAMD ordering (general matrices).
using SparseLu = Direct<Eigen::SparseLU<SparseMatrix>>;

extern template class Direct<LaggedFactor::Ldlt>;
extern template class Direct<Eigen::SparseLU<SparseMatrix>>;

}  // namespace bedmix::fluid::linear
