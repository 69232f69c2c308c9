#include "sim/dpm_run.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <optional>
#include <sstream>

#include "core/constants.hpp"
#include "core/error.hpp"
#include "dpm/coupled_solver.hpp"
#include "fluid/bed_diagnostics.hpp"
#include "fluid/field_output.hpp"
#include "io/frame_reader.hpp"
#include "io/results.hpp"
#include "io/vtk.hpp"
#include "mixing/analysis.hpp"
#include "sim/dem_case.hpp"
#include "sim/dpm_case.hpp"
#include "sim/run_output.hpp"

namespace bedmix::sim {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

// A checkpoint of the settling stage: this, then the DEM state (a coupled one starts with the
// CoupledSolver's own magic).
constexpr char settling_magic[8] = {'B', 'M', 'S', 'E', 'T', 'L', '0', '1'};
bool is_settling_checkpoint(std::istream& in) {
  char magic[sizeof settling_magic] = {};
  in.read(magic, sizeof magic);
  return in && std::memcmp(magic, settling_magic, sizeof magic) == 0;
}

constexpr const char* series_header =
    "time_s,gas_step,pressure_drop_Pa,bed_height_m,mean_particle_height_m,outer_iterations,exchange_mismatch_N\n";

// The distributor pressure (fluid::distributor_pressure) minus the row mean of the top cells, less
// the gas hydrostatic head between them, Pa.
double bed_pressure_drop(const dpm::CoupledSolver& solver, double gas_density, double gravity) {
  const fluid::Grid& g = solver.grid();
  const int top = g.count(2) - 1;
  const auto pressure = [&](const fluid::Index3& c) { return solver.gas_state().pressure(c); };
  const double p_top = fluid::row_means(g, pressure)[static_cast<std::size_t>(top)];
  const double height = g.cell_centre({0, 0, top}).z - g.origin.z;
  return fluid::distributor_pressure(g, pressure) - p_top - gas_density * gravity * height;
}

// The bed height of the solids fraction 1 - eps_f (fluid::bed_height), m above the distributor.
double bed_height(const dpm::CoupledSolver& solver) {
  return fluid::bed_height(solver.grid(), [&](const fluid::Index3& c) { return 1.0 - solver.porosity()(c); });
}

double mean_height(const dem::ParticleStore& p, double bottom) {
  double h = 0.0;
  for (const Vec3& x : p.x) h += x.z - bottom;
  return p.size() > 0 ? h / static_cast<double>(p.size()) : 0.0;
}

/// The gas fields of a frame: pressure, gas and solids fraction, gas and superficial velocity.
void write_gas_fields(const fs::path& file, const dpm::CoupledSolver& solver) {
  const fluid::GasCellArrays a = fluid::gas_cell_arrays(solver.grid(), solver.gas_state(), &solver.porosity());
  std::vector<double> solids(a.gas_fraction.size());
  for (std::size_t c = 0; c < solids.size(); ++c) solids[c] = 1.0 - a.gas_fraction[c];
  const std::array<io::VtkScalars, 3> scalars{
      {{"pressure", a.pressure}, {"gas_fraction", a.gas_fraction}, {"solids_fraction", solids}}};
  const std::array<io::VtkVectors, 2> vectors{
      {{"gas_velocity", a.velocity}, {"superficial_velocity", a.superficial_velocity}}};
  auto out = open_output(file);
  io::write_vtr_cells(out, a.x_nodes, a.y_nodes, a.z_nodes, scalars, vectors);
}

/// The frame the mixing analysis takes: what a dump holds (so a resumed run, which reads the
/// earlier frames back from their dumps, feeds the analysis exactly what a straight run did).
mixing::Snapshot analysis_frame(const mixing::Snapshot& s) {
  mixing::Snapshot a;
  a.time = s.time;
  a.box = s.box;
  a.ids = s.ids;
  a.positions = s.positions;
  a.diameters = s.diameters;
  a.types = s.types;
  return a;
}

/// The pressure drop column of timeseries.csv (the file, not the run's memory, so that a resumed
/// run has the samples from before its checkpoint).
std::vector<double> pressure_drop_series(const fs::path& file) {
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  std::vector<double> values;
  while (std::getline(in, line)) {
    std::stringstream row(line);
    std::string cell;
    for (int k = 0; k < 3 && std::getline(row, cell, ','); ++k)
      if (k == 2) values.push_back(std::stod(cell));
  }
  return values;
}

}  // namespace

DpmRunResult run_dpm_case(config::CaseFile& file, const RunOptions& options) {
  DpmCase d = read_dpm_case(file);
  if (options.warning)
    for (const auto& w : file.warnings()) options.warning(w);
  if (options.check_only) return {};
  DemCase& c = d.dem;
  const GasCase& gas_case = d.gas;
  const fluid::GasProperties gas = gas_case.gas.properties();
  const fluid::Grid& grid = d.grid;
  const dpm::CouplingSettings& cs = d.coupling;
  const int substeps = d.substeps;
  const double settle_time = d.settle_time;
  const double inlet = d.inlet_velocity;
  const Box box = c.solver.domain.box;
  const fluid::Index3 n = gas_case.grid.cells;
  const double g = norm(c.solver.gravity);

  DpmRunResult result;
  result.particles = c.particles.size();
  {
    const double area = grid.dimension == 2 ? (box.upper.x - box.lower.x) * (box.upper.y - box.lower.y)
                                            : grid.h(0) * grid.count(0) * grid.h(1) * grid.count(1);
    double weight = 0.0;
    for (std::size_t k = 0; k < c.particles.size(); ++k) {
      const double volume = 4.0 / 3.0 * constants::pi * std::pow(c.particles.radius[k], 3);
      weight += (c.particles.mass[k] - gas.density * volume) * g;
    }
    result.bed_weight_per_area = weight / area;
  }
  dem::Solver dem_solver(c.solver, std::move(c.particles));
  const dem::TimeStepHealth health = check_time_step(dem_solver, c);
  if (health.suspect)
    result.warnings.push_back(fmt::format("time.step = {:.4g} s is {:.3g} of the contact time t_c = {:.4g} s", c.dt,
                                          health.ratio, health.contact_time));

  const fs::path out_dir = options.out_dir;
  create_output_dirs(out_dir, {"dump", "vtk", "checkpoint"});
  const auto start = Clock::now();
  auto last_report = start;
  const auto report_due = [&] {
    if (!options.progress || Clock::now() - last_report < std::chrono::milliseconds(250)) return false;
    last_report = Clock::now();
    return true;
  };
  const auto stop_asked = [&] { return options.stop_requested && options.stop_requested->load(); };

  // The settling stage: DEM alone, the gas off. It writes checkpoints of its own (the DEM state
  // after a settling magic) at output.checkpoint_every of settling time and when asked to stop; a
  // resumed run that finds one settles on from it and then goes on as a fresh run would.
  bool resume_coupled = options.resume;
  if (options.resume) {
    read_checkpoint(out_dir, [&](std::istream& in) { resume_coupled = !is_settling_checkpoint(in); });
    if (!resume_coupled)
      read_checkpoint(out_dir, [&](std::istream& in) {
        in.ignore(sizeof settling_magic);
        dem_solver.load_state(in);
      });
  } else {
    open_output(out_dir / "case.toml") << file.to_toml();
  }
  std::string settle_log;
  double settle_seconds = 0.0;
  if (!resume_coupled && settle_time > 0.0) {
    const long long settle_steps = std::max<long long>(1, std::llround(settle_time / c.dt));
    const long long settle_checkpoint_steps = std::max<long long>(1, std::llround(c.output.checkpoint_every / c.dt));
    const long long first = dem_solver.step_count();
    const auto clock = Clock::now();
    for (long long k = first; k < settle_steps; ++k) {
      dem_solver.step(c.dt);
      const bool stop =
          stop_asked() || (options.stop_after_settling_steps >= 0 && k + 1 - first >= options.stop_after_settling_steps);
      if ((k + 1) % settle_checkpoint_steps == 0 || stop)
        write_checkpoint(out_dir, 0, [&](std::ostream& out) {
          out.write(settling_magic, sizeof settling_magic);
          dem_solver.save_state(out);
        });
      if (stop && k + 1 < settle_steps) {
        if (options.progress) options.progress->finish();
        result.dem_seconds += seconds_since(clock);
        result.time = dem_solver.time() - settle_time;  // before the gas is switched on
        result.notes.push_back(fmt::format("stopped while the bed was settling, at {:.6g} s of {:.6g} s", dem_solver.time(),
                                           settle_time));
        result.wall_seconds = seconds_since(start);
        return result;
      }
      if (report_due())
        options.progress->report(dem_solver.time(), settle_time,
                                 fmt::format("settling: t = {:.4g} s of {:.4g} s, {} contacts", dem_solver.time(),
                                             settle_time, dem_solver.contact_count()));
    }
    settle_seconds = seconds_since(clock);
    result.dem_seconds += settle_seconds;
    result.settle_time = dem_solver.time();
    double v_max = 0.0;
    for (const Vec3& v : dem_solver.particles().v) v_max = std::max(v_max, norm(v));
    settle_log = fmt::format(
        "settled for {:.6g} s ({} DEM steps{}, {:.1f} s wall): kinetic energy {:.4g} J, fastest particle {:.4g} m/s, "
        "mean particle height {:.6g} m, {} contacts\n",
        result.settle_time, settle_steps, first > 0 ? fmt::format(", resumed after {}", first) : std::string(),
        settle_seconds, dem_solver.energies().kinetic(), v_max, mean_height(dem_solver.particles(), box.lower.z),
        dem_solver.contact_count());
  }

  dpm::CoupledSolver solver(grid, fluid::Boundaries::fluidized_bed(inlet), d.gas_solver, cs, std::move(dem_solver), substeps);

  const double dt_gas = c.dt * substeps;
  const auto steps_of = [&](double seconds) { return std::max<long long>(1, std::llround(seconds / dt_gas)); };
  const long long total = std::max<long long>(1, std::llround(c.end / dt_gas));
  const long long frame_steps = steps_of(c.output.every);
  const long long log_steps = steps_of(c.output.log_every);
  const long long checkpoint_steps = steps_of(c.output.checkpoint_every);
  const ParticleFrame frame_how{c.output.formats, c.solver.domain.periodic, 0};
  const bool vtk = has_format(frame_how, "vtk");
  const bool dumps = has_format(frame_how, "lammps");

  mixing::Analysis analysis{mixing::AnalysisOptions{}};
  bool mixing_on = true;
  std::uint64_t frames = 0;
  std::vector<double> frame_times;
  long long step = 0;
  const fs::path series_file = out_dir / "timeseries.csv";
  // A frame the mixing methods cannot use ends the analysis with a note, not the run.
  const auto add_frame = [&](const mixing::Snapshot& s, std::uint64_t frame) {
    try {
      analysis.add(analysis_frame(s));
    } catch (const Error& e) {
      mixing_on = false;
      result.notes.push_back(fmt::format("no in-line mixing analysis: particle frame {} (t = {:.6g} s): {}", frame,
                                         s.time, e.what()));
    }
  };
  if (resume_coupled) {
    frames = read_checkpoint(out_dir, [&](std::istream& in) { solver.load_state(in); });
    step = std::llround(solver.time() / dt_gas);
    trim_log(series_file, step);
    for (std::uint64_t f = 0; f < frames; ++f)
      frame_times.push_back(static_cast<double>(std::min(total, static_cast<long long>(f) * frame_steps)) * dt_gas);
    // The mixing analysis again from the frames written before the checkpoint.
    if (dumps) {
      std::vector<fs::path> files;
      for (std::uint64_t f = 0; f < frames; ++f) files.push_back(out_dir / "dump" / frame_name("particles", f, "lammpstrj"));
      io::FrameReader reader(files, io::ReaderOptions{});
      mixing::Snapshot s;
      for (std::uint64_t f = 0; mixing_on && reader.next(s); ++f) add_frame(s, f);
    } else {
      mixing_on = false;
      result.notes.push_back("no mixing analysis after --resume: output.formats has no \"lammps\" dumps to rebuild it from");
    }
  } else {
    open_output(series_file) << series_header;
  }
  auto series = open_output(series_file, std::ios::app);
  auto log = open_output(out_dir / "log.txt", resume_coupled ? std::ios::app : std::ios::out);
  if (resume_coupled)
    log << fmt::format("resumed at t = {:.6g} s (gas step {}) from {}\n", solver.time(), step,
                       (out_dir / "checkpoint" / "state.bin").string());
  else
    log << fmt::format("bedmix run: CFD-DEM, {} particles, {}D grid {} x {} x {} cells, p = {:.6g} Pa, rho_g = {:.5g} "
                       "kg/m3, u_0 = {:.6g} m/s, DEM dt = {:.3g} s x {} sub-steps, drag {}, porosity {}, to t = {:.6g} s\n",
                       result.particles, grid.dimension, n[0], n[1], n[2], gas_case.gas.pressure, gas.density, inlet,
                       c.dt, substeps, name_of(closures::drag_models, gas_case.drag.model),
                       cs.diffusion_length > 0.0 ? fmt::format("diffused over {:.3g} m", cs.diffusion_length)
                       : cs.coarsening > 1       ? fmt::format("two-grid, {} gas cells per coarse cell and axis", cs.coarsening)
                                                 : std::string("tent kernel"),
                       c.end)
        << settle_log << std::flush;

  const auto output_frame = [&] {
    const auto clock = Clock::now();
    ParticleFrame how = frame_how;
    how.timestep = solver.dem().step_count();
    const mixing::Snapshot s = particle_snapshot(solver.dem().particles(), box, solver.time());
    write_particle_frame(out_dir, how, solver.dem().particles(), s, frames);
    if (vtk) write_gas_fields(out_dir / "vtk" / frame_name("gas", frames, "vtr"), solver);
    frame_times.push_back(static_cast<double>(step) * dt_gas);  // nominal, as rebuilt on resume
    ++frames;
    if (vtk) {
      write_pvd_series(out_dir, "particles", "particles", "vtp", frame_times);
      write_pvd_series(out_dir, "gas", "gas", "vtr", frame_times);
    }
    if (mixing_on) add_frame(s, frames - 1);
    result.output_seconds += seconds_since(clock);
  };
  if (!resume_coupled) output_frame();

  const long long first_step = step;
  while (step < total) {
    const dpm::CoupledStepReport r = solver.step(dt_gas);
    ++step;
    result.dem_seconds += r.dem_seconds;
    result.mapping_seconds += r.mapping_seconds;
    result.gas_seconds += r.gas_seconds;
    if (step % log_steps == 0 || step == total)
      series << fmt::format("{:.10g},{},{:.8g},{:.6g},{:.8g},{},{:.3e}\n", solver.time(), step,
                            bed_pressure_drop(solver, gas.density, g), bed_height(solver),
                            mean_height(solver.dem().particles(), box.lower.z), r.gas.outer_iterations,
                            norm(r.drag_on_particles - r.gas_drag_sink))
             << std::flush;
    if (step % frame_steps == 0 || step == total) output_frame();
    const bool stop = stop_asked() || (options.stop_after_steps >= 0 && step - first_step >= options.stop_after_steps);
    if (step % checkpoint_steps == 0 || stop || step == total)  // the last one: to continue to a later end
      write_checkpoint(out_dir, frames, [&](std::ostream& out) { solver.save_state(out); });
    if (stop) break;
    if (report_due())
      options.progress->report(solver.time(), c.end,
                               fmt::format("t = {:.4g} s, pressure drop {:.4g} Pa, bed {:.3g} m, {} contacts",
                                           solver.time(), bed_pressure_drop(solver, gas.density, g),
                                           bed_height(solver), solver.dem().contact_count()));
  }
  if (options.progress) options.progress->finish();
  series.flush();
  result.completed = step >= total;
  result.time = solver.time();
  result.steps = step;
  result.frames = frames;
  result.wall_seconds = seconds_since(start);
  const double stepping = result.mapping_seconds + result.gas_seconds + result.dem_seconds - settle_seconds;
  if (stepping > 0.0)
    result.particle_steps_per_second =
        static_cast<double>(result.particles) * static_cast<double>((step - first_step) * substeps) / stepping;
  result.mean_pressure_drop = fluid::second_half_mean(pressure_drop_series(series_file)).value_or(0.0);

  const double simulated = static_cast<double>(step - first_step) * dt_gas;
  log << fmt::format("{} at t = {:.6g} s after {} gas steps ({} this call), {} frames\n",
                     result.completed ? "reached the end" : "stopped with a checkpoint", result.time, step,
                     step - first_step, frames)
      << fmt::format("mean pressure drop over the second half {:.6g} Pa; bed weight less buoyancy per area {:.6g} Pa "
                     "({:+.2f}%)\n",
                     result.mean_pressure_drop, result.bed_weight_per_area,
                     100.0 * (result.mean_pressure_drop / result.bed_weight_per_area - 1.0))
      << fmt::format("wall time {:.3f} s: DEM {:.3f} s, mapping {:.3f} s, gas {:.3f} s, output and mixing {:.3f} s",
                     result.wall_seconds, result.dem_seconds, result.mapping_seconds, result.gas_seconds,
                     result.output_seconds);
  if (simulated > 0.0) log << fmt::format("; {:.4g} s of stepping per simulated second", stepping / simulated);
  log << "\n";

  // A stopped run writes the mixing analysis of the frames it has (continuing it rewrites them), so
  // that an interrupted run loses nothing already computed.
  if (mixing_on && frames > 0) {
    if (!result.completed)
      result.notes.push_back(fmt::format("the run stopped at t = {:.6g} s: the mixing results are those of its first {} frames; "
                                         "continuing the run (--resume) rewrites them", result.time, frames));
    InlineMixingResults mixed = write_inline_mixing(
        out_dir, analysis,
        {"dpm", file.source_name(), frames, result.particles, "particle frames", "time.end / output.every + 1"});
    result.curves = std::move(mixed.curves);
    result.plot_warnings = std::move(mixed.warnings);
    result.notes.insert(result.notes.end(), mixed.notes.begin(), mixed.notes.end());
  }
  if (result.completed && options.pictures) {
    // Pictures of the first, middle and last frame and an animation (a slice of 3 diameters about
    // the mid-plane in y of a 3D bed), coloured by starting half as the mixing analysis colours them.
    const double slab = grid.dimension == 3 ? 3.0 * 2.0 * solver.dem().particles().radius.at(0) : 0.0;
    for (auto& w : write_run_pictures(out_dir, fmt::format("{} (CFD-DEM)", file.source_name()), slab))
      result.plot_warnings.push_back(std::move(w));
  }
  for (const auto& note : result.notes) log << "note: " << note << "\n";
  if (!result.curves.empty()) log << "\n" << io::mixing_summary_table(result.curves);
  return result;
}

}  // namespace bedmix::sim
