#include "sim/tfm_run.hpp"

#include <fmt/format.h>

#include <array>
#include <fstream>
#include <optional>

#include "core/error.hpp"
#include "fluid/bed_diagnostics.hpp"
#include "io/vtk.hpp"
#include "sim/run_loop.hpp"
#include "sim/run_output.hpp"
#include "sim/tfm_case.hpp"
#include "tfm/checkpoint.hpp"
#include "tfm/tfm_case.hpp"

namespace bedmix::sim {
namespace {

namespace fs = std::filesystem;

/// Cell-centred copies of the two-fluid fields in the layout io::write_vtr_cells takes; a face
/// velocity component is the mean of the cell's two faces along its axis.
void write_tfm_fields(std::ostream& out, const fluid::Grid& grid, const tfm::TwoFluidState& state) {
  std::array<std::vector<double>, 3> nodes;
  for (std::size_t a = 0; a < 3; ++a)
    for (int i = 0; i <= grid.cells[a]; ++i) nodes[a].push_back(grid.origin[a] + i * grid.spacing[a]);
  const int nx = grid.cells[0], ny = grid.cells[1], nz = grid.cells[2];
  const std::size_t n = static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny) * static_cast<std::size_t>(nz);
  std::vector<Vec3> gas(n), solids(n);
  for (int a = 0; a < 3; ++a) {
    if (!grid.is_active(a)) continue;
    const auto sa = static_cast<std::size_t>(a);
    std::array<int, 3> faces{nx, ny, nz};
    faces[sa] += 1;
    const auto face = [&](int i, int j, int k) {
      return static_cast<std::size_t>(i) +
             static_cast<std::size_t>(faces[0]) * (static_cast<std::size_t>(j) + static_cast<std::size_t>(faces[1]) * static_cast<std::size_t>(k));
    };
    for (int k = 0; k < nz; ++k)
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
          const std::size_t c = static_cast<std::size_t>(i) + static_cast<std::size_t>(nx) * (static_cast<std::size_t>(j) + static_cast<std::size_t>(ny) * static_cast<std::size_t>(k));
          const std::size_t lo = face(i, j, k), hi = face(i + (a == 0), j + (a == 1), k + (a == 2));
          gas[c][sa] = 0.5 * (state.gas_velocity[sa][lo] + state.gas_velocity[sa][hi]);
          solids[c][sa] = 0.5 * (state.solids_velocity[sa][lo] + state.solids_velocity[sa][hi]);
        }
  }
  std::vector<double> gas_fraction(state.solids_fraction.size());
  for (std::size_t c = 0; c < gas_fraction.size(); ++c) gas_fraction[c] = 1.0 - state.solids_fraction[c];
  const std::array<io::VtkScalars, 4> scalars{{{"solids_fraction", state.solids_fraction},
                                               {"gas_fraction", gas_fraction},
                                               {"pressure", state.pressure},
                                               {"granular_temperature", state.granular_temperature}}};
  const std::array<io::VtkVectors, 2> vectors{{{"gas_velocity", gas}, {"solids_velocity", solids}}};
  io::write_vtr_cells(out, nodes[0], nodes[1], nodes[2], scalars, vectors);
}

constexpr const char* series_header =
    "time_s,pressure_drop_Pa,bed_height_m,solids_volume_m3,outer_iterations,time_step_s,bed_solids_fraction\n";

/// The two-fluid model as the run loop (sim/run_loop.hpp) drives it: tfm::TfmStepper's steps, the
/// loop's times of sampling, snapshots and checkpoints kept in its checkpoint (tfm/checkpoint.hpp,
/// followed by the tracer frame count and the field frames' times).
class TfmModel final : public ModelRun {
 public:
  explicit TfmModel(config::CaseFile& file) : tc_(read_tfm_case(file.root())) {
    outputs_.name = "tfm";
    outputs_.formats = {"lammps"};
    outputs_.particle_stem = "tracers";
    outputs_.fields_stem = "fields";
    outputs_.series_file = "timeseries.csv";
    outputs_.series_header = series_header;
    outputs_.frames_are = "tracer snapshots";
    outputs_.particles = tc_.tracer_count;
    outputs_.frames_in_background = tc_.background_tracers && tc_.tracer_count > 0;
    outputs_.picture_title = fmt::format("{}, tracers (two-fluid model)", file.source_name());
    result_.pressure = tc_.pressure;
    result_.tracers = tc_.tracer_count;
    const Box domain = tc_.grid.domain();
    bed_area_ = (domain.upper.x - domain.lower.x) * (domain.upper.y - domain.lower.y);
  }

  RunSummary& summary() override { return result_; }
  TfmRunResult& result() { return result_; }
  const ModelOutputs& outputs() const override { return outputs_; }
  Schedule schedule() const override {
    Schedule s;
    s.end = tc_.end_time;
    s.frame_every = tc_.snapshot_interval;
    s.log_every = tc_.sample_interval;
    s.checkpoint_every = tc_.checkpoint_interval;
    return s;
  }

  void start_fresh() override { run_.emplace(tc_); }
  bool load_state(std::istream& in, const std::string& where, LoopCounters& counters) override {
    const tfm::TfmLoopState loop = tfm::read_checkpoint_header_and_state(in, tc_.grid, where);
    const auto frames = tfm::read_numbers(in, where);
    counters.frame_times = tfm::read_numbers(in, where);
    tfm::read_end_mark(in, where);
    if (frames.size() != 1) throw Error("the checkpoint's counters are damaged", where, "run the case again from the start");
    counters.particle_frames = static_cast<std::uint64_t>(frames[0]);
    counters.frames = counters.frame_times.size();
    counters.next_log = loop.next_sample;
    counters.next_frame = loop.next_snapshot;
    counters.next_checkpoint = loop.next_checkpoint;
    run_.emplace(tc_, &loop);
    return true;
  }
  void save_state(std::ostream& out, const LoopCounters& counters) override {
    tfm::TfmLoopState& loop = run_->checkpoint_state();
    loop.next_sample = counters.next_log;
    loop.next_snapshot = counters.next_frame;
    loop.next_checkpoint = counters.next_checkpoint;
    tfm::write_checkpoint_header_and_state(out, tc_.grid, loop);
    tfm::write_numbers(out, {static_cast<double>(counters.particle_frames)});
    tfm::write_numbers(out, counters.frame_times);
    tfm::write_end_mark(out);
  }

  void step() override {
    report_ = run_->step();
    // Steps that needed a smaller time step are logged with the reason of their last halving: the
    // first 20 of them, then every 100th, so that a stalling run says what stalls it without
    // flooding the log.
    const tfm::TwoFluidStepReport& r = *report_;
    if (log_ && r.retries > 0 && (++retried_steps_ <= 20 || retried_steps_ % 100 == 0))
      *log_ << fmt::format("t = {:.6g} s: step accepted at dt = {:.3g} s after {} halving(s) (retried step {}); last failure: {}\n",
                           r.time, r.time_step, r.retries, retried_steps_, r.retry_reason);
  }
  void end_step(const Due& due) override { run_->advance_tracers(due.frame); }
  double time() const override { return run_->state().time; }
  long long steps() const override { return static_cast<long long>(run_->loop().steps); }
  std::string status() const override {
    return report_ ? fmt::format("t = {:.4g} s, dt = {:.3g} s, {} iterations", report_->time, report_->time_step,
                                 report_->outer_iterations)
                   : std::string();
  }

  std::optional<ParticleFrameData> particle_frame() override {
    if (!run_->has_tracers()) return std::nullopt;
    ParticleFrameData d;
    d.snapshot = run_->tracer_snapshot();
    if (tc_.grid.dimension == 2)
      for (auto& p : d.snapshot.positions) p.y = 0.0;  // a 2D x-z bed is written with y = 0
    d.timestep = steps();
    return d;
  }
  void write_fields(const fs::path& file) override {
    auto out = open_output(file);
    write_tfm_fields(out, run_->solver().grid(), run_->state());
  }
  std::string series_row(double) override {
    const tfm::TfmSample s = run_->sample(report_ ? &*report_ : nullptr);
    const double bed_fraction = fluid::bed_solids_fraction(s.solids_volume, bed_area_, s.bed_height);
    return fmt::format("{:.10g},{:.10g},{:.6g},{:.10g},{},{:.6g},{:.6g}\n", s.time, s.pressure_drop, s.bed_height,
                       s.solids_volume, s.outer_iterations, s.time_step, bed_fraction);
  }
  /// Keeps the header and a row per sample of the checkpoint (the series has no step column).
  void trim_series(const fs::path& file) const override {
    const std::size_t rows = run_->loop().samples.size();
    std::ifstream in(file, std::ios::binary);
    std::string line, kept = series_header;
    std::getline(in, line);  // header
    for (std::size_t k = 0; k < rows && std::getline(in, line); ++k) kept += line + "\n";
    in.close();
    auto out = open_output(file);
    out << kept;
  }

  void log_start(std::ostream& log) override {
    log_ = &log;
    log << fmt::format("bedmix run: two-fluid model, {}D grid {} x {} x {} cells, p = {:.6g} Pa, u_0 = {:.6g} m/s, "
                       "dt = {:.3g} s, to t = {:.6g} s, {} tracers\n",
                       tc_.grid.dimension, tc_.grid.cells[0], tc_.grid.cells[1], tc_.grid.cells[2], tc_.pressure,
                       tc_.settings.superficial_velocity, tc_.settings.time_step, tc_.end_time, tc_.tracer_count);
  }
  void log_resumed(std::ostream& log, const RunContext& context) override {
    log_ = &log;
    log << fmt::format("resumed from checkpoint/state.bin at t = {:.6g} s (step {}, {} tracer snapshots)\n", time(), steps(),
                       context.counters.particle_frames);
  }
  void finish(const RunContext& context) override {
    run_->wait();
    const tfm::TfmLoopState& loop = run_->loop();
    result_.retries = loop.retries;
    result_.snapshots = context.counters.particle_frames;
    initial_volume_ = loop.initial_solids_volume;
    final_volume_ = run_->solver().solids_volume(loop.state);
    if (initial_volume_ > 0.0) result_.solids_volume_change = (final_volume_ - initial_volume_) / initial_volume_;
    result_.bed_weight_per_area = (tc_.settings.solids.particle_density - tc_.settings.gas_density) *
                                  -tc_.settings.gravity.z * initial_volume_ / bed_area_;
    std::vector<double> pressure_drops;
    for (const tfm::TfmSample& s : loop.samples) pressure_drops.push_back(s.pressure_drop);
    result_.mean_pressure_drop = fluid::second_half_mean(pressure_drops).value_or(0.0);
  }
  void log_end(std::ostream& log, const RunContext& context) override {
    const std::uint64_t frames = context.counters.particle_frames;
    if (!result_.completed) {
      log << fmt::format("stopped at t = {:.6g} s after {} steps with a checkpoint (continue with bedmix run --resume); "
                         "mixing results of its {} tracer snapshots written\n",
                         result_.time, result_.steps, frames);
      return;
    }
    log << fmt::format("reached t = {:.6g} s in {} steps ({} retries), {} tracer snapshots, {} field frames\n", result_.time,
                       result_.steps, result_.retries, frames, context.counters.frames)
        << fmt::format("solids volume {:.10g} -> {:.10g} m3 (relative change {:.3g})\n", initial_volume_, final_volume_,
                       result_.solids_volume_change)
        << fmt::format("mean pressure drop over the second half {:.6g} Pa; bed weight per area {:.6g} Pa\n",
                       result_.mean_pressure_drop, result_.bed_weight_per_area)
        << fmt::format("wall time {:.3f} s\n", result_.wall_seconds);
  }

 private:
  tfm::TfmCase tc_;
  ModelOutputs outputs_;
  TfmRunResult result_;
  double bed_area_ = 0.0;
  std::optional<tfm::TfmStepper> run_;
  std::optional<tfm::TwoFluidStepReport> report_;  // of the last step
  std::size_t retried_steps_ = 0;
  std::ostream* log_ = nullptr;
  double initial_volume_ = 0.0, final_volume_ = 0.0;
};

}  // namespace

TfmRunResult run_tfm_case(config::CaseFile& file, const RunOptions& options) {
  TfmModel model(file);
  run_model(model, file, options);
  return std::move(model.result());
}

}  // namespace bedmix::sim
