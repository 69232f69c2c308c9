#pragma once
// The coupled CFD-DEM time loop of the paper's discrete particle model (eqs 1-5).
//
// One step of dt (the gas step):
//   1. eps_f^(n+1) from the particle positions now (kernel D, bounded); the gas continuity
//      equation (1) gets d(eps)/dt = (eps^(n+1) - eps^n) / dt from this and the previous mapping.
//   2. per particle the semi-implicit drag coefficient K' and predicted velocity v~ (coupling.hpp)
//      from the gas velocity and porosity of now, the last contact force and pressure force;
//      mapped to per-face beta and beta v for the gas solver.
//   3. one gas step (implicit in u: S_p = beta u - beta v).
//   4. eq 5 on every particle with the new gas field: F = -V grad p + K' (u - v~), held in
//      ParticleStore::external_force over the DEM sub-steps (gravity and contacts by the DEM).
//   5. `substeps` DEM steps spanning dt.
// The drag impulse the particles receive over the step equals minus the gas sink to round-off.
// The bottom of the domain is a gas distributor (the gas boundary an inlet, the DEM box face a
// wall), set up by the caller's Boundaries and dem::Domain.
#include <cstdint>
#include <iosfwd>
#include <vector>

#include "dem/solver.hpp"
#include "dpm/coupling.hpp"
#include "fluid/gas_solver.hpp"

namespace bedmix::dpm {

struct CoupledStepReport {
  fluid::StepReport gas;
  Vec3 drag_on_particles{};  ///< sum of the drag forces on the particles, N
  Vec3 gas_drag_sink{};      ///< sum over the faces of V (beta u - beta v), N (equal to the above)
  double time = 0.0;         ///< s, after the step
  // Wall time of the parts of the step, s (bench/dpm): the particle-grid kernels (porosity and
  // drag mapping, forces on the particles, the sink check), the gas solver, the DEM sub-steps.
  double mapping_seconds = 0.0;
  double gas_seconds = 0.0;
  double dem_seconds = 0.0;
  // The same parts in process CPU time (all threads), s: on a shared machine less noisy than wall time.
  double mapping_cpu_seconds = 0.0;
  double gas_cpu_seconds = 0.0;
  double dem_cpu_seconds = 0.0;
};

class CoupledSolver {
 public:
  /// The gas starts at rest with a hydrostatic-free zero pressure; `gas.density`/`viscosity` must
  /// match `coupling`'s (checked). Throws an input Error on bad settings.
  CoupledSolver(const fluid::Grid& grid, const fluid::Boundaries& boundaries, const fluid::GasSolverSettings& gas,
                const CouplingSettings& coupling, dem::Solver particles, int dem_substeps);

  CoupledStepReport step(double dt);

  /// The superficial velocity of the distributor (the z- inlet) from the next step on, m/s (a
  /// velocity ramp). Throws an input Error if z- is not an inlet.
  void set_inlet_velocity(double superficial_velocity);

  const dem::Solver& dem() const { return dem_; }
  dem::Solver& dem() { return dem_; }
  const fluid::GasState& gas_state() const { return state_; }
  fluid::GasState& gas_state() { return state_; }
  const fluid::Field& porosity() const { return porosity_; }
  const fluid::Grid& grid() const { return grid_; }
  const fluid::Boundaries& boundaries() const { return boundaries_; }
  const ParticleCoupling& particle_coupling() const { return last_.particles; }
  /// The drag and pressure forces of the last step per particle slot, N (they follow the DEM's
  /// reordering of its particles: their sum is ParticleStore::external_force).
  const std::vector<Vec3>& drag_forces() const { return drag_force_; }
  const std::vector<Vec3>& pressure_forces() const { return pressure_force_; }
  double time() const { return time_; }

  /// The whole dynamic state (DEM, gas fields, the gas solver's lagged factor, the previous
  /// porosity and pressure forces, the coupled clock), for checkpoints: load_state() into a solver
  /// built from the same case continues bit for bit (for the same number of threads).
  void save_state(std::ostream& out) const;
  void load_state(std::istream& in);

 private:
  // Reorders pressure_force_ and drag_force_ after the DEM reordered its particles.
  void follow_reordering();

  fluid::Grid grid_;
  fluid::Boundaries boundaries_;
  CouplingSettings coupling_;
  fluid::GasSolver gas_;
  fluid::GasState state_;
  dem::Solver dem_;
  int substeps_;
  fluid::Field porosity_;
  // Per-step working memory (not state: recomputed every step).
  ParticleStencils stencils_;
  fluid::Field porosity_new_;
  std::vector<Vec3> other_force_;
  std::vector<std::int64_t> ids_before_;  // the particle order before the DEM sub-steps
  DragFields last_;
  std::vector<Vec3> drag_force_;
  std::vector<Vec3> pressure_force_;
  double time_ = 0.0;
};

}  // namespace bedmix::dpm
