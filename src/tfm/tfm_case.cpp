#include "tfm/tfm_case.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <fmt/format.h>
#include <optional>
#include <string_view>
#include <utility>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "core/background_task.hpp"
#include "core/error.hpp"

namespace bedmix::tfm {

using config::Range;

TfmCase read_tfm_case(const config::Table& root) {
  static constexpr std::array<std::string_view, 1> models{"tfm"};
  root.choice("model", "tfm", models);  // optional in a TFM case; bedmix run dispatches on it
  TfmCase c;
  const fluid::GasCase gas_case = fluid::read_gas_case(root);
  const config::Table domain = root.table("domain");
  const Vec3 size = domain.vec3("size", Vec3{0.025, 0.001, 0.15});
  if (!(size.x > 0.0 && size.y > 0.0 && size.z > 0.0))
    domain.fail("size", "every domain length must be > 0", "give [x, y, z] in m; in 2D y is the slab depth");
  const Box box{{0.0, 0.0, 0.0}, size};
  c.grid = gas_case.grid.dimension == 2
               ? fluid::Grid::planar(box, gas_case.grid.cells[0], gas_case.grid.cells[2])
               : fluid::Grid::box(box, gas_case.grid.cells[0], gas_case.grid.cells[1], gas_case.grid.cells[2]);

  TwoFluidSettings& s = c.settings;
  const config::Table solids = root.table("solids");
  s.solids.particle_diameter = solids.number("diameter", 1e-3, Range::open(0.0, 0.1));
  s.solids.particle_density = solids.number("density", 925.0, Range::open(0.0, 3e4));
  s.solids.restitution = solids.number("restitution", 0.9, Range::open_closed(0.0, 1.0));
  // The particles' Coulomb friction (the DEM's contact.friction): a smooth-sphere kinetic theory
  // takes it through the Jenkins-Zhang effective restitution of the normal one (docs/tfm.md
  // section 9). 0 leaves `restitution` as it is.
  const double friction = solids.number("friction", 0.0, Range::closed(0.0, closures::jenkins_zhang_max_friction));
  if (friction > 0.0)
    s.solids.restitution =
        closures::jenkins_zhang_effective_restitution(s.solids.restitution, friction, solids.where("friction"));
  s.solids.max_packing = solids.number("max_packing", 0.63, Range::open(0.0, 0.74));
  c.bed_height = solids.number("bed_height", 0.025, Range::open_closed(0.0, size.z));
  c.bed_solids_fraction = solids.number("bed_solids_fraction", 0.58, Range::open(0.0, s.solids.max_packing));
  c.initial_perturbation = solids.number("bed_perturbation", 0.02, Range::closed(0.0, 0.5));
  c.initial_seed = static_cast<std::uint64_t>(solids.integer("bed_seed", 1, Range::at_least(0)));
  const std::string frictional = solids.string("frictional", "johnson_jackson");
  s.frictional_pressure = closures::frictional_pressure(frictional, solids.where("frictional"));
  s.frictional.min_solids_fraction = solids.number("min_frictional_fraction", 0.5, Range::open(0.0, s.solids.max_packing));
  s.frictional.friction_angle = solids.number("friction_angle", 0.4974, Range::open(0.0, 1.5707963));

  const config::Table kt = root.table("kinetic_theory");
  s.kinetic_theory = closures::kinetic_theory_preset(kt.string("preset", "ma_ahmadi_gidaspow"), kt.where("preset"));
  if (kt.has("radial_distribution"))
    s.kinetic_theory.radial_distribution =
        closures::radial_distribution(kt.string("radial_distribution"), kt.where("radial_distribution"));
  s.granular_temperature_model = lookup(granular_temperature_models, kt.string("granular_temperature", "transport"),
                                        "granular temperature model", kt.where("granular_temperature"));
  c.initial_granular_temperature = kt.number("initial_temperature", 1e-4, Range::positive());
  s.max_solids_viscosity = kt.number("max_solids_viscosity", 100.0, Range::positive());

  const config::Table walls = root.table("walls");
  s.wall = lookup(wall_slips, walls.string("slip", "no_slip"), "wall condition", walls.where("slip"));
  for (const char* key : {"specularity", "wall_restitution"})
    if (walls.has(key) && s.wall != WallSlip::johnson_jackson)
      walls.fail(key, "is a parameter of the Johnson-Jackson wall only", "set walls.slip = \"johnson_jackson\" or remove the key");
  if (walls.has("distributor_slip")) {
    static constexpr std::array<Named<WallSlip>, 2> plate{{{"no_slip", WallSlip::no_slip}, {"free_slip", WallSlip::free_slip}}};
    s.distributor_slip = lookup(plate, walls.string("distributor_slip"), "distributor condition", walls.where("distributor_slip"));
  }
  s.johnson_jackson.specularity = walls.number("specularity", s.johnson_jackson.specularity, Range::closed(0.0, 1.0));
  s.johnson_jackson.wall_restitution = walls.number("wall_restitution", s.johnson_jackson.wall_restitution, Range::closed(0.0, 1.0));

  // gas and drag
  const fluid::GasProperties gas = gas_case.gas.properties();
  s.gas_density = gas.density;
  s.gas_viscosity = gas.viscosity;
  c.pressure = gas_case.gas.pressure;
  s.drag = gas_case.drag.law();
  s.superficial_velocity = gas_case.gas.inlet_velocity(
      fluid::PackedBed{s.solids.particle_diameter, s.solids.particle_density, 0.4});

  const config::Table time = root.table("time");
  c.end_time = time.number("end", 1.0, Range::positive());
  s.time_step = time.number("step", 2e-5, Range::open_closed(0.0, 1.0));
  s.min_time_step = time.number("min_step", std::min(1e-8, s.time_step), Range::open_closed(0.0, s.time_step));
  c.sample_interval = time.number("sample_interval", 1e-3, Range::positive());
  c.snapshot_interval = time.number("snapshot_interval", 1e-2, Range::positive());
  c.checkpoint_interval = root.table("output").number("checkpoint_every", 10.0 * c.snapshot_interval, Range::positive());

  const config::Table numerics = root.table("numerics");
  s.max_outer_iterations = static_cast<int>(numerics.integer("max_outer_iterations", 30, Range::closed(1, 10000)));
  s.outer_tolerance = numerics.number("outer_tolerance", 1e-5, Range::open(0.0, 1.0));
  s.threads = static_cast<int>(numerics.integer("threads", 1, Range::closed(1, 1024)));
  s.fraction_scheme = lookup(fraction_schemes, numerics.string("fraction_scheme", "upwind"), "volume fraction scheme",
                             numerics.where("fraction_scheme"));
  s.convection_scheme = lookup(fraction_schemes, numerics.string("convection_scheme", "upwind"),
                               "momentum and granular temperature convection scheme", numerics.where("convection_scheme"));

  const config::Table distributor = root.table("distributor");
  DistributorVariation& dv = s.distributor;
  dv.spatial_amplitude = distributor.number("spatial_amplitude", 0.0, Range::closed(0.0, 0.45));
  dv.temporal_amplitude = distributor.number("temporal_amplitude", 0.0, Range::closed(0.0, 0.45));
  dv.correlation_time = distributor.number("correlation_time", dv.correlation_time, Range::positive());
  dv.correlation_length = distributor.number("correlation_length", dv.correlation_length, Range::closed(0.0, 1e3));
  dv.seed = static_cast<std::uint64_t>(distributor.integer("seed", 1, Range::at_least(0)));
  if (dv.spatial_amplitude + dv.temporal_amplitude > 0.45)
    distributor.fail("temporal_amplitude", fmt::format("spatial_amplitude + temporal_amplitude = {} exceeds 0.45",
                                                       dv.spatial_amplitude + dv.temporal_amplitude),
                     "the inflow would fall below 0.1 U somewhere; give smaller relative amplitudes (e.g. 0.05)");

  const config::Table tracers = root.table("tracers");
  const double depth = tracers.number("depth", size.x, Range::positive());
  const Box bed{{0.0, 0.0, 0.0}, {size.x, c.grid.dimension == 2 ? depth : size.y, c.bed_height}};
  const auto default_count = static_cast<long long>(particles_in_bed(bed, c.bed_solids_fraction, s.solids.particle_diameter));
  c.tracer_count = static_cast<std::size_t>(tracers.integer("count", default_count, Range::closed(0, 1e8)));
  c.tracer_seed = static_cast<std::uint64_t>(tracers.integer("seed", 1, Range::at_least(0)));
  c.steps_per_tracer_advance = static_cast<int>(tracers.integer("steps_per_advance", 10, Range::closed(1, 1e6)));
  c.tracer_options.scheme = lookup(tracer_scheme_names, tracers.string("scheme", "heun"), "tracer scheme", tracers.where("scheme"));
  c.tracer_options.dilute_solids_fraction = tracers.number("dilute_solids_fraction", 0.01, Range::closed(0.0, 1.0));
  c.tracer_options.settling_speed = tracers.number("settling_speed", 1.0, Range::non_negative());
  c.background_tracers = tracers.boolean("background", true);

  s.validate(root.where("solids"));
  return c;
}

namespace {

// Work for a background thread, with the OpenMP loops inside it (the tracer advance, the mixing
// analysis) on that thread alone: a team of its own would spin on the core the solver's thread
// needs. On the two-core machine the paper bed took 73.9 s per simulated second with the default
// thread count against 57.0 s with OMP_NUM_THREADS=1 (bench/results/tfm.md).
template <class Work>
std::function<void()> on_this_thread_only(Work work) {
  return [work = std::move(work)]() mutable {
#ifdef _OPENMP
    omp_set_num_threads(1);  // this thread's own setting (an OpenMP ICV per thread)
#endif
    work();
  };
}

}  // namespace

TfmRunResult run_tfm(const TfmCase& tc, const TfmObservers& observers, const TfmRunControl& control) {
  TwoFluidSolver solver(tc.grid, tc.settings);
  TfmRunResult result;
  const double d = tc.settings.solids.particle_diameter;
  TfmLoopState loop;
  if (control.resume) {
    loop = *control.resume;
    solver.set_step_control(loop.step_control);
  } else {
    loop.state = solver.initial_bed(tc.bed_height, tc.bed_solids_fraction, 0.0, tc.initial_granular_temperature,
                                    tc.initial_perturbation, tc.initial_seed);
    loop.initial_solids_volume = solver.solids_volume(loop.state);
    const Box domain = tc.grid.domain();
    const Box static_bed{domain.lower, {domain.upper.x, domain.upper.y, domain.lower.z + tc.bed_height}};
    if (tc.tracer_count > 0)
      loop.tracers = seed_random(solver.solids_view(loop.state), static_bed, tc.tracer_count, tc.tracer_seed);
  }
  TwoFluidState& state = loop.state;
  TracerSet& tracers = loop.tracers;
  auto sample = [&](const TwoFluidStepReport* r) {
    TfmSample x{state.time, solver.pressure_drop(state), solver.bed_height(state), solver.solids_volume(state),
                r ? r->outer_iterations : 0, r ? r->time_step : 0.0};
    loop.samples.push_back(x);
    if (observers.sample) observers.sample(x);
  };
  if (!control.resume) {
    sample(nullptr);
    if (observers.snapshot && !tracers.ids.empty())
      observers.snapshot(to_snapshot(tracers, solver.solids_view(state), state.time, d), loop.steps);
    if (observers.fields) observers.fields(solver, state);
    loop.next_sample = tc.sample_interval;
    loop.next_snapshot = tc.snapshot_interval;
    loop.next_checkpoint = tc.checkpoint_interval;
    loop.at_tracer_start = state;
    loop.tracer_time = state.time;
    loop.since_tracers = 0;
  }
  // The tracer advance in flight on the worker thread reads these two states (the solids
  // velocity at both ends of its interval); declared before the worker, which waits for it when
  // the loop unwinds.
  TwoFluidState tracer_from, tracer_to;
  std::optional<BackgroundTask> worker;
  if (tc.background_tracers && !tracers.ids.empty()) worker.emplace();
  // With background tracers the snapshot observer (on the command line: the dump and the in-line
  // mixing analysis) runs on a thread of its own too, on its own copy of the snapshot, so that
  // neither the solver nor the next tracer advance waits for it.
  std::optional<BackgroundTask> output;
  if (worker && observers.snapshot) output.emplace();
  const auto background_done = [&] {
    if (worker) worker->wait();
    if (output) output->wait();
  };
  double checkpoint_time = -1.0;  // simulated time of the last checkpoint written, s
  const auto checkpoint = [&] {
    if (!control.checkpoint) return;
    background_done();
    loop.step_control = solver.step_control();
    control.checkpoint(loop);
    checkpoint_time = state.time;
  };
  while (state.time < tc.end_time * (1.0 - 1e-12)) {
    const TwoFluidStepReport r = solver.step(state);
    ++loop.steps;
    loop.outer_iterations += static_cast<std::size_t>(r.outer_iterations);
    loop.retries += static_cast<std::size_t>(r.retries);
    if (observers.step) observers.step(r);
    const bool snapshot_due = state.time >= loop.next_snapshot * (1.0 - 1e-12);
    if (!tracers.ids.empty() && (++loop.since_tracers >= tc.steps_per_tracer_advance || snapshot_due)) {
      const double interval = state.time - loop.tracer_time;
      if (worker && !snapshot_due) {
        worker->wait();
        tracer_from = std::move(loop.at_tracer_start);
        tracer_to = state;
        const StaggeredVelocityView from = solver.solids_view(tracer_from), to = solver.solids_view(tracer_to);
        worker->run(on_this_thread_only([&tracers, from, to, &tc, interval] { advance(tracers, from, to, tc.tracer_options, interval); }));
      } else {
        if (worker) worker->wait();
        advance(tracers, solver.solids_view(loop.at_tracer_start), solver.solids_view(state), tc.tracer_options, interval);
      }
      loop.at_tracer_start = state;
      loop.tracer_time = state.time;
      loop.since_tracers = 0;
    }
    if (state.time >= loop.next_sample * (1.0 - 1e-12)) {
      sample(&r);
      loop.next_sample += tc.sample_interval;
    }
    if (snapshot_due) {
      if (observers.snapshot && !tracers.ids.empty()) {
        mixing::Snapshot snapshot = to_snapshot(tracers, solver.solids_view(state), state.time, d);
        if (output)
          output->run(on_this_thread_only(
              [&observers, snapshot = std::move(snapshot), step = loop.steps] { observers.snapshot(snapshot, step); }));
        else
          observers.snapshot(snapshot, loop.steps);
      }
      if (observers.fields) observers.fields(solver, state);
      loop.next_snapshot += tc.snapshot_interval;
    }
    const bool stop = control.stop && control.stop();
    if (state.time >= loop.next_checkpoint * (1.0 - 1e-12)) {
      while (state.time >= loop.next_checkpoint * (1.0 - 1e-12)) loop.next_checkpoint += tc.checkpoint_interval;
      checkpoint();
    } else if (stop) {
      checkpoint();
    }
    if (stop && state.time < tc.end_time * (1.0 - 1e-12)) {
      result.completed = false;
      break;
    }
  }
  background_done();
  // A finished run ends with a checkpoint too, so that it can be continued to a later end time.
  if (result.completed && checkpoint_time != state.time) checkpoint();
  result.steps = loop.steps;
  result.outer_iterations = loop.outer_iterations;
  result.retries = loop.retries;
  result.initial_solids_volume = loop.initial_solids_volume;
  result.final_solids_volume = solver.solids_volume(state);
  result.samples = std::move(loop.samples);
  result.final_state = std::move(state);
  result.tracers = std::move(tracers);
  return result;
}

}  // namespace bedmix::tfm
