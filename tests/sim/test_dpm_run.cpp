// The CFD-DEM run loop (model = "dpm"): a small bed runs from a case file (settling first), writes
// frames, gas fields, a time series whose drag-exchange mismatch is round-off and the in-line
// mixing analysis; a stopped run resumes bit for bit; misspelt keys are refused.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>

#include "core/error.hpp"
#include "sim/dpm_run.hpp"
#include "support/partial_results.hpp"
#include "support/temp_dir.hpp"

namespace bedmix::sim {
namespace {

constexpr const char* dpm_case = R"(
model = "dpm"
[domain]
lower = [0.0, 0.0, 0.0]
upper = [0.01, 0.01, 0.03]
[time]
step = 5e-5
end = 0.005
[particles]
diameter = 1e-3
density = 925.0
[particles.fill]
upper = [0.01, 0.01, 0.012]
count = 300
arrangement = "random"
[grid]
cells = [4, 4, 12]
[gas]
pressure = 1e5
excess_velocity = 0.177
[dpm]
substeps = 4
[output]
every = 0.0025
log_every = 0.001
)";

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(DpmRun, WritesItsResultsFolderWithBalancedExchange) {
  test::TempDir dir("dpm-run");
  auto file = config::CaseFile::from_string(std::string(dpm_case) + "[settle]\ntime = 0.002\n", "dpm.toml", dir.path());
  RunOptions options;
  options.out_dir = dir / "out";
  const DpmRunResult r = run_dpm_case(file, options);
  EXPECT_TRUE(r.completed);
  EXPECT_EQ(r.steps, 25);  // gas steps of 4 x 5e-5 s
  EXPECT_EQ(r.frames, 3u);
  EXPECT_NEAR(r.settle_time, 0.002, 1e-12);
  for (const char* f : {"dump/particles_000002.lammpstrj", "vtk/particles_000002.vtp", "vtk/gas_000002.vtr",
                        "particles.pvd", "gas.pvd", "timeseries.csv", "log.txt", "case.toml", "mixing.csv",
                        "mixing_times.csv", "summary.json"})
    EXPECT_TRUE(std::filesystem::exists(dir / "out" / f)) << f;
  const std::string dump = slurp(dir / "out/dump/particles_000000.lammpstrj");
  EXPECT_NE(dump.find("ITEM: TIME\n0\n"), std::string::npos) << "time 0 is when the gas is switched on";
  const std::string vtr = slurp(dir / "out/vtk/gas_000001.vtr");
  for (const char* name : {"pressure", "gas_fraction", "solids_fraction", "gas_velocity", "superficial_velocity"})
    EXPECT_NE(vtr.find(std::string("Name=\"") + name + "\""), std::string::npos) << name;
  // The four methods on three axes (lacey and nn per axis too), as `bedmix mix` writes them.
  const std::string mixing = slurp(dir / "out/mixing.csv");
  for (const char* key : {"average_height,z", "lacey,x", "nearest_neighbours,y", "neighbour_distance,z"})
    EXPECT_NE(mixing.find(key), std::string::npos) << key;
  std::ifstream series(dir / "out/timeseries.csv");
  std::string line;
  std::getline(series, line);
  EXPECT_EQ(line, "time_s,gas_step,pressure_drop_Pa,bed_height_m,mean_particle_height_m,outer_iterations,exchange_mismatch_N");
  int lines = 0;
  while (std::getline(series, line)) {
    ++lines;
    const double mismatch = std::stod(line.substr(line.rfind(',') + 1));
    EXPECT_LT(mismatch, 1e-12) << line;
  }
  EXPECT_EQ(lines, 5);
  EXPECT_GT(r.dem_seconds, 0.0);
  EXPECT_GT(r.gas_seconds, 0.0);
  EXPECT_GT(r.mapping_seconds, 0.0);
  // Pictures: the first, middle and last frame of a slice about the mid-plane, coloured by the
  // starting half (both colours present in the first frame), and an animation of every frame.
  const std::string dat = slurp(dir / "out/pictures/bed.dat");
  EXPECT_EQ(std::count(dat.begin(), dat.end(), '#'), 4) << "a header and three frames";
  EXPECT_NE(dat.find(" 0\n"), std::string::npos);
  EXPECT_NE(dat.find(" 1\n"), std::string::npos);
  EXPECT_NE(slurp(dir / "out/pictures/bed.gp").find("index 2"), std::string::npos);
  EXPECT_NE(slurp(dir / "out/pictures/bed_animation.gp").find("gif animate"), std::string::npos);
  if (std::system("command -v gnuplot >/dev/null 2>&1") == 0) {
    EXPECT_TRUE(r.plot_warnings.empty()) << r.plot_warnings.front();
    const std::string png = slurp(dir / "out/pictures/bed.png");
    ASSERT_GT(png.size(), 1000u);
    EXPECT_EQ(png.substr(1, 3), "PNG");
    EXPECT_EQ(slurp(dir / "out/pictures/bed_animation.gif").substr(0, 6), "GIF89a");
  }
}

// `text` run straight into DIR/straight, then into DIR/stopped with `stop` (a stop after some
// steps), checked to have stopped, and resumed from DIR/stopped/case.toml; returns the resumed result.
DpmRunResult run_stop_and_resume(const std::string& text, const test::TempDir& dir, RunOptions stop,
                                 const std::function<void(const DpmRunResult&)>& check_stopped) {
  auto straight_file = config::CaseFile::from_string(text, "dpm.toml", dir.path());
  RunOptions straight;
  straight.out_dir = dir / "straight";
  EXPECT_TRUE(run_dpm_case(straight_file, straight).completed);
  auto stopped_file = config::CaseFile::from_string(text, "dpm.toml", dir.path());
  stop.out_dir = dir / "stopped";
  const DpmRunResult first = run_dpm_case(stopped_file, stop);
  EXPECT_FALSE(first.completed);
  check_stopped(first);
  auto resumed_file = config::CaseFile::from_file(dir / "stopped/case.toml");
  RunOptions resumed;
  resumed.out_dir = dir / "stopped";
  resumed.resume = true;
  const DpmRunResult second = run_dpm_case(resumed_file, resumed);
  EXPECT_TRUE(second.completed);
  EXPECT_EQ(second.steps, 25);
  return second;
}

TEST(DpmRun, ResumeContinuesBitForBit) {
  test::TempDir dir("dpm-resume");
  RunOptions stop;
  stop.stop_after_steps = 17;  // between frames and checkpoints, after the lagged pressure factor has aged
  std::string stopped_mixing;
  run_stop_and_resume(std::string(dpm_case) + "checkpoint_every = 0.0025\n[settle]\ntime = 0.002\n", dir, stop,
                      [&](const DpmRunResult& first) {
                        EXPECT_EQ(first.steps, 17);
                        // the stopped run wrote the mixing analysis of its frames so far
                        stopped_mixing = slurp(dir / "stopped/mixing.csv");
                      });
  std::string bad;
  EXPECT_GT(test::rows_within(stopped_mixing, slurp(dir / "straight/mixing.csv"), &bad), 0)
      << "the stopped run's mixing rows are not those of the straight run: " << bad;
  for (const char* f : {"dump/particles_000000.lammpstrj", "dump/particles_000001.lammpstrj",
                        "dump/particles_000002.lammpstrj", "vtk/gas_000002.vtr", "gas.pvd", "particles.pvd",
                        "timeseries.csv", "mixing.csv", "mixing_times.csv"})
    EXPECT_TRUE(slurp(dir / "straight" / f) == slurp(dir / "stopped" / f)) << f;
}

TEST(DpmRun, ResumesAStopWhileSettlingBitForBit) {
  test::TempDir dir("dpm-resume-settling");
  // 40 DEM steps of settling with a settling checkpoint every 10; stopped after 15.
  RunOptions stop;
  stop.stop_after_settling_steps = 15;
  const DpmRunResult second = run_stop_and_resume(
      std::string(dpm_case) + "checkpoint_every = 5e-4\n[settle]\ntime = 0.002\n", dir, stop, [&](const DpmRunResult& first) {
        EXPECT_EQ(first.steps, 0);
        EXPECT_NEAR(first.time, 15 * 5e-5 - 0.002, 1e-12) << "before the gas is on";
        EXPECT_FALSE(std::filesystem::exists(dir / "stopped/timeseries.csv"));
      });
  EXPECT_NEAR(second.settle_time, 0.002, 1e-12);
  EXPECT_NE(slurp(dir / "stopped/log.txt").find("40 DEM steps, resumed after 15"), std::string::npos)
      << "settled on from the checkpoint, not from the start";
  for (const char* f : {"dump/particles_000000.lammpstrj", "dump/particles_000002.lammpstrj", "vtk/gas_000002.vtr",
                        "timeseries.csv", "mixing.csv", "mixing_times.csv"})
    EXPECT_TRUE(slurp(dir / "straight" / f) == slurp(dir / "stopped" / f)) << f;
}

// The test case with more [dpm] keys.
std::string with_dpm_keys(const std::string& keys) {
  std::string text = dpm_case;
  const std::string anchor = "substeps = 4\n";
  return text.replace(text.find(anchor), anchor.size(), anchor + keys);
}

TEST(DpmRun, RunsTheTwoGridMappingAndChecksItsGrid) {
  test::TempDir dir("dpm-two-grid");
  auto three = config::CaseFile::from_string(with_dpm_keys("porosity_mapping = \"two_grid\"\ncoarsening = 3\n"),
                                             "dpm.toml", dir.path());
  EXPECT_THROW(read_dpm_case(three), Error) << "4 x 4 x 12 cells are not divisible by 3";
  auto file = config::CaseFile::from_string(with_dpm_keys("porosity_mapping = \"two_grid\"\n"), "dpm.toml", dir.path());
  EXPECT_EQ(read_dpm_case(file).coupling.coarsening, 2);
  auto run_file = config::CaseFile::from_string(with_dpm_keys("porosity_mapping = \"two_grid\"\n"), "dpm.toml", dir.path());
  RunOptions options;
  options.out_dir = dir / "out";
  const DpmRunResult r = run_dpm_case(run_file, options);
  EXPECT_TRUE(r.completed);
  EXPECT_NE(slurp(dir / "out/log.txt").find("two-grid, 2 gas cells per coarse cell"), std::string::npos);
  std::ifstream series(dir / "out/timeseries.csv");
  std::string line;
  std::getline(series, line);
  while (std::getline(series, line)) EXPECT_LT(std::stod(line.substr(line.rfind(',') + 1)), 1e-12) << line;
}

TEST(DpmRun, ReadsTheGasIterationAndPressureSolverKeys) {
  test::TempDir dir("dpm-gas-keys");
  auto defaults = config::CaseFile::from_string(dpm_case, "dpm.toml", dir.path());
  const DpmCase d = read_dpm_case(defaults);
  EXPECT_TRUE(d.gas_solver.fail_if_not_converged);
  EXPECT_EQ(d.gas_solver.pressure_solver, fluid::PressureSolver::automatic);
  EXPECT_EQ(d.gas_solver.threads, 1);
  auto fixed = config::CaseFile::from_string(
      with_dpm_keys("gas_outer_iterations = 2\ngas_require_convergence = false\ngas_pressure_solver = \"lagged_banded\"\n"
                    "gas_threads = 2\n"),
      "dpm.toml", dir.path());
  const DpmCase f = read_dpm_case(fixed);
  EXPECT_EQ(f.gas_solver.max_outer_iterations, 2);
  EXPECT_FALSE(f.gas_solver.fail_if_not_converged);
  EXPECT_EQ(f.gas_solver.pressure_solver, fluid::PressureSolver::lagged_banded);
  EXPECT_EQ(f.gas_solver.threads, 2);
  auto bad = config::CaseFile::from_string(with_dpm_keys("gas_pressure_solver = \"lu\"\n"), "dpm.toml", dir.path());
  EXPECT_THROW(read_dpm_case(bad), Error);
  auto no_threads = config::CaseFile::from_string(with_dpm_keys("gas_threads = 0\n"), "dpm.toml", dir.path());
  EXPECT_THROW(read_dpm_case(no_threads), Error);
}

TEST(DpmRun, RefusesAMisspeltKey) {
  test::TempDir dir("dpm-run-bad");
  const std::string text = std::string(dpm_case) + "substep = 3\n";
  auto file = config::CaseFile::from_string(text, "dpm.toml", dir.path());
  RunOptions options;
  options.out_dir = dir / "out";
  EXPECT_THROW(run_dpm_case(file, options), Error);
}

}  // namespace
}  // namespace bedmix::sim
