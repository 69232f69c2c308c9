#pragma once
// The gas solver's pressure-correction system (fluid/gas_solver.cpp, step 2 of an outer
// iteration): its matrix sum_f eps_f A d_f (p'_P - p'_nb), d = eps_f A / a_P, assembled once per
// step from the momentum diagonal, and its solution by the PressureSolver the settings name (the
// sparse solvers of fluid/linear/, the band Cholesky in a band numbering of the cells, CG on an
// earlier step's factor, or CG with hypre's structured multigrid). Internal to src/fluid; GasSolver
// owns one.
#include <array>
#include <cstddef>
#include <iosfwd>
#include <optional>
#include <vector>

#include "fluid/boundary.hpp"
#include "fluid/gas_solver.hpp"
#include "fluid/grid.hpp"
#include "fluid/linear/banded_cholesky.hpp"
#include "fluid/linear/sparse_solvers.hpp"
#include "fluid/linear/struct_multigrid.hpp"

namespace bedmix::fluid::detail {

class PressureCorrection {
 public:
  /// `requested` automatic is resolved by the grid (see pressure_solvers in gas_solver.hpp), a
  /// band solver on a grid periodic along every axis falls back to ldlt / lagged_ldlt, and a
  /// multigrid (pfmg, smg) on a periodic axis whose cell count is not a power of two to cg_ichol.
  PressureCorrection(const Grid& grid, const Boundaries& bc, PressureSolver requested, double tolerance,
                     int max_iterations);

  /// The solver in use (never automatic).
  PressureSolver solver() const { return solver_; }

  /// Assembles the matrix of this step from the momentum diagonal `a_p` and the face porosities
  /// (`eps_face` on the non-periodic axes of the band solvers, else the mean of `eps_new` of the
  /// two cells), writes d = eps_f A / a_P per unknown face into `d`, and factorises (or prepares
  /// the iterative solver).
  void assemble(const Grid& grid, const Boundaries& bc, const std::vector<std::array<int, 2>>& unknown,
                const Field& eps_new, const FaceField& eps_face, const FaceField& a_p, FaceField& d);

  /// x = A^-1 rhs with the matrix of the last assemble() (x = 0 for rhs = 0).
  linear::SolveReport solve(const linear::Vector& rhs, linear::Vector& x);

  /// The lagged factor (as the matrix it is of), for checkpoints; load_state() into a correction
  /// built for the same grid and settings continues bit for bit.
  void save_state(std::ostream& out) const;
  void load_state(std::istream& in, std::size_t cell_count);

 private:
  struct Coupling {
    std::ptrdiff_t r, q;
    double c;
  };
  void fill_band_numbered_matrix();
  void factorize_band_of(const linear::SparseMatrix& m);
  void assemble_multigrid(const Grid& grid, const Boundaries& bc, const std::vector<std::array<int, 2>>& unknown,
                          const Field& eps_new, const FaceField& a_p, FaceField& d);

  PressureSolver solver_ = PressureSolver::sparse_ldlt;
  bool pinned_ = false;  // no outlet: the pressure level is fixed in cell 0
  std::vector<Eigen::Triplet<double>> triplets_;
  linear::SparseMatrix matrix_;
  linear::ConjugateGradientIchol cg_;
  linear::BiCgStabIlut bicgstab_;
  linear::SparseLdlt ldlt_;
  linear::ConjugateGradientLagged lagged_cg_;
  bool factor_is_current_ = false;  // the lagged factor is of this step's matrix
  bool have_factor_ = false;
  bool refactor_next_ = false;
  linear::SparseMatrix factored_;  // the matrix the lagged factor is of (for checkpoints)
  // banded: the matrix assembled straight into band storage (cells renumbered, band_position_ per
  // row) and, for the residual check, its diagonal and off-diagonal entries in row numbering.
  linear::BandedCholesky band_;
  std::vector<std::size_t> band_position_;
  bool band_identity_ = false;  // band_position_[r] == r for every r
  linear::Vector band_rhs_, diagonal_;
  std::vector<Coupling> off_diagonal_;
  std::vector<std::size_t> matrix_slots_;  // lagged_banded: where each list entry goes in matrix_
  // pfmg, smg: the matrix per cell, its diagonal (diagonal_) and per axis the coupling to the cell below
  std::optional<linear::StructMultigrid> multigrid_;
  std::array<std::vector<double>, 3> lower_coupling_;
};

}  // namespace bedmix::fluid::detail
