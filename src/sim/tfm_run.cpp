#include "sim/tfm_run.hpp"

#include <fmt/format.h>

#include <array>
#include <chrono>
#include <fstream>
#include <optional>

#include "core/constants.hpp"
#include "core/error.hpp"
#include "fluid/bed_diagnostics.hpp"
#include "io/frame_reader.hpp"
#include "io/lammps_dump.hpp"
#include "io/vtk.hpp"
#include "mixing/analysis.hpp"
#include "mixing/fit.hpp"
#include "sim/run_output.hpp"
#include "tfm/checkpoint.hpp"
#include "sim/tfm_case.hpp"
#include "tfm/tfm_case.hpp"

namespace bedmix::sim {
namespace {

namespace fs = std::filesystem;

/// Cell-centred copies of the two-fluid fields in the layout io::write_vtr_cells takes; a face
/// velocity component is the mean of the cell's two faces along its axis.
void write_fields(std::ostream& out, const fluid::Grid& grid, const tfm::TwoFluidState& state) {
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

/// What the results folder's writers count, kept in the checkpoint after the loop state.
struct OutputCounters {
  std::size_t frames = 0;             ///< tracer dumps written
  std::vector<double> field_times;    ///< times of vtk/fields_NNNNNN.vtr, in order
};

void write_checkpoint(const fs::path& out_dir, const fluid::Grid& grid, const tfm::TfmLoopState& loop,
                      const OutputCounters& counters) {
  const fs::path dir = out_dir / "checkpoint";
  const fs::path tmp = dir / "state.bin.tmp";
  {
    auto out = open_output(tmp);
    tfm::write_checkpoint_header_and_state(out, grid, loop);
    tfm::write_numbers(out, {static_cast<double>(counters.frames)});
    tfm::write_numbers(out, counters.field_times);
    tfm::write_end_mark(out);
    out.flush();
    if (!out) throw Error("could not write the checkpoint", tmp.string(), "check the disk space", ErrorKind::runtime);
  }
  fs::rename(tmp, dir / "state.bin");
}

/// Keeps the header and the first `rows` rows of timeseries.csv (a resumed run writes the rest).
void trim_series(const fs::path& file, std::size_t rows) {
  std::ifstream in(file, std::ios::binary);
  std::string line, kept = series_header;
  std::getline(in, line);  // header
  for (std::size_t k = 0; k < rows && std::getline(in, line); ++k) kept += line + "\n";
  in.close();
  auto out = open_output(file);
  out << kept;
}

}  // namespace

TfmRunSummary run_tfm_case(config::CaseFile& file, const RunOptions& options) {
  config::Table root = file.root();
  const tfm::TfmCase tc = read_tfm_case(root);
  file.check_unused();
  if (options.warning)
    for (const auto& w : file.warnings()) options.warning(w);
  if (options.check_only) return {};

  const fs::path out_dir = options.out_dir;
  // A resumed run: the loop state and the writers' counters from the checkpoint.
  std::optional<tfm::TfmLoopState> resume;
  OutputCounters counters;
  if (options.resume) {
    const fs::path state = out_dir / "checkpoint" / "state.bin";
    std::ifstream in(state, std::ios::binary);
    if (!in) throw Error("no checkpoint to resume from", state.string(), "give the folder of a run that was stopped");
    resume = tfm::read_checkpoint_header_and_state(in, tc.grid, state.string());
    const auto frames = tfm::read_numbers(in, state.string());
    counters.field_times = tfm::read_numbers(in, state.string());
    tfm::read_end_mark(in, state.string());
    if (frames.size() != 1) throw Error("the checkpoint's counters are damaged", state.string(), "run the case again from the start");
    counters.frames = static_cast<std::size_t>(frames[0]);
  }
  for (const char* sub : {"", "dump", "vtk", "checkpoint"}) {
    std::error_code ec;
    fs::create_directories(out_dir / sub, ec);
    if (ec) throw Error("cannot create the output folder: " + ec.message(), (out_dir / sub).string(), "give a writable --out", ErrorKind::runtime);
  }
  if (!resume) {
    auto out = open_output(out_dir / "case.toml");
    out << file.to_toml();
    open_output(out_dir / "timeseries.csv") << series_header;
  } else {
    trim_series(out_dir / "timeseries.csv", resume->samples.size());
  }
  auto series = open_output(out_dir / "timeseries.csv", std::ios::app);
  auto log = resume ? open_output(out_dir / "log.txt", std::ios::app) : open_output(out_dir / "log.txt");
  const bool two_d = tc.grid.dimension == 2;
  if (resume)
    log << fmt::format("resumed from checkpoint/state.bin at t = {:.6g} s (step {}, {} tracer snapshots)\n",
                       resume->state.time, resume->steps, counters.frames);
  else log << fmt::format("bedmix run: two-fluid model, {}D grid {} x {} x {} cells, p = {:.6g} Pa, u_0 = {:.6g} m/s, "
                     "dt = {:.3g} s, to t = {:.6g} s, {} tracers\n",
                     tc.grid.dimension, tc.grid.cells[0], tc.grid.cells[1], tc.grid.cells[2], tc.pressure,
                     tc.settings.superficial_velocity, tc.settings.time_step, tc.end_time, tc.tracer_count)
      << std::flush;

  TfmRunSummary summary;
  summary.pressure = tc.pressure;
  summary.tracers = tc.tracer_count;
  mixing::Analysis analysis{mixing::AnalysisOptions{}};
  std::vector<io::PvdEntry> pvd;
  for (std::size_t f = 0; f < counters.field_times.size(); ++f)
    pvd.push_back({counters.field_times[f], "vtk/" + frame_name("fields", f, "vtr")});
  std::size_t steps = resume ? resume->steps : 0;
  const auto start = std::chrono::steady_clock::now();
  const auto wall = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  auto last_report = start;
  std::size_t& frames = counters.frames;
  std::size_t field_frames = counters.field_times.size();
  if (resume && frames > 0) {
    // The in-line analysis of the snapshots before the checkpoint, from their dumps (written with
    // round-trip precision, so the analysis is the one the uninterrupted run holds).
    std::vector<fs::path> dumps;
    for (std::size_t f = 0; f < frames; ++f) dumps.push_back(out_dir / "dump" / frame_name("tracers", f, "lammpstrj"));
    io::FrameReader reader(dumps, io::ReaderOptions{});
    mixing::Snapshot s;
    while (reader.next(s)) analysis.add(s);
  }
  const Box domain_box = tc.grid.domain();
  const double bed_area = (domain_box.upper.x - domain_box.lower.x) * (domain_box.upper.y - domain_box.lower.y);

  tfm::TfmObservers observers;
  observers.sample = [&](const tfm::TfmSample& s) {
    const double bed_fraction = fluid::bed_solids_fraction(s.solids_volume, bed_area, s.bed_height);
    series << fmt::format("{:.10g},{:.10g},{:.6g},{:.10g},{},{:.6g},{:.6g}\n", s.time, s.pressure_drop, s.bed_height,
                          s.solids_volume, s.outer_iterations, s.time_step, bed_fraction)
           << std::flush;  // read while the run goes on (bedmix study's progress)
  };
  // On the run's output thread with background tracers (tfm::TfmObservers): it uses only the
  // snapshot, `frames` and `analysis`, which the main thread reads after run_tfm's waits.
  observers.snapshot = [&](const mixing::Snapshot& snapshot, std::size_t step) {
    mixing::Snapshot s = snapshot;
    if (two_d)
      for (auto& p : s.positions) p.y = 0.0;  // a 2D x-z bed is written with y = 0
    auto out = open_output(out_dir / "dump" / frame_name("tracers", frames, "lammpstrj"));
    io::write_lammps_frame(out, s, static_cast<long long>(step));
    try {
      analysis.add(s);
    } catch (const Error& e) {
      throw e.with_context(fmt::format("tracer snapshot {} (t = {:.6g} s)", frames, s.time));
    }
    ++frames;
  };
  observers.fields = [&](const tfm::TwoFluidSolver& solver, const tfm::TwoFluidState& state) {
    const std::string name = frame_name("fields", field_frames, "vtr");
    {
      auto out = open_output(out_dir / "vtk" / name);
      write_fields(out, solver.grid(), state);
    }
    pvd.push_back({state.time, "vtk/" + name});
    counters.field_times.push_back(state.time);
    auto out = open_output(out_dir / "fields.pvd");
    io::write_pvd(out, pvd);
    ++field_frames;
  };
  // Steps that needed a smaller time step are logged with the reason of their last halving: the
  // first 20 of them, then every 100th, so that a stalling run says what stalls it without
  // flooding the log.
  std::size_t retried_steps = 0;
  observers.step = [&](const tfm::TwoFluidStepReport& r) {
    ++steps;
    if (r.retries > 0 && (++retried_steps <= 20 || retried_steps % 100 == 0))
      log << fmt::format("t = {:.6g} s: step accepted at dt = {:.3g} s after {} halving(s) (retried step {}); last failure: {}\n",
                         r.time, r.time_step, r.retries, retried_steps, r.retry_reason);
    if (options.progress && std::chrono::steady_clock::now() - last_report > std::chrono::milliseconds(250)) {
      last_report = std::chrono::steady_clock::now();
      options.progress->report(r.time, tc.end_time,
                               fmt::format("t = {:.4g} s, dt = {:.3g} s, {} iterations", r.time, r.time_step, r.outer_iterations));
    }
  };

  tfm::TfmRunControl control;
  if (resume) control.resume = &*resume;
  control.checkpoint = [&](const tfm::TfmLoopState& loop) {
    series.flush();
    write_checkpoint(out_dir, tc.grid, loop, counters);
  };
  const std::size_t first_step = steps;
  control.stop = [&] {
    return (options.stop_requested && options.stop_requested->load()) ||
           (options.stop_after_steps >= 0 && steps - first_step >= static_cast<std::size_t>(options.stop_after_steps));
  };
  tfm::TfmRunResult result;
  try {
    result = tfm::run_tfm(tc, observers, control);
  } catch (const Error& e) {
    if (options.progress) options.progress->finish();
    log << "stopped: " << e.what() << "\n";
    throw;
  }
  if (options.progress) options.progress->finish();
  series.flush();

  summary.completed = result.completed;
  summary.time = result.final_state.time;
  summary.steps = static_cast<long long>(result.steps);
  summary.retries = result.retries;
  summary.snapshots = frames;
  summary.wall_seconds = wall();
  if (result.initial_solids_volume > 0.0)
    summary.solids_volume_change = (result.final_solids_volume - result.initial_solids_volume) / result.initial_solids_volume;
  const Box domain = tc.grid.domain();
  const double area = (domain.upper.x - domain.lower.x) * (domain.upper.y - domain.lower.y);
  summary.bed_weight_per_area = (tc.settings.solids.particle_density - tc.settings.gas_density) * -tc.settings.gravity.z *
                                result.initial_solids_volume / area;
  std::vector<double> pressure_drops;
  for (const tfm::TfmSample& s : result.samples) pressure_drops.push_back(s.pressure_drop);
  summary.mean_pressure_drop = fluid::second_half_mean(pressure_drops).value_or(0.0);

  // The mixing analysis of the tracers, written exactly as `bedmix mix` writes it; a stopped run
  // writes that of the snapshots it has (continuing it rewrites them), so that an interrupted run
  // loses nothing already computed.
  if (frames > 0 || result.completed) {
    InlineMixingResults mixed = write_inline_mixing(
        out_dir, analysis,
        {"tfm", file.source_name(), frames, tc.tracer_count, "tracer snapshots", "time.end / output.every + 1"});
    summary.curves = std::move(mixed.curves);
    summary.notes = std::move(mixed.notes);
    summary.warnings = std::move(mixed.warnings);
  }
  if (!result.completed) {
    log << fmt::format("stopped at t = {:.6g} s after {} steps with a checkpoint (continue with bedmix run --resume); "
                       "mixing results of its {} tracer snapshots written\n",
                       summary.time, summary.steps, frames);
    return summary;
  }

  log << fmt::format("reached t = {:.6g} s in {} steps ({} retries), {} tracer snapshots, {} field frames\n", summary.time,
                     summary.steps, summary.retries, frames, field_frames)
      << fmt::format("solids volume {:.10g} -> {:.10g} m3 (relative change {:.3g})\n", result.initial_solids_volume,
                     result.final_solids_volume, summary.solids_volume_change)
      << fmt::format("mean pressure drop over the second half {:.6g} Pa; bed weight per area {:.6g} Pa\n",
                     summary.mean_pressure_drop, summary.bed_weight_per_area)
      << fmt::format("wall time {:.3f} s\n", summary.wall_seconds);
  for (const auto& n : summary.notes) log << "note: " << n << "\n";
  if (!summary.curves.empty()) log << "\n" << io::mixing_summary_table(summary.curves);
  if (options.pictures)
    for (auto& w : write_run_pictures(out_dir, fmt::format("{}, tracers (two-fluid model)", file.source_name())))
      summary.warnings.push_back(std::move(w));
  return summary;
}

}  // namespace bedmix::sim
