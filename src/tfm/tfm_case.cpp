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
