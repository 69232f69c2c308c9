#include "dpm/coupled_solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <ctime>
#include <istream>
#include <ostream>
#include <string>
#include <utility>

#include "core/binary_io.hpp"
#include "core/error.hpp"

namespace bedmix::dpm {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }
double cpu_now() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

constexpr char checkpoint_magic[8] = {'B', 'M', 'D', 'P', 'M', '0', '0', '1'};

const std::string where = "checkpoint (CFD-DEM)";
using binary::put;
using binary::put_vector;
void get(std::istream& in, double& value) { binary::get(in, value, where); }
template <class T>
void get_vector(std::istream& in, std::vector<T>& values, std::uint64_t expected, bool may_be_empty = false) {
  binary::get_vector(in, values, expected, where, may_be_empty);
}
void put_field(std::ostream& out, const fluid::Field& f) { put_vector(out, f.values()); }
void get_field(std::istream& in, fluid::Field& f) { get_vector(in, f.values(), f.values().size()); }

}  // namespace

CoupledSolver::CoupledSolver(const fluid::Grid& grid, const fluid::Boundaries& boundaries,
                             const fluid::GasSolverSettings& gas, const CouplingSettings& coupling,
                             dem::Solver particles, int dem_substeps)
    : grid_(grid),
      boundaries_(boundaries),
      coupling_(coupling),
      gas_(grid, boundaries, gas),
      state_(fluid::make_gas_state(grid)),
      dem_(std::move(particles)),
      substeps_(dem_substeps) {
  coupling_.validate();
  if (dem_substeps < 1)
    throw internal_error("dem substeps = " + std::to_string(dem_substeps) + " must be at least 1 (case key dpm.substeps)",
                         "dpm::CoupledSolver");
  stencils_.compute(grid_, boundaries_, dem_.particles());
  map_porosity(grid_, boundaries_, dem_.particles(), stencils_, coupling_, porosity_);
}

CoupledStepReport CoupledSolver::step(double dt) {
  if (!(dt > 0.0) || !std::isfinite(dt))
    throw internal_error("gas time step must be positive (dpm.substeps * time.step)", "dpm::CoupledSolver::step");
  dem::ParticleStore& particles = dem_.particles();
  const std::size_t n = particles.size();
  CoupledStepReport report;
  auto clock = Clock::now();
  double cpu = cpu_now();
  // Kernel D of every particle once per gas step: the positions do not move until the DEM sub-steps.
  stencils_.compute(grid_, boundaries_, particles);
  map_porosity(grid_, boundaries_, particles, stencils_, coupling_, porosity_new_);

  other_force_.resize(n);
  for (std::size_t p = 0; p < n; ++p) {
    other_force_[p] = p < particles.force.size() ? particles.force[p] : Vec3{};
    if (p < pressure_force_.size()) other_force_[p] += pressure_force_[p];
  }
  map_drag(grid_, particles, stencils_, porosity_new_, state_.velocity, dem_.settings().gravity, other_force_, dt,
           coupling_, {gas_.settings().density, gas_.settings().viscosity}, last_);
  const fluid::PhaseCoupling phase{&porosity_, &porosity_new_, &last_.drag, &last_.drag_times_solids_velocity};
  report.mapping_seconds = seconds_since(clock);
  report.mapping_cpu_seconds = cpu_now() - cpu;
  clock = Clock::now();
  cpu = cpu_now();
  report.gas = gas_.step(state_, phase, dt, time_);
  report.gas_seconds = seconds_since(clock);
  report.gas_cpu_seconds = cpu_now() - cpu;
  clock = Clock::now();
  cpu = cpu_now();

  particle_forces(grid_, particles, stencils_, state_, last_.particles, drag_force_, pressure_force_);
  for (std::size_t p = 0; p < n; ++p) {
    particles.external_force[p] = drag_force_[p] + pressure_force_[p];
    report.drag_on_particles += drag_force_[p];
  }
  report.gas_drag_sink =
      gas_drag_sink(grid_, boundaries_, last_.drag, last_.drag_times_solids_velocity, state_.velocity);
  report.mapping_seconds += seconds_since(clock);
  report.mapping_cpu_seconds += cpu_now() - cpu;
  clock = Clock::now();
  cpu = cpu_now();
  const long long builds = dem_.rebuild_count();
  if (ids_before_.size() != n) ids_before_.resize(n);
  std::copy(particles.id.begin(), particles.id.end(), ids_before_.begin());
  dem_.advance(dt, substeps_);
  report.dem_seconds = seconds_since(clock);
  report.dem_cpu_seconds = cpu_now() - cpu;
  // The DEM reorders its particles by cell now and then (at a list build): the per-particle forces
  // kept for the next step's prediction v~ follow them (matched by id).
  if (dem_.rebuild_count() != builds && !std::equal(ids_before_.begin(), ids_before_.end(), particles.id.begin()))
    follow_reordering();
  std::swap(porosity_, porosity_new_);
  time_ += dt;
  report.time = time_;
  return report;
}

void CoupledSolver::follow_reordering() {
  const std::vector<std::int64_t>& ids = dem_.particles().id;
  std::vector<std::pair<std::int64_t, std::size_t>> old_slot(ids_before_.size());
  for (std::size_t k = 0; k < ids_before_.size(); ++k) old_slot[k] = {ids_before_[k], k};
  std::sort(old_slot.begin(), old_slot.end());
  std::vector<Vec3> pressure(ids.size()), drag(ids.size());
  for (std::size_t k = 0; k < ids.size(); ++k) {
    const auto it = std::lower_bound(old_slot.begin(), old_slot.end(), std::pair{ids[k], std::size_t{0}});
    if (it == old_slot.end() || it->first != ids[k])
      throw Error("particle " + std::to_string(ids[k]) + " appeared during a DEM step", "CFD-DEM coupling",
                  "particles must not be added or removed inside CoupledSolver::step", ErrorKind::runtime);
    if (it->second < pressure_force_.size()) pressure[k] = pressure_force_[it->second];
    if (it->second < drag_force_.size()) drag[k] = drag_force_[it->second];
  }
  pressure_force_.swap(pressure);
  drag_force_.swap(drag);
}

void CoupledSolver::set_inlet_velocity(double superficial_velocity) {
  if (boundaries_.kind(2, 0) != fluid::BoundaryKind::velocity_inlet)
    throw Error("the bottom of the gas domain is not an inlet", "inlet velocity", "use Boundaries::fluidized_bed");
  if (!std::isfinite(superficial_velocity))
    throw Error("the inlet velocity must be finite", "inlet velocity", "give a finite velocity");
  boundaries_.at(2, 0).velocity = {0.0, 0.0, superficial_velocity};
  gas_.set_boundary_values(boundaries_);
}

void CoupledSolver::save_state(std::ostream& out) const {
  out.write(checkpoint_magic, sizeof checkpoint_magic);
  put(out, time_);
  dem_.save_state(out);
  gas_.save_state(out);
  for (int a = 0; a < 3; ++a) put_field(out, state_.velocity[a]);
  put_field(out, state_.pressure);
  put_field(out, porosity_);
  put_vector(out, pressure_force_);
  put_vector(out, drag_force_);
  if (!out) throw Error("could not write the checkpoint", "checkpoint", "check the disk space", ErrorKind::runtime);
}

void CoupledSolver::load_state(std::istream& in) {
  char magic[8] = {};
  in.read(magic, sizeof magic);
  if (!in || std::memcmp(magic, checkpoint_magic, sizeof magic) != 0)
    throw Error("not a bedmix CFD-DEM checkpoint", "checkpoint", "give the folder of a model = \"dpm\" run");
  get(in, time_);
  dem_.load_state(in);
  gas_.load_state(in);
  for (int a = 0; a < 3; ++a) get_field(in, state_.velocity[a]);
  get_field(in, state_.pressure);
  get_field(in, porosity_);
  // Empty before the first step, one per particle after it.
  const auto n = static_cast<std::uint64_t>(dem_.particles().size());
  get_vector(in, pressure_force_, n, true);
  get_vector(in, drag_force_, n, true);
}

}  // namespace bedmix::dpm
