#include "tfm/tfm_case.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <fmt/format.h>
#include <optional>
#include <string_view>
#include <utility>

#include "core/background_task.hpp"
#include "core/error.hpp"

namespace bedmix::tfm {

TfmStepper::TfmStepper(const TfmCase& tc, const TfmLoopState* resume) : case_(tc), solver_(tc.grid, tc.settings) {
  if (resume) {
    loop_ = *resume;
    solver_.set_step_control(loop_.step_control);
  } else {
    loop_.state = solver_.initial_bed(tc.bed_height, tc.bed_solids_fraction, 0.0, tc.initial_granular_temperature,
                                      tc.initial_perturbation, tc.initial_seed);
    loop_.initial_solids_volume = solver_.solids_volume(loop_.state);
    const Box domain = tc.grid.domain();
    const Box static_bed{domain.lower, {domain.upper.x, domain.upper.y, domain.lower.z + tc.bed_height}};
    if (tc.tracer_count > 0)
      loop_.tracers = seed_random(solver_.solids_view(loop_.state), static_bed, tc.tracer_count, tc.tracer_seed);
    loop_.at_tracer_start = loop_.state;
    loop_.tracer_time = loop_.state.time;
    loop_.since_tracers = 0;
  }
  if (tc.background_tracers && has_tracers()) worker_.emplace();
}

TwoFluidStepReport TfmStepper::step() {
  const TwoFluidStepReport r = solver_.step(loop_.state);
  ++loop_.steps;
  loop_.outer_iterations += static_cast<std::size_t>(r.outer_iterations);
  loop_.retries += static_cast<std::size_t>(r.retries);
  return r;
}

void TfmStepper::advance_tracers(bool snapshot_due) {
  if (!has_tracers() || !(++loop_.since_tracers >= case_.steps_per_tracer_advance || snapshot_due)) return;
  const double interval = loop_.state.time - loop_.tracer_time;
  if (worker_ && !snapshot_due) {
    worker_->wait();
    tracer_from_ = std::move(loop_.at_tracer_start);
    tracer_to_ = loop_.state;
    const StaggeredVelocityView from = solver_.solids_view(tracer_from_), to = solver_.solids_view(tracer_to_);
    worker_->run(on_this_thread_only([&tracers = loop_.tracers, from, to, &tc = case_, interval] {
      advance(tracers, from, to, tc.tracer_options, interval);
    }));
  } else {
    if (worker_) worker_->wait();
    advance(loop_.tracers, solver_.solids_view(loop_.at_tracer_start), solver_.solids_view(loop_.state),
            case_.tracer_options, interval);
  }
  loop_.at_tracer_start = loop_.state;
  loop_.tracer_time = loop_.state.time;
  loop_.since_tracers = 0;
}

void TfmStepper::wait() {
  if (worker_) worker_->wait();
}

TfmSample TfmStepper::sample(const TwoFluidStepReport* r) {
  const TwoFluidState& state = loop_.state;
  TfmSample x{state.time, solver_.pressure_drop(state), solver_.bed_height(state), solver_.solids_volume(state),
              r ? r->outer_iterations : 0, r ? r->time_step : 0.0};
  loop_.samples.push_back(x);
  return x;
}

mixing::Snapshot TfmStepper::tracer_snapshot() const {
  return to_snapshot(loop_.tracers, solver_.solids_view(loop_.state), loop_.state.time,
                     case_.settings.solids.particle_diameter);
}

TfmLoopState& TfmStepper::checkpoint_state() {
  wait();
  loop_.step_control = solver_.step_control();
  return loop_;
}

TfmRunResult run_tfm(const TfmCase& tc, const TfmObservers& observers, const TfmRunControl& control) {
  TfmStepper run(tc, control.resume);
  TfmRunResult result;
  TfmLoopState& loop = run.loop();
  const auto sample = [&](const TwoFluidStepReport* r) {
    const TfmSample x = run.sample(r);
    if (observers.sample) observers.sample(x);
  };
  if (!control.resume) {
    sample(nullptr);
    if (observers.snapshot && run.has_tracers()) observers.snapshot(run.tracer_snapshot(), loop.steps);
    if (observers.fields) observers.fields(run.solver(), run.state());
    loop.next_sample = tc.sample_interval;
    loop.next_snapshot = tc.snapshot_interval;
    loop.next_checkpoint = tc.checkpoint_interval;
  }
  // With background tracers the snapshot observer (a dump and an in-line mixing analysis) runs on
  // a thread of its own too, on its own copy of the snapshot, so that neither the solver nor the
  // next tracer advance waits for it.
  std::optional<BackgroundTask> output;
  if (run.background() && observers.snapshot) output.emplace();
  const auto background_done = [&] {
    run.wait();
    if (output) output->wait();
  };
  double checkpoint_time = -1.0;  // simulated time of the last checkpoint written, s
  const auto checkpoint = [&] {
    if (!control.checkpoint) return;
    background_done();
    control.checkpoint(run.checkpoint_state());
    checkpoint_time = run.state().time;
  };
  while (run.state().time < tc.end_time * (1.0 - 1e-12)) {
    const TwoFluidStepReport r = run.step();
    if (observers.step) observers.step(r);
    const double time = run.state().time;
    const bool snapshot_due = time >= loop.next_snapshot * (1.0 - 1e-12);
    run.advance_tracers(snapshot_due);
    if (time >= loop.next_sample * (1.0 - 1e-12)) {
      sample(&r);
      loop.next_sample += tc.sample_interval;
    }
    if (snapshot_due) {
      if (observers.snapshot && run.has_tracers()) {
        mixing::Snapshot snapshot = run.tracer_snapshot();
        if (output)
          output->run(on_this_thread_only(
              [&observers, snapshot = std::move(snapshot), step = loop.steps] { observers.snapshot(snapshot, step); }));
        else
          observers.snapshot(snapshot, loop.steps);
      }
      if (observers.fields) observers.fields(run.solver(), run.state());
      loop.next_snapshot += tc.snapshot_interval;
    }
    const bool stop = control.stop && control.stop();
    if (time >= loop.next_checkpoint * (1.0 - 1e-12)) {
      while (time >= loop.next_checkpoint * (1.0 - 1e-12)) loop.next_checkpoint += tc.checkpoint_interval;
      checkpoint();
    } else if (stop) {
      checkpoint();
    }
    if (stop && time < tc.end_time * (1.0 - 1e-12)) {
      result.completed = false;
      break;
    }
  }
  background_done();
  // A finished run ends with a checkpoint too, so that it can be continued to a later end time.
  if (result.completed && checkpoint_time != run.state().time) checkpoint();
  result.steps = loop.steps;
  result.outer_iterations = loop.outer_iterations;
  result.retries = loop.retries;
  result.initial_solids_volume = loop.initial_solids_volume;
  result.final_solids_volume = run.solver().solids_volume(loop.state);
  result.samples = std::move(loop.samples);
  result.final_state = std::move(loop.state);
  result.tracers = std::move(loop.tracers);
  return result;
}

}  // namespace bedmix::tfm
