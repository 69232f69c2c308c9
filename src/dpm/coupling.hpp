#pragma once
// CFD-DEM coupling kernels of the paper's discrete particle model (eqs 3 and 5): plain functions
// over the particle store and the gas grid.
//
// Kernel D (eq 3): the paper's discrete Dirac delta, here the linear (tent) weighting: a point's
// value is shared between the 2 (per axis) nearest sample points of a lattice -- cell centres for
// the porosity, the staggered face positions of each velocity component for the drag -- with
// weights (1 - w, w), so trilinear in 3D and bilinear in 2D. Near a boundary the stencil is
// clamped to the samples that exist (for faces: the faces whose velocity is an unknown of the gas
// solver), so the weights of every particle always sum to 1: no particle volume and no momentum
// is lost. The same weights interpolate gas velocity, porosity and pressure gradient to a particle.
//
// Porosity: eps_s(c) = sum_i D_ic V_i / V_cell, eps_f = max(1 - eps_s, porosity_floor). The floor
// (0.3 by default, below the random-close-packed 0.36) bounds the drag laws when the mapping
// stacks more volume into a cell than fits.
//
// Drag (eqs 3, 5): each particle's coefficient K_i = V_i beta_i / eps_s,i with beta_i from the
// drag law at the particle's interpolated porosity and slip. Semi-implicit per particle: over a
// gas step dt the particle velocity the drag acts on is v* = (v~ + dt K u / m) / (1 + dt K / m),
// with v~ = v + dt (g + F_other / m) (F_other: the last contact and pressure forces), which gives
// the force K' (u - v~) with K' = K / (1 + dt K / m): stable for any particle relaxation time
// m / K. The gas sees the same K' and v~ on its faces (beta_f = sum_i D_if K'_i / V_cell,
// (beta v)_f = sum_i D_if K'_i v~_i / V_cell), implicit in its own u, so the drag on the particles
// and the sink on the gas are equal and opposite to round-off (Newton's third law on the grid).
#include <array>
#include <string_view>
#include <vector>

#include "closures/drag.hpp"
#include "core/vec3.hpp"
#include "dem/particle_store.hpp"
#include "fluid/boundary.hpp"
#include "fluid/gas.hpp"
#include "fluid/gas_solver.hpp"
#include "fluid/grid.hpp"

namespace bedmix::dpm {

struct CouplingSettings {
  closures::DragModel drag = closures::DragModel::beetstra_2007;
  double porosity_floor = 0.3;  ///< lower bound of the mapped gas fraction eps_f
  /// 0: the porosity from kernel D alone; > 0: that field diffused to a Gaussian of this standard
  /// deviation per axis, m (the smoother mapping; the drag mapping keeps kernel D), see map_solids_volume.
  double diffusion_length = 0.0;
  /// 1: the porosity on the gas grid itself; r >= 2: the two-grid mapping, kernel D on a coarse
  /// lattice of r x r x r gas cells (every active axis's cell count a multiple of r), the coarse
  /// solids fraction interpolated back to the gas cells (see map_solids_volume). Not with diffusion.
  int coarsening = 1;
  /// Throws an internal Error on values outside the physical range (the case reader refuses them
  /// at their keys). The gas properties are the gas solver's (fluid::GasSolverSettings), one source.
  void validate() const;
};

/// Kernel D of every particle on the four sample lattices of the grid (0-2: the faces normal to x,
/// y, z whose velocity is an unknown; 3: the cell centres) at the particles' positions of one
/// moment. A gas step computes it once and uses it for every mapping (porosity, drag) and every
/// interpolation (porosity, gas velocity, pressure gradient) of that step.
class ParticleStencils {
 public:
  static constexpr int cell_lattice = 3;
  /// One particle on one lattice: per axis the lower sample and the weight w of the upper one
  /// (the lower has 1 - w); an axis with a single sample has w = 0 and no upper sample.
  struct Stencil {
    fluid::Index3 lower{0, 0, 0};
    std::array<double, 3> upper_weight{0.0, 0.0, 0.0};
  };

  ParticleStencils() = default;
  ParticleStencils(const fluid::Grid& grid, const fluid::Boundaries& bc, const dem::ParticleStore& particles) {
    compute(grid, bc, particles);
  }
  /// (Re)computes every stencil, reusing the memory (threads over the particles).
  void compute(const fluid::Grid& grid, const fluid::Boundaries& bc, const dem::ParticleStore& particles);

  std::size_t size() const { return size_; }
  bool active(int lattice) const { return active_[static_cast<std::size_t>(lattice)]; }
  const Stencil& at(int lattice, std::size_t particle) const {
    return stencils_[static_cast<std::size_t>(lattice)][particle];
  }
  /// Per axis whether the lattice has two samples there (false: one sample of weight 1).
  const std::array<bool, 3>& two_samples(int lattice) const { return two_[static_cast<std::size_t>(lattice)]; }
  /// Scratch memory of the threaded scatters (per-thread partial sums), kept between steps.
  std::vector<double>& scatter_buffer() const { return scatter_buffer_; }

 private:
  std::size_t size_ = 0;
  std::array<std::vector<Stencil>, 4> stencils_;
  std::array<std::array<bool, 3>, 4> two_{};
  std::array<bool, 4> active_{};
  mutable std::vector<double> scatter_buffer_;
};

/// The particle volume per interior cell, m3, into `solids` (a cell field of the grid): kernel D
/// (the stencils' cell lattice), then
///  - settings.diffusion_length > 0: diffused (below);
///  - settings.coarsening = r >= 2 (two-grid): kernel D on the lattice of coarse cells of r gas
///    cells per active axis, and the coarse solids fraction interpolated linearly (per axis, in
///    separable passes) to the gas cell centres, clamped at walls, inlet and outlet and wrapped at
///    periodic faces. Every coarse value's weights over the gas cells of an axis sum to r exactly
///    (the clamping gives a wall cell's missing neighbour share to the coarse cell at the wall),
///    so the total stays the particles' volume to round-off.
/// The per-particle scatter runs in threads into per-thread buffers added in thread order: the
/// same result from run to run for a fixed number of threads (one thread: the serial sums).
void map_solids_volume(const fluid::Grid& grid, const fluid::Boundaries& bc, const dem::ParticleStore& particles,
                       const ParticleStencils& stencils, const CouplingSettings& settings, fluid::Field& solids);
/// eps_f from map_solids_volume, bounded below by settings.porosity_floor, ghosts zero gradient.
void map_porosity(const fluid::Grid& grid, const fluid::Boundaries& bc, const dem::ParticleStore& particles,
                  const ParticleStencils& stencils, const CouplingSettings& settings, fluid::Field& porosity);

/// The particle volume per interior cell, m3: kernel D, then (diffusion_length > 0) diffused by
/// explicit steps of the heat equation along each axis until the added variance is
/// diffusion_length^2 -- a Gaussian smoothing of standard deviation diffusion_length (Sun & Xiao
/// 2015's diffusion-based coarse graining) with no flux through walls, inlet and outlet and wrap at
/// periodic faces, so the total stays the particles' volume to round-off.
fluid::Field map_solids_volume(const fluid::Grid& grid, const fluid::Boundaries& bc, const dem::ParticleStore& particles,
                               double diffusion_length = 0.0);

/// eps_f per interior cell from the particle volumes (map_solids_volume), bounded below by
/// `porosity_floor`; ghost cells are filled with zero gradient.
fluid::Field map_porosity(const fluid::Grid& grid, const fluid::Boundaries& bc, const dem::ParticleStore& particles,
                          double porosity_floor, double diffusion_length = 0.0);

/// The solids volume mapped onto the interior cells, sum (1 - eps_s) without the floor, m3 (checks).
double mapped_solids_volume(const fluid::Grid& grid, const dem::ParticleStore& particles);

/// Per-particle coupling data of one gas step.
struct ParticleCoupling {
  std::vector<double> coefficient;     ///< K'_i = K_i / (1 + dt K_i / m_i), kg/s
  std::vector<Vec3> predicted_velocity;  ///< v~_i, m/s
  std::vector<double> porosity;        ///< eps_f interpolated to the particle
};

/// The drag data of eq 3 for PhaseCoupling (per face beta and beta v), and the per-particle data it
/// came from. `other_force` (may be empty: zero) is the non-drag, non-gravity force on each
/// particle used in v~ (the last contact plus pressure force), N.
struct DragFields {
  fluid::FaceField drag;
  fluid::FaceField drag_times_solids_velocity;
  ParticleCoupling particles;
};
DragFields map_drag(const fluid::Grid& grid, const fluid::Boundaries& bc, const dem::ParticleStore& particles,
                    const fluid::Field& porosity, const fluid::FaceField& gas_velocity, const Vec3& gravity,
                    const std::vector<Vec3>& other_force, double dt, const CouplingSettings& settings,
                    const fluid::GasProperties& gas);
/// The same with the particles' stencils, into `out` (its memory reused from step to step).
void map_drag(const fluid::Grid& grid, const dem::ParticleStore& particles, const ParticleStencils& stencils,
              const fluid::Field& porosity, const fluid::FaceField& gas_velocity, const Vec3& gravity,
              const std::vector<Vec3>& other_force, double dt, const CouplingSettings& settings,
              const fluid::GasProperties& gas, DragFields& out);

/// The gas velocity interpolated to x with kernel D, m/s.
Vec3 interpolate_velocity(const fluid::Grid& grid, const fluid::Boundaries& bc, const fluid::FaceField& velocity,
                          const Vec3& x);
/// The pressure gradient at x (face differences interpolated with kernel D), Pa/m.
Vec3 interpolate_pressure_gradient(const fluid::Grid& grid, const fluid::Boundaries& bc, const fluid::Field& pressure,
                                   const Vec3& x);
/// eps_f at x interpolated from the cell field with kernel D.
double interpolate_porosity(const fluid::Grid& grid, const fluid::Field& porosity, const Vec3& x);

/// Eq 5 without gravity and contacts: F_i = -V_i grad p + K'_i (u_i - v~_i), written into
/// `drag_force` (drag only, N) and `pressure_force` (N); their sum is what the coupler puts into
/// ParticleStore::external_force.
void particle_forces(const fluid::Grid& grid, const fluid::Boundaries& bc, const dem::ParticleStore& particles,
                     const fluid::GasState& gas, const ParticleCoupling& coupling, std::vector<Vec3>& drag_force,
                     std::vector<Vec3>& pressure_force);
/// The same with the particles' stencils.
void particle_forces(const fluid::Grid& grid, const dem::ParticleStore& particles, const ParticleStencils& stencils,
                     const fluid::GasState& gas, const ParticleCoupling& coupling, std::vector<Vec3>& drag_force,
                     std::vector<Vec3>& pressure_force);

/// The total drag sink the gas solver applies, sum over unknown faces V_cell (beta_f u_f - (beta v)_f), N
/// (the momentum the gas gives the particles).
Vec3 gas_drag_sink(const fluid::Grid& grid, const fluid::Boundaries& bc, const fluid::FaceField& drag,
                   const fluid::FaceField& drag_times_solids_velocity, const fluid::FaceField& gas_velocity);

}  // namespace bedmix::dpm
