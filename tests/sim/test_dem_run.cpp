// The DEM run loop: outputs, unknown keys, time-step refusal, and resuming bit for bit.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "core/error.hpp"
#include "sim/dem_run.hpp"
#include "support/temp_dir.hpp"

namespace bedmix::sim {
namespace {

constexpr const char* small_case = R"(
model = "dem"
[domain]
lower = [0.0, 0.0, 0.0]
upper = [0.008, 0.008, 0.02]
periodic = [true, false, false]
[time]
step = 2e-5
end = 0.03
integrator = "velocity_verlet"
[particles]
diameter = 1e-3
density = 925.0
[particles.fill]
lower = [0.0, 0.0, 0.003]
count = 300
seed = 3
[contact]
stiffness = 7.0
restitution = 0.9
tangential_restitution = 0.33
friction = 0.3
[walls]
friction = 0.2
[[walls.plane]]
normal = [0.0, 1.0, 1.0]
point = [0.0, 0.0, 0.002]
[output]
every = 0.005
checkpoint_every = 0.01
)";

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// log.csv without the wall-clock column.
std::string log_without_wall_time(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::string line, out;
  while (std::getline(in, line)) out += line.substr(0, line.rfind(',')) + "\n";
  return out;
}

TEST(DemRun, WritesFramesLogAndCase) {
  test::TempDir dir("dem-run");
  auto file = config::CaseFile::from_string(small_case, "small.toml", dir.path());
  RunOptions options;
  options.out_dir = dir / "out";
  const RunResult r = run_dem_case(file, options);
  EXPECT_TRUE(r.completed);
  EXPECT_EQ(r.steps, 1500);
  EXPECT_EQ(r.frames, 7u);  // t = 0, 0.005, ..., 0.03
  EXPECT_TRUE(std::filesystem::exists(dir / "out/case.toml"));
  EXPECT_TRUE(std::filesystem::exists(dir / "out/dump/particles_000006.lammpstrj"));
  EXPECT_TRUE(std::filesystem::exists(dir / "out/vtk/particles_000006.vtp"));
  const std::string pvd = slurp(dir / "out/particles.pvd");
  EXPECT_NE(pvd.find("vtk/particles_000006.vtp"), std::string::npos);
  const std::string dump = slurp(dir / "out/dump/particles_000006.lammpstrj");
  EXPECT_NE(dump.find("ITEM: TIME"), std::string::npos);
  EXPECT_NE(dump.find("ITEM: ATOMS id type x y z vx vy vz radius"), std::string::npos);
  EXPECT_NE(dump.find("pp ff ff"), std::string::npos);
}

TEST(DemRun, ResumeContinuesBitForBit) {
  test::TempDir dir("dem-resume");
  {
    auto file = config::CaseFile::from_string(small_case, "small.toml", dir.path());
    RunOptions options;
    options.out_dir = dir / "straight";
    ASSERT_TRUE(run_dem_case(file, options).completed);
  }
  {
    auto file = config::CaseFile::from_string(small_case, "small.toml", dir.path());
    RunOptions options;
    options.out_dir = dir / "stopped";
    options.stop_after_steps = 777;  // not at a frame or checkpoint boundary
    const RunResult r = run_dem_case(file, options);
    EXPECT_FALSE(r.completed);
    EXPECT_EQ(r.steps, 777);
  }
  {
    auto file = config::CaseFile::from_file(dir / "stopped/case.toml");
    RunOptions options;
    options.out_dir = dir / "stopped";
    options.resume = true;
    ASSERT_TRUE(run_dem_case(file, options).completed);
  }
  for (int f = 0; f <= 6; ++f) {
    const std::string name = "dump/particles_00000" + std::to_string(f) + ".lammpstrj";
    EXPECT_EQ(slurp(dir / "straight" / name), slurp(dir / "stopped" / name)) << name;
    const std::string vtp = "vtk/particles_00000" + std::to_string(f) + ".vtp";
    EXPECT_EQ(slurp(dir / "straight" / vtp), slurp(dir / "stopped" / vtp)) << vtp;
  }
  EXPECT_EQ(log_without_wall_time(dir / "straight/log.csv"), log_without_wall_time(dir / "stopped/log.csv"));
  EXPECT_EQ(slurp(dir / "straight/particles.pvd"), slurp(dir / "stopped/particles.pvd"));
}

TEST(DemRun, RejectsUnknownKeysAndUnstableSteps) {
  test::TempDir dir("dem-bad");
  std::string misspelt = small_case;
  misspelt.replace(misspelt.find("friction = 0.3"), 14, "frction = 0.3");
  auto file = config::CaseFile::from_string(misspelt, "bad.toml", dir.path());
  RunOptions options;
  options.out_dir = dir / "out";
  try {
    run_dem_case(file, options);
    FAIL() << "an unknown key must be an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("friction"), std::string::npos) << e.what();
  }
  auto unstable = config::CaseFile::from_string(small_case, "small.toml", dir.path());
  unstable.set("time.step=2e-4");
  try {
    run_dem_case(unstable, options);
    FAIL() << "a step above t_c/5 must be refused";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::input);
    EXPECT_NE(std::string(e.what()).find("largest stable step"), std::string::npos) << e.what();
  }
  auto both = config::CaseFile::from_string(std::string(small_case) + "\n", "small.toml", dir.path());
  both.set("particles.file=\"p.csv\"");
  EXPECT_THROW(run_dem_case(both, options), Error);
}

TEST(DemRun, ReadsParticleFiles) {
  test::TempDir dir("dem-file");
  dir.write("p.csv", "id,x,y,z,vx,vy,vz,diameter,density,type\n1,0.004,0.004,0.01,0,0,0,1e-3,925,1\n"
                     "2,0.004,0.004,0.015,0,0,0,1e-3,925,0\n");
  std::string text = small_case;
  const auto a = text.find("[particles]");
  const auto b = text.find("[contact]");
  text.replace(a, b - a, "[particles]\nfile = \"p.csv\"\n");
  auto file = config::CaseFile::from_string(text, "file.toml", dir.path());
  RunOptions options;
  options.out_dir = dir / "out";
  const RunResult r = run_dem_case(file, options);
  EXPECT_EQ(r.particles, 2u);
  dir.write("bad.csv", "id,x,y,z,vx,vy,vz,diameter,density\n1,0.004,zero,0.01,0,0,0,1e-3,925\n");
  text.replace(text.find("p.csv"), 5, "bad.csv");
  auto bad = config::CaseFile::from_string(text, "file.toml", dir.path());
  try {
    run_dem_case(bad, options);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.csv:2"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace bedmix::sim
