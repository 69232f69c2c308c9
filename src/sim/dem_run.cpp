#include "sim/dem_run.hpp"

#include <fmt/format.h>

#include <cmath>
#include <optional>

#include "core/error.hpp"
#include "dem/solver.hpp"
#include "sim/dem_case.hpp"
#include "sim/run_loop.hpp"
#include "sim/run_output.hpp"

namespace bedmix::sim {
namespace {

namespace fs = std::filesystem;

constexpr const char* log_header =
    "time_s,step,translational_J,rotational_J,gravitational_J,spring_J,total_J,contacts,max_overlap_over_radius,"
    "list_builds,dt_over_tc,wall_s\n";

/// The DEM as the run loop (sim/run_loop.hpp) drives it. Its checkpoint: the frame count (u64),
/// then dem::Solver::save_state.
class DemModel final : public ModelRun {
 public:
  explicit DemModel(config::CaseFile& file) : c_(read_dem_case(file)) {
    outputs_.name = "dem";
    outputs_.formats = c_.output.formats;
    outputs_.periodic = c_.solver.domain.periodic;
    outputs_.series_file = "log.csv";
    outputs_.series_header = log_header;
    outputs_.text_log = false;
    outputs_.inline_mixing = false;  // bedmix study runs `bedmix mix` on the dumps
    outputs_.particles = c_.particles.size();
    outputs_.picture_title = fmt::format("{} (DEM)", file.source_name());
    result_.particles = c_.particles.size();
  }

  RunSummary& summary() override { return result_; }
  RunResult& result() { return result_; }
  const ModelOutputs& outputs() const override { return outputs_; }
  Schedule schedule() const override {
    return {c_.dt, std::llround(c_.end / c_.dt), c_.end, c_.output.every, c_.output.log_every, c_.output.checkpoint_every};
  }

  void build() override {
    solver_.emplace(c_.solver, std::move(c_.particles));
    const dem::TimeStepHealth health = check_time_step(*solver_, c_);
    if (health.suspect)
      result_.warnings.push_back(fmt::format(
          "time.step = {:.4g} s is {:.3g} of the contact time t_c = {:.4g} s; above t_c/20 = {:.4g} s contacts are "
          "resolved by fewer than 20 steps and restitution is less accurate", c_.dt, health.ratio, health.contact_time,
          health.contact_time / 20.0));
  }
  bool load_state(std::istream& in, const std::string& where, LoopCounters& counters) override {
    counters.frames = counters.particle_frames = read_frame_count(in, where, [&](std::istream& s) { solver_->load_state(s); });
    return true;
  }
  void save_state(std::ostream& out, const LoopCounters& counters) override {
    write_frame_count(out, counters.frames);
    solver_->save_state(out);
  }

  void step() override { solver_->step(c_.dt); }
  double time() const override { return solver_->time(); }
  long long steps() const override { return solver_->step_count(); }
  std::string status() const override {
    return fmt::format("t = {:.4g} s, {} contacts", solver_->time(), solver_->contact_count());
  }

  std::optional<ParticleFrameData> particle_frame() override {
    return particle_frame_data(solver_->particles(), c_.solver.domain.box, solver_->time(), solver_->step_count());
  }
  std::string series_row(double wall) override {
    const dem::Solver& solver = *solver_;
    const dem::Energies e = solver.energies();
    return fmt::format("{:.10g},{},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{},{:.6g},{},{:.4g},{:.3f}\n", solver.time(),
                       solver.step_count(), e.translational, e.rotational, e.gravitational,
                       e.normal_spring + e.tangential_spring, e.total(), solver.contact_count(),
                       solver.max_overlap_ratio(), solver.rebuild_count(), c_.dt / solver.contact_time(), wall);
  }
  void finish(const RunContext& context) override {
    // A 3D bed is drawn as a slice of 3 diameters about the mid-plane in y, as the CFD-DEM run draws it.
    const auto& radius = solver_->particles().radius;
    outputs_.picture_slab = radius.empty() ? 0.0 : 3.0 * 2.0 * radius.front();
    result_.frames = context.counters.frames;
    if (result_.wall_seconds > 0.0)
      result_.particle_steps_per_second = static_cast<double>(result_.particles) *
                                          static_cast<double>(result_.steps - context.first_step) / result_.wall_seconds;
  }

 private:
  DemCase c_;
  ModelOutputs outputs_;
  RunResult result_;
  std::optional<dem::Solver> solver_;
};

}  // namespace

RunResult run_dem_case(config::CaseFile& file, const RunOptions& options) {
  DemModel model(file);
  run_model(model, file, options);
  return std::move(model.result());
}

}  // namespace bedmix::sim
