#pragma once
// A two-fluid-model case as typed values (SI units), and a library-level run that advances the bed,
// moves the tracers with the solids and hands back time series and tracer snapshots (no files: the
// caller writes them). The case file's keys are read into it by sim::read_tfm_case (sim/tfm_case.hpp;
// docs/case-files.md, "Two-fluid cases"); this component never reads a case file.
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "core/background_task.hpp"
#include "core/box.hpp"
#include "mixing/snapshot.hpp"
#include "tfm/tracers.hpp"
#include "tfm/two_fluid.hpp"

namespace bedmix::tfm {

struct TfmCase {
  fluid::Grid grid;
  TwoFluidSettings settings;
  double pressure = 1e5;   ///< operating pressure, Pa (for the record)
  double end_time = 1.0;   ///< s
  double sample_interval = 1e-3;    ///< s between samples of the time series (output.log_every)
  double snapshot_interval = 1e-2;  ///< s between tracer snapshots and fields (output.every)
  double checkpoint_interval = 0.1;  ///< s of simulated time between checkpoints
  double bed_height = 0.025;
  double bed_solids_fraction = 0.58;
  double initial_granular_temperature = 1e-4;
  double initial_perturbation = 0.02;  ///< relative random variation of the static bed's eps_s
  std::uint64_t initial_seed = 1;
  // tracers
  std::size_t tracer_count = 0;
  std::uint64_t tracer_seed = 1;
  int steps_per_tracer_advance = 10;
  TracerOptions tracer_options;
  /// Advance the tracers on a second thread while the solver takes its next steps (the tracers do
  /// not act on the flow, so the results are the same either way; only the wall time differs).
  bool background_tracers = true;
};

/// One sample of the bed's time series.
struct TfmSample {
  double time = 0.0;
  double pressure_drop = 0.0;  ///< Pa, distributor to outlet
  double bed_height = 0.0;     ///< m
  double solids_volume = 0.0;  ///< m3
  int outer_iterations = 0;
  double time_step = 0.0;
};

/// Callbacks of a run (all optional). The library never prints.
struct TfmObservers {
  std::function<void(const TfmSample&)> sample;
  /// Every tracer snapshot with the number of steps taken so far. With background tracers it runs
  /// on a thread of its own, one snapshot at a time and in order, while the loop goes on calling
  /// the other observers: it must not share unsynchronised state with them (run_tfm waits for
  /// it before every checkpoint and at the end, and rethrows what it threw).
  std::function<void(const mixing::Snapshot&, std::size_t step)> snapshot;
  /// The fields at t = 0 and at every snapshot time (also when there are no tracers).
  std::function<void(const TwoFluidSolver&, const TwoFluidState&)> fields;
  /// After every accepted step (for progress reports).
  std::function<void(const TwoFluidStepReport&)> step;
};

/// Everything the run's time loop carries from one step to the next. A checkpoint holds it
/// (tfm/checkpoint.hpp), and run_tfm continued from it goes on bit for bit as the run would have.
struct TfmLoopState {
  TwoFluidState state;
  TwoFluidState at_tracer_start;  ///< the fields at the start of the tracers' current interval
  TracerSet tracers;
  double tracer_time = 0.0;       ///< time of at_tracer_start, s
  int since_tracers = 0;          ///< solver steps since the tracers last moved
  double next_sample = 0.0, next_snapshot = 0.0, next_checkpoint = 0.0;  ///< s
  TwoFluidSolver::StepControl step_control;
  std::size_t steps = 0, outer_iterations = 0, retries = 0;
  double initial_solids_volume = 0.0;
  std::vector<TfmSample> samples;  ///< every sample so far
};

/// How a run starts and stops (all optional): from a checkpoint instead of the static bed, with
/// a checkpoint every `tfm_case.checkpoint_interval` of simulated time, and stopping (with a
/// checkpoint) as soon as `stop` says so after a step.
struct TfmRunControl {
  const TfmLoopState* resume = nullptr;
  std::function<void(const TfmLoopState&)> checkpoint;
  std::function<bool()> stop;
};

struct TfmRunResult {
  bool completed = true;  ///< reached end_time (false: stopped by TfmRunControl::stop)
  std::vector<TfmSample> samples;
  std::size_t steps = 0;
  std::size_t outer_iterations = 0;
  std::size_t retries = 0;
  double initial_solids_volume = 0.0;
  double final_solids_volume = 0.0;
  TwoFluidState final_state;
  TracerSet tracers;
};

/// The bed and its tracers one accepted step at a time: what run_tfm's loop (and sim's run loop,
/// sim/tfm_run.cpp) steps, without their schedules of outputs. The tracers move every
/// `steps_per_tracer_advance` solver steps with the solids velocity at both ends of that interval
/// (second order, docs/tfm.md), on a worker thread with `background_tracers`.
class TfmStepper {
 public:
  /// From the static bed with the tracers seeded in it, or from a checkpoint's loop state.
  explicit TfmStepper(const TfmCase& tfm_case, const TfmLoopState* resume = nullptr);
  TfmStepper(const TfmStepper&) = delete;
  TfmStepper& operator=(const TfmStepper&) = delete;

  /// One accepted solver step (the loop state's counters follow it).
  TwoFluidStepReport step();
  /// After step(): moves the tracers when `steps_per_tracer_advance` steps have passed since they
  /// last moved, or now when `snapshot_due` (then on this thread, so that the snapshot sees them).
  void advance_tracers(bool snapshot_due);
  /// Waits for the tracer advance in flight.
  void wait();
  /// A sample of the bed now, appended to the loop state's samples (`r`: the step's report; null at t = 0).
  TfmSample sample(const TwoFluidStepReport* r);
  bool has_tracers() const { return !loop_.tracers.ids.empty(); }
  /// Runs the tracers on a worker thread (background_tracers and tracers to move).
  bool background() const { return worker_.has_value(); }
  /// The tracers as a mixing snapshot (after wait() or a snapshot-due advance).
  mixing::Snapshot tracer_snapshot() const;
  /// The loop state as a checkpoint holds it (waits for the tracers; the solver's step control in it).
  TfmLoopState& checkpoint_state();
  /// The loop state (the caller may move out of it at the end, after wait()).
  TfmLoopState& loop() { return loop_; }
  const TfmLoopState& loop() const { return loop_; }
  const TwoFluidSolver& solver() const { return solver_; }
  const TwoFluidState& state() const { return loop_.state; }

 private:
  const TfmCase& case_;
  TwoFluidSolver solver_;
  TfmLoopState loop_;
  // The tracer advance in flight on the worker reads these two states (the solids velocity at both
  // ends of its interval); declared before the worker, which waits for it when destroyed.
  TwoFluidState tracer_from_, tracer_to_;
  std::optional<BackgroundTask> worker_;
};

/// Runs the case from the static bed to `end_time`: tracers seeded in the static bed, advanced
/// every `steps_per_tracer_advance` solver steps with the solids velocity at both ends of that
/// interval (second order, docs/tfm.md; on a second thread with `background_tracers`, joined
/// before every snapshot, checkpoint and the end), snapshots as mixing::Snapshot at `snapshot_interval`
/// (handed to the snapshot observer on a third thread with `background_tracers`).
/// With `control.resume`, the loop continues from that state (no initial sample, snapshot or
/// fields; the observers see only what follows).
TfmRunResult run_tfm(const TfmCase& tfm_case, const TfmObservers& observers = {}, const TfmRunControl& control = {});

}  // namespace bedmix::tfm
