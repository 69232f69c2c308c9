// `bedmix run` end to end: a DEM case runs, a misspelt key exits with 2, and SIGINT leaves a
// checkpoint from which `--resume` finishes with the same frames as an uninterrupted run; a TFM
// case writes its results folder, whose in-line mixing analysis equals `bedmix mix` on its dumps;
// a CFD-DEM case stopped by SIGINT resumes to the same results folder as a straight run.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "support/cli_process.hpp"
#include "support/partial_results.hpp"
#include "support/temp_dir.hpp"
#include "tiny_cases.hpp"

namespace bedmix {
namespace {

using test::slurp;

int run_to_end(const std::string& args) { return test::run_quietly(BEDMIX_BINARY, args); }

constexpr const char* case_text = R"(
model = "dem"
[domain]
lower = [0.0, 0.0, 0.0]
upper = [0.01, 0.01, 0.04]
[time]
step = 2e-5
end = 0.2
[particles]
diameter = 1e-3
density = 925.0
[particles.fill]
count = 1500
[output]
every = 0.025
formats = ["lammps"]
checkpoint_every = 1.0
)";

TEST(CliRun, RunsAndRejectsMisspeltKeys) {
  test::TempDir dir("cli-run");
  const auto file = dir.write("case.toml", case_text);
  EXPECT_EQ(run_to_end("run " + file.string() + " --out " + (dir / "out").string() + " --set time.end=0.002"), 0);
  EXPECT_TRUE(std::filesystem::exists(dir / "out/dump/particles_000001.lammpstrj"));
  EXPECT_TRUE(std::filesystem::exists(dir / "out/log.csv"));
  EXPECT_EQ(run_to_end("run " + file.string() + " --out " + (dir / "bad").string() + " --set time.ende=1"), 2);
  EXPECT_EQ(run_to_end("run " + file.string() + " --out " + (dir / "bad").string() + " --set time.step=1e-3"), 2);
}

// A case with a key's old name (time.dt) still runs, and the warning says where it stands and the
// new name before the run starts; a misspelt key is still an error naming the nearest valid one.
TEST(CliRun, AnOldKeyNameRunsWithARenameHint) {
  test::TempDir dir("cli-old-name");
  std::string text = case_text;
  text.replace(text.find("step = 2e-5"), 11, "dt = 2e-5");
  const auto file = dir.write("case.toml", text);
  const auto r = test::run_capturing(BEDMIX_BINARY, "-q run " + file.string() + " --out " + (dir / "out").string() +
                                                        " --set time.end=0.002 --no-pictures");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("bedmix: warning: " + file.string() + ":7:6: time.dt is the old name of time.step"),
            std::string::npos) << r.output;
  const auto bad = test::run_capturing(BEDMIX_BINARY, "-q run " + file.string() + " --out " + (dir / "bad").string() +
                                                          " --set time.stpe=1e-5");
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("did you mean 'step'"), std::string::npos) << bad.output;
}

TEST(CliRun, InterruptLeavesACheckpointAndResumeMatchesAStraightRun) {
  test::TempDir dir("cli-resume");
  const auto file = dir.write("case.toml", case_text);
  ASSERT_EQ(run_to_end("run " + file.string() + " --out " + (dir / "straight").string()), 0);

  const std::string out = (dir / "stopped").string();
  const pid_t pid = test::start_process({BEDMIX_BINARY, "-q", "run", file.string(), "--out", out});
  ASSERT_GT(pid, 0);
  // Interrupt once the run is under way (its first frames exist) but long before its end.
  const int code = test::interrupt_when(pid, [&] { return std::filesystem::exists(dir / "stopped/dump/particles_000001.lammpstrj"); });
  if (code == 0) GTEST_SKIP() << "the run finished before the interrupt arrived";
  EXPECT_EQ(code, 130);
  ASSERT_TRUE(std::filesystem::exists(dir / "stopped/checkpoint/state.bin"));
  EXPECT_FALSE(std::filesystem::exists(dir / "stopped/dump/particles_000008.lammpstrj"));
  ASSERT_EQ(run_to_end("run --resume " + out), 0);
  for (int f = 0; f <= 8; ++f) {
    const std::string name = "dump/particles_00000" + std::to_string(f) + ".lammpstrj";
    EXPECT_EQ(slurp(dir / "straight" / name), slurp(dir / "stopped" / name)) << name;
  }
}

constexpr const char* dpm_case_text = test::tiny_dpm_case;

TEST(CliRun, CoupledRunInterruptedAndResumedMatchesAStraightRun) {
  test::TempDir dir("cli-resume-dpm");
  const auto file = dir.write("dpm.toml", dpm_case_text);
  ASSERT_EQ(run_to_end("run " + file.string() + " --out " + (dir / "straight").string()), 0);

  const std::string out = (dir / "stopped").string();
  const pid_t pid = test::start_process({BEDMIX_BINARY, "-q", "run", file.string(), "--out", out});
  ASSERT_GT(pid, 0);
  const int code = test::interrupt_when(pid, [&] { return std::filesystem::exists(dir / "stopped/dump/particles_000002.lammpstrj"); });
  ASSERT_NE(code, -1) << "the run died of a signal";
  if (code == 0) GTEST_SKIP() << "the run finished before the interrupt arrived";
  EXPECT_EQ(code, 130);
  ASSERT_TRUE(std::filesystem::exists(dir / "stopped/checkpoint/state.bin"));
  // the stopped run wrote the mixing analysis of its frames so far: rows of the straight run's
  std::string bad;
  EXPECT_GT(test::rows_within(test::slurp(dir / "stopped/mixing.csv"), test::slurp(dir / "straight/mixing.csv"), &bad), 0) << bad;
  ASSERT_EQ(run_to_end("run --resume " + out), 0);
  for (const char* f : {"dump/particles_000000.lammpstrj", "dump/particles_000006.lammpstrj",
                        "dump/particles_000012.lammpstrj", "timeseries.csv", "mixing.csv", "mixing_times.csv"})
    EXPECT_TRUE(slurp(dir / "straight" / f) == slurp(dir / "stopped" / f)) << f;
  // The in-line analysis equals `bedmix mix` on the dumps the run wrote (same defaults).
  ASSERT_EQ(run_to_end("mix " + (dir / "straight/dump").string() + "/particles_0000*.lammpstrj --out " +
                       (dir / "mix").string()),
            0);
  EXPECT_EQ(slurp(dir / "straight/mixing.csv"), slurp(dir / "mix/mixing.csv"));
  EXPECT_EQ(slurp(dir / "straight/mixing_times.csv"), slurp(dir / "mix/mixing_times.csv"));
}

constexpr const char* tfm_case_text = test::tiny_tfm_case;

std::size_t line_count(const std::filesystem::path& p) {
  const std::string text = slurp(p);
  return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
}

TEST(CliRun, TwoFluidCaseWritesItsResultsFolder) {
  test::TempDir dir("cli-run-tfm");
  const auto file = dir.write("tfm.toml", tfm_case_text);
  const auto out = dir / "out";
  ASSERT_EQ(run_to_end("run " + file.string() + " --out " + out.string()), 0);
  for (const char* f : {"case.toml", "log.txt", "timeseries.csv", "fields.pvd", "mixing.csv", "mixing_times.csv",
                        "summary.json", "dump/tracers_000000.lammpstrj", "dump/tracers_000005.lammpstrj",
                        "vtk/fields_000000.vtr", "vtk/fields_000005.vtr"})
    EXPECT_TRUE(std::filesystem::exists(out / f)) << f;
  EXPECT_FALSE(std::filesystem::exists(out / "dump/tracers_000006.lammpstrj"));
  EXPECT_EQ(line_count(out / "timeseries.csv"), 1u + 6u);  // header, t = 0, 1, ..., 5 ms
  // 2D x-z tracers are written with y = 0: the dump's first atom line ends "... x 0 z radius".
  const std::string dump = slurp(out / "dump/tracers_000003.lammpstrj");
  EXPECT_NE(dump.find("ITEM: NUMBER OF ATOMS\n400\n"), std::string::npos);
  const auto atoms = dump.find("radius\n");
  ASSERT_NE(atoms, std::string::npos);
  std::istringstream first_atom(dump.substr(atoms + 7, dump.find('\n', atoms + 7) - atoms - 7));
  std::string id, type, x, y, z;
  first_atom >> id >> type >> x >> y >> z;
  EXPECT_EQ(y, "0");
  // The in-line analysis must equal `bedmix mix` on the dumps the run wrote (same defaults).
  std::string dumps;
  for (const char* f : {"0", "1", "2", "3", "4", "5"}) {
    std::string name = "dump/tracers_00000";
    name.append(f).append(".lammpstrj");
    dumps.append(" ").append((out / name).string());
  }
  ASSERT_EQ(run_to_end("mix" + dumps + " --out " + (dir / "mix").string()), 0);
  EXPECT_EQ(slurp(out / "mixing.csv"), slurp(dir / "mix/mixing.csv"));
  EXPECT_EQ(slurp(out / "mixing_times.csv"), slurp(dir / "mix/mixing_times.csv"));
}

test::CommandResult run_capturing(const std::string& args, const std::string& env = "") {
  return test::run_capturing(BEDMIX_BINARY, args, env);
}

TEST(CliRun, TwoFluidRunWritesPicturesAndEndsWithHowFarMixingGot) {
  test::TempDir dir("cli-run-pictures");
  const auto file = dir.write("tfm.toml", tfm_case_text);
  const auto out = dir / "out";
  const auto [code, output] = run_capturing("-q run " + file.string() + " --out " + out.string());
  ASSERT_EQ(code, 0) << output;
  // The summary: the index at the last frame per method and axis, then each curve's t95 or its
  // estimate; no table of refusals (that is in mixing_times.csv and log.txt).
  EXPECT_NE(output.find("how far the tracers mixed: the index at the last frame (t = 0.005 s"), std::string::npos) << output;
  EXPECT_NE(output.find("lacey"), std::string::npos) << output;
  EXPECT_NE(output.find("95% mixing times"), std::string::npos) << output;
  EXPECT_NE(output.find("an estimate extrapolated from 0.005 s of data"), std::string::npos) << output;
  {
    // The estimate is the fit's t95 = ln(A / 0.05) / lambda (eq 26) beyond the data: average_height x,
    // whose fit mixing_times.csv holds (A, lambda in columns 5 and 7) without a t95.
    const std::string times = slurp(out / "mixing_times.csv");
    const auto row = times.find("\naverage_height,x,,");
    ASSERT_NE(row, std::string::npos) << times;
    std::istringstream fields(times.substr(row + 1, times.find('\n', row + 1) - row - 1));
    std::vector<std::string> column;
    for (std::string f; std::getline(fields, f, ',');) column.push_back(f);
    ASSERT_GT(column.size(), 10u);
    EXPECT_TRUE(column[10].empty()) << "no t95 in the file";
    const double A = std::stod(column[4]), lambda = std::stod(column[6]);
    if (lambda > 0 && A > 0.05) {
      char expected[64];
      std::snprintf(expected, sizeof expected, "about %.2g s, an estimate", std::log(A / 0.05) / lambda);
      EXPECT_NE(output.find(expected), std::string::npos) << expected << "\n" << output;
    }
  }
  EXPECT_NE(output.find("mixing_times.csv and log.txt"), std::string::npos) << output;
  EXPECT_EQ(output.find("none: "), std::string::npos) << output;
  EXPECT_NE(slurp(out / "log.txt").find("none: "), std::string::npos) << "the full table stays in log.txt";
  EXPECT_NE(output.find("pictures/"), std::string::npos) << output;
  // The pictures: start, middle and end; an animation of every dump; the mixing curves linked from plots/.
  const std::string dat = slurp(out / "pictures/bed.dat");
  EXPECT_EQ(std::count(dat.begin(), dat.end(), '#'), 4) << "a header and three frames";
  EXPECT_NE(dat.find(" 0\n"), std::string::npos);
  EXPECT_NE(dat.find(" 1\n"), std::string::npos);
  const std::string animation = slurp(out / "pictures/bed_animation.dat");
  EXPECT_EQ(std::count(animation.begin(), animation.end(), '#'), 7) << "a header and six frames";
  EXPECT_NE(slurp(out / "pictures/bed_animation.gp").find("gif animate"), std::string::npos);
  if (std::system("command -v gnuplot >/dev/null 2>&1") == 0) {
    EXPECT_EQ(output.find("warning"), std::string::npos) << output;
    EXPECT_EQ(slurp(out / "pictures/bed.png").substr(1, 3), "PNG");
    EXPECT_EQ(slurp(out / "pictures/bed_animation.gif").substr(0, 6), "GIF89a");
    const std::string curve = slurp(out / "pictures/mixing_lacey_z_paper.png");
    EXPECT_EQ(curve.substr(1, 3), "PNG");
    EXPECT_EQ(curve, slurp(out / "plots/lacey_z_paper.png"));
  }
  // --no-pictures: none; without gnuplot: the data and scripts, a warning, exit code 0.
  ASSERT_EQ(run_to_end("run " + file.string() + " --out " + (dir / "none").string() + " --no-pictures"), 0);
  EXPECT_FALSE(std::filesystem::exists(dir / "none/pictures"));
  EXPECT_TRUE(std::filesystem::exists(dir / "none/mixing_times.csv"));
  const auto [code2, output2] = run_capturing("-q run " + file.string() + " --out " + (dir / "nognuplot").string(), "PATH=/nonexistent");
  EXPECT_EQ(code2, 0) << output2;
  EXPECT_NE(output2.find("warning: gnuplot is not installed"), std::string::npos) << output2;
  EXPECT_TRUE(std::filesystem::exists(dir / "nognuplot/pictures/bed.gp"));
  EXPECT_TRUE(std::filesystem::exists(dir / "nognuplot/pictures/bed_animation.gp"));
}

TEST(CliRun, ADemRunWritesPicturesOfItsParticles) {
  test::TempDir dir("cli-run-dem-pictures");
  const auto file = dir.write("dem.toml", case_text);
  ASSERT_EQ(run_to_end("run " + file.string() + " --out " + (dir / "out").string() + " --set time.end=0.05"), 0);
  const std::string dat = slurp(dir / "out/pictures/bed.dat");
  EXPECT_EQ(std::count(dat.begin(), dat.end(), '#'), 4) << "a header and three frames";
  EXPECT_TRUE(std::filesystem::exists(dir / "out/pictures/bed_animation.gp"));
}

TEST(CliRun, TwoFluidCaseRejectsMisspeltKeysAndUnknownModels) {
  test::TempDir dir("cli-run-tfm-bad");
  const auto file = dir.write("tfm.toml", tfm_case_text);
  EXPECT_EQ(run_to_end("run " + file.string() + " --out " + (dir / "a").string() + " --set solids.diamter=1e-3"), 2);
  EXPECT_FALSE(std::filesystem::exists(dir / "a/dump"));  // rejected before anything is written
  EXPECT_EQ(run_to_end("run " + file.string() + " --out " + (dir / "b").string() + " --set model=twofluid"), 2);
  EXPECT_EQ(run_to_end("run " + file.string() + " --out " + (dir / "c").string() + " --resume " + (dir / "c").string()), 2);
}

TEST(CliRun, TwoFluidInterruptLeavesACheckpointAndResumeMatchesAStraightRun) {
  test::TempDir dir("cli-resume-tfm");
  const auto file = dir.write("tfm.toml", tfm_case_text);
  // Long enough to be interrupted in the middle; checkpoints only on the interrupt.
  const std::string sets = " --set time.end=0.03 --set output.checkpoint_every=1";
  ASSERT_EQ(run_to_end("run " + file.string() + " --out " + (dir / "straight").string() + sets), 0);
  const std::string out = (dir / "stopped").string();
  const pid_t pid = test::start_process({BEDMIX_BINARY, "-q", "run", file.string(), "--out", out, "--set", "time.end=0.03",
                                         "--set", "output.checkpoint_every=1"});
  ASSERT_GT(pid, 0);
  const int code = test::interrupt_when(pid, [&] { return std::filesystem::exists(dir / "stopped/dump/tracers_000003.lammpstrj"); });
  if (code == 0) GTEST_SKIP() << "the run finished before the interrupt arrived";
  EXPECT_EQ(code, 130);
  ASSERT_TRUE(std::filesystem::exists(dir / "stopped/checkpoint/state.bin"));
  // the stopped run wrote the mixing analysis of its snapshots so far: rows of the straight run's
  std::string bad;
  EXPECT_GT(test::rows_within(test::slurp(dir / "stopped/mixing.csv"), test::slurp(dir / "straight/mixing.csv"), &bad), 0) << bad;
  EXPECT_TRUE(std::filesystem::exists(dir / "stopped/mixing_times.csv"));
  ASSERT_EQ(run_to_end("run --resume " + out), 0);
  // Bit for bit: every output of the resumed run equals the straight run's.
  for (const char* f : {"timeseries.csv", "mixing.csv", "mixing_times.csv", "fields.pvd", "dump/tracers_000002.lammpstrj",
                        "dump/tracers_000030.lammpstrj", "vtk/fields_000030.vtr"})
    EXPECT_EQ(slurp(dir / "straight" / f), slurp(dir / "stopped" / f)) << f;
  EXPECT_NE(slurp(dir / "stopped/timeseries.csv").find(",bed_solids_fraction\n"), std::string::npos);

  // A truncated checkpoint is a clear input error, not a crash or a silent restart.
  const auto state = dir / "stopped/checkpoint/state.bin";
  const std::string bytes = slurp(state);
  std::ofstream(state, std::ios::binary | std::ios::trunc).write(bytes.data(), static_cast<std::streamsize>(bytes.size() / 2));
  EXPECT_EQ(run_to_end("run --resume " + out), 2);
}

TEST(CliRun, AFinishedTwoFluidRunContinuesToALaterEndAsAStraightRunWould) {
  test::TempDir dir("cli-continue-tfm");
  const auto file = dir.write("tfm.toml", tfm_case_text);
  ASSERT_EQ(run_to_end("run " + file.string() + " --out " + (dir / "straight").string() + " --set time.end=0.02"), 0);
  const std::string out = (dir / "part").string();
  ASSERT_EQ(run_to_end("run " + file.string() + " --out " + out + " --set time.end=0.01"), 0);
  ASSERT_TRUE(std::filesystem::exists(dir / "part/mixing_times.csv"));
  // Only a later time.end is taken; the rest of the case stays as it was run.
  EXPECT_EQ(run_to_end("run --resume " + out + " --set gas.pressure=4e5"), 2);
  EXPECT_EQ(run_to_end("run --resume " + out + " --set time.end=0.005"), 2);
  EXPECT_EQ(run_to_end("run --resume " + out + " --set time.end=0.01"), 2);
  ASSERT_EQ(run_to_end("run --resume " + out + " --set time.end=0.02"), 0);
  for (const char* f : {"case.toml", "timeseries.csv", "mixing.csv", "mixing_times.csv", "fields.pvd",
                        "dump/tracers_000010.lammpstrj", "dump/tracers_000020.lammpstrj", "vtk/fields_000020.vtr"})
    EXPECT_EQ(slurp(dir / "straight" / f), slurp(dir / "part" / f)) << f;
}

// A non-uniform, fluctuating distributor and TVD convection (issue 18's options) continue bit for
// bit too: the inflow pattern is a function of the seed, the place and the time, not a stored state.
TEST(CliRun, ATwoFluidRunWithAVaryingDistributorContinuesBitForBit) {
  test::TempDir dir("cli-continue-tfm-distributor");
  const auto file = dir.write("tfm.toml", tfm_case_text);
  const std::string sets = " --set distributor.spatial_amplitude=0.1 --set distributor.temporal_amplitude=0.1"
                           " --set distributor.correlation_time=0.003 --set 'numerics.convection_scheme=\"van_leer\"'";
  ASSERT_EQ(run_to_end("run " + file.string() + " --out " + (dir / "straight").string() + " --set time.end=0.02" + sets), 0);
  ASSERT_EQ(run_to_end("run " + file.string() + " --out " + (dir / "part").string() + " --set time.end=0.01" + sets), 0);
  ASSERT_EQ(run_to_end("run --resume " + (dir / "part").string() + " --set time.end=0.02"), 0);
  for (const char* f : {"timeseries.csv", "mixing.csv", "dump/tracers_000020.lammpstrj", "vtk/fields_000020.vtr"})
    EXPECT_EQ(slurp(dir / "straight" / f), slurp(dir / "part" / f)) << f;
  // and the options took effect: the run differs from the uniform one
  ASSERT_EQ(run_to_end("run " + file.string() + " --out " + (dir / "uniform").string() + " --set time.end=0.02"), 0);
  EXPECT_NE(slurp(dir / "straight/vtk/fields_000020.vtr"), slurp(dir / "uniform/vtk/fields_000020.vtr"));
}

TEST(CliRun, AFinishedDemRunContinuesOnItsFrameGridOnly) {
  test::TempDir dir("cli-continue-dem");
  const auto file = dir.write("case.toml", case_text);
  ASSERT_EQ(run_to_end("run " + file.string() + " --out " + (dir / "straight").string() + " --set time.end=0.1"), 0);
  const std::string out = (dir / "part").string();
  ASSERT_EQ(run_to_end("run " + file.string() + " --out " + out + " --set time.end=0.05"), 0);
  ASSERT_EQ(run_to_end("run --resume " + out + " --set time.end=0.1"), 0);
  for (int f = 0; f <= 4; ++f) {
    const std::string name = "dump/particles_00000" + std::to_string(f) + ".lammpstrj";
    EXPECT_EQ(slurp(dir / "straight" / name), slurp(dir / "part" / name)) << name;
  }
  // the log rows the same but for their last column, the wall time
  const auto without_wall_time = [](const std::string& text) {
    std::string rows;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) rows += line.substr(0, line.rfind(',')) + "\n";
    return rows;
  };
  EXPECT_EQ(without_wall_time(slurp(dir / "straight/log.csv")), without_wall_time(slurp(dir / "part/log.csv")));
  // An end between two frames, or a frame interval that follows time.end, cannot be continued.
  ASSERT_EQ(run_to_end("run " + file.string() + " --out " + (dir / "odd").string() + " --set time.end=0.03"), 0);
  EXPECT_EQ(run_to_end("run --resume " + (dir / "odd").string() + " --set time.end=0.1"), 2);
  std::string no_every = case_text;
  no_every.erase(no_every.find("every = 0.025\n"), std::string("every = 0.025\n").size());
  const auto file2 = dir.write("no_every.toml", no_every);
  ASSERT_EQ(run_to_end("run " + file2.string() + " --out " + (dir / "default").string() + " --set time.end=0.01"), 0);
  EXPECT_EQ(run_to_end("run --resume " + (dir / "default").string() + " --set time.end=0.02"), 2);
}

TEST(CliRun, NoCaseRunsTheBuiltInPaperBed) {
  test::TempDir dir("cli-run-default");
  const auto out = dir / "out";
  ASSERT_EQ(run_to_end("run --out " + out.string() + " --set time.end=0.001 --set tracers.count=300"), 0);
  const std::string as_run = slurp(out / "case.toml");
  EXPECT_NE(as_run.find("tfm"), std::string::npos);
  EXPECT_NE(as_run.find("200000"), std::string::npos);  // 2 bar
  EXPECT_EQ(line_count(out / "timeseries.csv"), 1u + 2u);
}

}  // namespace
}  // namespace bedmix
