#include "sim/dem_run.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <numeric>
#include <sstream>

#include "core/error.hpp"
#include "dem/solver.hpp"
#include "sim/dem_case.hpp"
#include "sim/run_output.hpp"

namespace bedmix::sim {
namespace {

namespace fs = std::filesystem;

/// Writes one particle frame in every requested format, particles ordered by id.
void write_frame(const fs::path& out_dir, const DemCase& c, const dem::Solver& solver, std::size_t frame) {
  const ParticleFrame how{c.output.formats, c.solver.domain.periodic, solver.step_count()};
  write_particle_frame(out_dir, how, solver.particles(),
                       particle_snapshot(solver.particles(), c.solver.domain.box, solver.time()), frame);
}

constexpr const char* log_header =
    "time_s,step,translational_J,rotational_J,gravitational_J,spring_J,total_J,contacts,max_overlap_over_radius,"
    "list_builds,dt_over_tc,wall_s\n";

std::string log_line(const dem::Solver& solver, double dt, double wall) {
  const dem::Energies e = solver.energies();
  return fmt::format("{:.10g},{},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{},{:.6g},{},{:.4g},{:.3f}\n", solver.time(),
                     solver.step_count(), e.translational, e.rotational, e.gravitational,
                     e.normal_spring + e.tangential_spring, e.total(), solver.contact_count(),
                     solver.max_overlap_ratio(), solver.rebuild_count(), dt / solver.contact_time(), wall);
}

}  // namespace

RunResult run_dem_case(config::CaseFile& file, const RunOptions& options) {
  DemCase c = read_dem_case(file);
  file.check_unused();
  if (options.warning)
    for (const auto& w : file.warnings()) options.warning(w);
  if (options.check_only) return {};
  RunResult result;
  result.particles = c.particles.size();
  dem::Solver solver(c.solver, std::move(c.particles));
  const dem::TimeStepHealth health = check_time_step(solver, c);
  if (health.suspect)
    result.warnings.push_back(fmt::format(
        "time.step = {:.4g} s is {:.3g} of the contact time t_c = {:.4g} s; above t_c/20 = {:.4g} s contacts are "
        "resolved by fewer than 20 steps and restitution is less accurate", c.dt, health.ratio, health.contact_time,
        health.contact_time / 20.0));

  const fs::path out_dir = options.out_dir;
  create_output_dirs(out_dir, {"dump", "vtk", "checkpoint"});

  const auto steps_of = [&](double seconds) { return std::max<long long>(1, std::llround(seconds / c.dt)); };
  const long long total_steps = std::llround(c.end / c.dt);
  const long long frame_steps = steps_of(c.output.every);
  const long long log_steps = steps_of(c.output.log_every);
  const long long checkpoint_steps = steps_of(c.output.checkpoint_every);

  std::uint64_t frames = 0;
  std::vector<double> frame_times;
  if (options.resume) {
    frames = read_checkpoint(out_dir, [&](std::istream& in) { solver.load_state(in); });
    trim_log(out_dir / "log.csv", solver.step_count());
    for (std::uint64_t f = 0; f < frames; ++f)
      frame_times.push_back(static_cast<double>(std::min(total_steps, static_cast<long long>(f) * frame_steps)) * c.dt);
  } else {
    auto out = open_output(out_dir / "case.toml");
    out << file.to_toml();
    auto log = open_output(out_dir / "log.csv");
    log << log_header;
  }

  auto log = open_output(out_dir / "log.csv", std::ios::app);
  const auto start = std::chrono::steady_clock::now();
  const auto wall = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  auto last_report = start;
  const long long first_step = solver.step_count();
  const auto output_due = [&](long long step) {
    if (step % frame_steps == 0 || step == total_steps) {
      write_frame(out_dir, c, solver, frames);
      frame_times.push_back(static_cast<double>(step) * c.dt);  // nominal, as rebuilt on resume
      ++frames;
      if (std::find(c.output.formats.begin(), c.output.formats.end(), "vtk") != c.output.formats.end())
        write_pvd_series(out_dir, "particles", "particles", "vtp", frame_times);
    }
    if (step % log_steps == 0 || step == total_steps) log << log_line(solver, c.dt, wall()) << std::flush;
  };
  if (!options.resume) output_due(0);

  long long step = solver.step_count();
  while (step < total_steps) {
    solver.step(c.dt);
    ++step;
    output_due(step);
    const bool stop = (options.stop_requested && options.stop_requested->load()) ||
                      (options.stop_after_steps >= 0 && step - first_step >= options.stop_after_steps);
    if (step % checkpoint_steps == 0 || stop || step == total_steps)  // the last one: to continue to a later end
      write_checkpoint(out_dir, frames, [&](std::ostream& out) { solver.save_state(out); });
    if (stop) break;
    if (options.progress && std::chrono::steady_clock::now() - last_report > std::chrono::milliseconds(250)) {
      last_report = std::chrono::steady_clock::now();
      options.progress->report(solver.time(), c.end,
                               fmt::format("t = {:.4g} s, {} contacts", solver.time(), solver.contact_count()));
    }
  }
  if (options.progress) options.progress->finish();
  result.completed = step >= total_steps;
  result.time = solver.time();
  result.steps = step;
  result.frames = frames;
  result.wall_seconds = wall();
  if (result.wall_seconds > 0.0)
    result.particle_steps_per_second =
        static_cast<double>(result.particles) * static_cast<double>(step - first_step) / result.wall_seconds;
  if (result.completed && options.pictures) {
    // A 3D bed is drawn as a slice of 3 diameters about the mid-plane in y, as the CFD-DEM run draws it.
    const auto& radius = solver.particles().radius;
    const double slab = radius.empty() ? 0.0 : 3.0 * 2.0 * radius.front();
    for (auto& w : write_run_pictures(out_dir, fmt::format("{} (DEM)", file.source_name()), slab))
      result.warnings.push_back(std::move(w));
  }
  return result;
}

}  // namespace bedmix::sim
