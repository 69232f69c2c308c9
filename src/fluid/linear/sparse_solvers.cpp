// Eigen would spread every sparse product of these small systems over OpenMP threads; the solvers
// parallelise their own loops instead (sparse_solvers.hpp).
#define EIGEN_DONT_PARALLELIZE

#include "fluid/linear/sparse_solvers.hpp"

namespace bedmix::fluid::linear {

template <class EigenSolver>
void Iterative<EigenSolver>::compute(const SparseMatrix& a) {
  solver_.compute(a);
}

template <class EigenSolver>
SolveReport Iterative<EigenSolver>::solve(const Vector& b, Vector& x) {
  x = solver_.solve(b);
  return {static_cast<int>(solver_.iterations()), solver_.error(), solver_.info() == Eigen::Success};
}

template <class EigenSolver>
SolveReport Iterative<EigenSolver>::solve_with_guess(const Vector& b, const Vector& guess, Vector& x) {
  x = solver_.solveWithGuess(b, guess);
  return {static_cast<int>(solver_.iterations()), solver_.error(), solver_.info() == Eigen::Success};
}

template class Iterative<Eigen::ConjugateGradient<SparseMatrix, Eigen::Lower | Eigen::Upper,
                                                  Eigen::IncompleteCholesky<double, Eigen::Lower, Eigen::NaturalOrdering<int>>>>;
template class Iterative<Eigen::ConjugateGradient<SparseMatrix, Eigen::Lower | Eigen::Upper, LaggedFactor>>;
template class Iterative<Eigen::BiCGSTAB<SparseMatrix, Eigen::IncompleteLUT<double>>>;
template class Iterative<Eigen::BiCGSTAB<SparseMatrix, Eigen::DiagonalPreconditioner<double>>>;

template <class EigenFactor>
bool Direct<EigenFactor>::factorize(const SparseMatrix& a) {
  if (!analysed_) {  // the pattern is the same every step
    factor_.analyzePattern(a);
    analysed_ = true;
  }
  factor_.factorize(a);
  matrix_ = &a;
  return factorized();
}

template <class EigenFactor>
SolveReport Direct<EigenFactor>::solve(const Vector& b, Vector& x) const {
  if (!factorized()) return {0, 0.0, false};
  x = factor_.solve(b);
  return {1, (*matrix_ * x - b).norm() / b.norm(), true};
}

template <class EigenFactor>
void Direct<EigenFactor>::solve_only(const Vector& b, Vector& x) const {
  if (factorized()) x = factor_.solve(b);
}

template <class EigenFactor>
std::string Direct<EigenFactor>::last_error() const {
  if constexpr (requires(const EigenFactor& f) { f.lastErrorMessage(); })
    return factor_.lastErrorMessage();
  else
    return {};
}

template class Direct<LaggedFactor::Ldlt>;
template class Direct<Eigen::SparseLU<SparseMatrix>>;

}  // namespace bedmix::fluid::linear
