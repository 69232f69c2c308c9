#pragma once
// The volume-averaged gas equations of the paper, eqs (1)-(2), on a staggered (MAC) grid:
//   d(eps rho)/dt + div(eps rho u) = 0                                                   (1)
//   d(eps rho u)/dt + div(eps rho u u) = -eps grad p - div(eps tau) - S_p + eps rho g     (2)
// with tau = -mu [grad u + grad u^T - (2/3) div u I] and S_p = beta (u - v) supplied per face by
// the caller (the CFD-DEM coupling or the two-fluid model). The gas density is constant within a
// run (the operating pressure's ideal-gas density): the pressure differences in a bed are far
// below the operating pressure.
//
// Time stepping: implicit Euler in the transient term and the drag, with outer iterations of a
// pressure-projection scheme of the SIMPLE family: each outer iteration updates the momentum of
// every face from the latest iterate of its neighbours (upwind convection and the eps mu grad u
// part of the stress implicit in the diagonal, the TVD correction and the rest of the stress
// deferred), then solves a pressure-correction equation that enforces the discrete continuity
// equation (1), including d(eps)/dt, to the linear solver's tolerance. See docs/fluid.md.
#include <array>
#include <iosfwd>
#include <memory>
#include <string_view>

#include "core/constants.hpp"
#include "core/named.hpp"
#include "core/vec3.hpp"
#include "fluid/boundary.hpp"
#include "fluid/grid.hpp"

namespace bedmix::fluid {

enum class ConvectionScheme { upwind, van_leer, superbee };
inline constexpr std::array<Named<ConvectionScheme>, 3> convection_schemes{{
    {"upwind", ConvectionScheme::upwind},
    {"van_leer", ConvectionScheme::van_leer},
    {"superbee", ConvectionScheme::superbee},
}};

/// Solvers for the pressure-correction system (symmetric positive definite): Eigen's, the band
/// Cholesky and hypre's structured multigrid (when the build has hypre).
enum class PressureSolver { automatic, conjugate_gradient_ichol, bicgstab_ilut, sparse_ldlt, lagged_ldlt, banded, lagged_banded, pfmg, smg };
inline constexpr std::array<Named<PressureSolver>, 9> pressure_solvers{{
    // banded (bandwidth <= 128), else ldlt (2D) / lagged_ldlt (3D); > 20000 cells: cg_ichol. With
    // hypre: banded (bandwidth <= 128), else ldlt (2D, <= 20000 cells), else pfmg
    {"auto", PressureSolver::automatic},
    {"cg_ichol", PressureSolver::conjugate_gradient_ichol},  // ConjugateGradient + IncompleteCholesky
    {"bicgstab_ilut", PressureSolver::bicgstab_ilut},        // BiCGSTAB + IncompleteLUT
    {"ldlt", PressureSolver::sparse_ldlt},                   // SimplicialLDLT (direct, AMD ordering)
    // CG preconditioned by an earlier step's LDLT factor, refactorised when CG needs > 4 iterations
    {"lagged_ldlt", PressureSolver::lagged_ldlt},
    // Dense-band Cholesky (fluid/linear/banded_cholesky.hpp), cells numbered along the shortest axes
    // first, factorised every step; needs an active non-periodic axis (else ldlt is used)
    {"banded", PressureSolver::banded},
    // CG preconditioned by an earlier step's banded factor (as lagged_ldlt); else lagged_ldlt
    {"lagged_banded", PressureSolver::lagged_banded},
    // CG preconditioned by a V-cycle of hypre's PFMG / SMG multigrid (fluid/linear/struct_multigrid.hpp)
    {"pfmg", PressureSolver::pfmg},
    {"smg", PressureSolver::smg},
}};

/// Whether `solver` can run in this build (pfmg and smg need hypre).
bool pressure_solver_available(PressureSolver solver);

struct GasSolverSettings {
  double density = 1.2;     ///< rho_g, kg m-3
  double viscosity = 1.8e-5;  ///< mu_g, Pa s
  Vec3 gravity{0.0, 0.0, -constants::standard_gravity};
  ConvectionScheme convection = ConvectionScheme::van_leer;
  bool include_convection = true;  ///< false: Stokes flow (tests, creeping flow)
  /// Outer iterations per step; 1 makes a non-iterative projection step (no convergence test).
  int max_outer_iterations = 20;
  /// Converged when max |u^(k+1) - u^k| <= tolerance * velocity scale of the step.
  double outer_tolerance = 1e-6;
  /// Relative residual of the pressure-correction system.
  double pressure_tolerance = 1e-10;
  int max_pressure_iterations = 1000;
  PressureSolver pressure_solver = PressureSolver::automatic;
  /// Throw a diverged Error when the outer iterations do not converge (else report only).
  bool fail_if_not_converged = true;
  /// OpenMP threads for the flux, divergence, momentum-predictor, continuity-residual and
  /// correction loops (one parallel region per phase, rows split in static blocks; every value is
  /// computed by the same arithmetic and the maxima are exact, so the results are the same for any
  /// count). The pressure factorisation and solves stay serial. 1 by default: on a machine whose
  /// cores are busy a parallel region waits for a descheduled thread (bench/results/fluid.md).
  int threads = 1;

  /// Throws an input Error on non-physical values.
  void validate() const;
};

/// The gas unknowns: interstitial velocity on the faces, gauge pressure at cell centres.
struct GasState {
  FaceField velocity;
  Field pressure;
};
GasState make_gas_state(const Grid& grid, double pressure = 0.0);

/// What the particle phase gives the gas for one step. Porosities are read on interior cells.
/// Drag data per face (same staggered positions as the velocity): beta (kg m-3 s-1) and beta v
/// (kg m-2 s-2), so that S_p = beta u - (beta v) is implicit in u. Null pointers mean zero.
struct PhaseCoupling {
  const Field* porosity_old = nullptr;  ///< eps_f at t^n; null: same as new (all 1 if both null)
  const Field* porosity_new = nullptr;  ///< eps_f at t^(n+1); null: same as old
  const FaceField* drag = nullptr;
  const FaceField* drag_times_solids_velocity = nullptr;
};

/// What one step did (returned, never printed).
struct StepReport {
  double time = 0.0;                 ///< t^(n+1), s
  int outer_iterations = 0;
  bool converged = false;
  double velocity_change = 0.0;      ///< last max |u^(k+1) - u^k| / velocity scale
  double velocity_scale = 0.0;       ///< m/s
  int pressure_iterations = 0;       ///< summed over the outer iterations
  double pressure_error = 0.0;       ///< largest relative residual the linear solver reported
  double mass_residual = 0.0;        ///< max |continuity residual| / (face area * velocity scale)
  double linear_solver_seconds = 0.0;  ///< wall time in the pressure-correction solver
  double step_seconds = 0.0;
};

class GasSolver {
 public:
  GasSolver(const Grid& grid, const Boundaries& boundaries, const GasSolverSettings& settings);
  ~GasSolver();
  GasSolver(GasSolver&&) noexcept;
  GasSolver& operator=(GasSolver&&) noexcept;

  /// Advances `state` from `time` by `dt`. Throws a diverged Error (time, cell, quantity) on
  /// non-finite values, a failing linear solve, or outer iterations that do not converge.
  StepReport step(GasState& state, const PhaseCoupling& coupling, double dt, double time);

  /// The residual of the discrete continuity equation (1) per interior cell, m3/s:
  /// sum over faces of eps_f u.n A + V (eps_new - eps_old)/dt.
  Field continuity_residual(const GasState& state, const PhaseCoupling& coupling, double dt) const;

  const Grid& grid() const { return grid_; }
  const Boundaries& boundaries() const { return boundaries_; }
  const GasSolverSettings& settings() const { return settings_; }

  /// New boundary values (inlet velocities, outlet pressures, lid velocities) for the next steps,
  /// e.g. a velocity ramp; the kind of every face must stay the same (input Error otherwise).
  void set_boundary_values(const Boundaries& boundaries);

  /// What the solver carries from step to step besides the GasState (the lagged pressure factor,
  /// kept as the matrix it is of), for checkpoints: load_state() into a solver built from the same
  /// grid, boundaries and settings continues bit for bit.
  void save_state(std::ostream& out) const;
  void load_state(std::istream& in);

 private:
  struct Workspace;
  Grid grid_;
  Boundaries boundaries_;
  GasSolverSettings settings_;
  std::unique_ptr<Workspace> work_;
};

}  // namespace bedmix::fluid
