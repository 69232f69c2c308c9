// Particles given in a file that overlap: a warning naming the worst pair (ids, positions) and its
// overlap; an input error above half the smaller diameter unless particles.allow_overlap = true.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <chrono>
#include <string>

#include "config/case_file.hpp"
#include "core/error.hpp"
#include "dem/fill.hpp"
#include "sim/dem_case.hpp"
#include "support/error_message.hpp"
#include "support/temp_dir.hpp"

namespace bedmix::sim {
namespace {

using test::message_of;

std::string case_with(const std::string& extra = {}) {
  return R"(model = "dem"
[domain]
lower = [0.0, 0.0, 0.0]
upper = [0.01, 0.01, 0.01]
[time]
step = 2e-5
end = 1e-3
[particles]
file = "p.csv"
)" + extra;
}

/// Two 1 mm spheres of ids 7 and 9 whose centres are `distance` apart along x, and a third far off.
std::string two_spheres(double distance) {
  return fmt::format("id,x,y,z,vx,vy,vz,diameter,density\n"
                     "7,0.004,0.005,0.005,0,0,0,1e-3,925\n"
                     "9,{},0.005,0.005,0,0,0,1e-3,925\n"
                     "11,0.008,0.008,0.008,0,0,0,1e-3,925\n",
                     0.004 + distance);
}

TEST(ParticleOverlap, SpheresThatDoNotTouchRunWithoutAWord) {
  test::TempDir dir("overlap-none");
  dir.write("p.csv", two_spheres(1.5e-3));
  auto file = config::CaseFile::from_string(case_with(), "c.toml", dir.path());
  EXPECT_EQ(read_dem_case(file).particles.size(), 3u);
  EXPECT_TRUE(file.warnings().empty());
}

TEST(ParticleOverlap, ASmallOverlapIsAWarningNamingTheWorstPair) {
  test::TempDir dir("overlap-small");
  dir.write("p.csv", two_spheres(0.9e-3));  // 0.1 mm overlap
  auto file = config::CaseFile::from_string(case_with(), "c.toml", dir.path());
  read_dem_case(file);
  ASSERT_EQ(file.warnings().size(), 1u);
  const std::string& w = file.warnings()[0];
  EXPECT_NE(w.find("c.toml:9:"), std::string::npos) << w;
  EXPECT_NE(w.find("1 pair of particles overlaps"), std::string::npos) << w;
  EXPECT_NE(w.find("id 7 at (0.004, 0.005, 0.005) m"), std::string::npos) << w;
  EXPECT_NE(w.find("id 9 at (0.0049, 0.005, 0.005) m"), std::string::npos) << w;
  EXPECT_NE(w.find("by 0.0001 m (0.1 of the smaller diameter)"), std::string::npos) << w;
}

TEST(ParticleOverlap, MoreThanHalfTheSmallerDiameterIsAnInputError) {
  test::TempDir dir("overlap-large");
  dir.write("p.csv", two_spheres(0.2e-3));  // two 1 mm spheres 0.2 mm apart: 0.8 mm overlap
  auto file = config::CaseFile::from_string(case_with(), "c.toml", dir.path());
  ErrorKind kind = ErrorKind::internal;
  const std::string msg = message_of([&] { read_dem_case(file); }, &kind);
  EXPECT_EQ(kind, ErrorKind::input);
  EXPECT_NE(msg.find("id 7 at (0.004, 0.005, 0.005) m and id 9 at (0.0042, 0.005, 0.005) m"), std::string::npos) << msg;
  EXPECT_NE(msg.find("by 0.0008 m (0.8 of the smaller diameter)"), std::string::npos) << msg;
  EXPECT_NE(msg.find("c.toml:9:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("particles.allow_overlap = true"), std::string::npos) << msg;
}

TEST(ParticleOverlap, TheCaseMayAllowItExplicitly) {
  test::TempDir dir("overlap-allowed");
  dir.write("p.csv", two_spheres(0.2e-3));
  auto file = config::CaseFile::from_string(case_with("allow_overlap = true\n"), "c.toml", dir.path());
  EXPECT_EQ(read_dem_case(file).particles.size(), 3u);
  EXPECT_NO_THROW(file.check_unused());
  ASSERT_EQ(file.warnings().size(), 1u);
  EXPECT_NE(file.warnings()[0].find("by 0.0008 m"), std::string::npos) << file.warnings()[0];
  EXPECT_NE(file.warnings()[0].find("(particles.allow_overlap = true)"), std::string::npos) << file.warnings()[0];
}

TEST(ParticleOverlap, PeriodicImagesAreNeighboursToo) {
  dem::ParticleStore p;
  p.add_sphere(1, 0, {0.0002, 0.005, 0.005}, {}, 1e-3, 925.0);
  p.add_sphere(2, 0, {0.0096, 0.005, 0.005}, {}, 1e-3, 925.0);  // 0.6 mm apart across the x faces
  dem::Domain domain;
  domain.box = {{0.0, 0.0, 0.0}, {0.01, 0.01, 0.01}};
  EXPECT_EQ(worst_overlap(p, domain).pairs, 0u);
  domain.periodic = {true, false, false};
  const ParticleOverlap w = worst_overlap(p, domain);
  EXPECT_EQ(w.pairs, 1u);
  EXPECT_NEAR(w.overlap, 0.4e-3, 1e-12);
}

// One displaced sphere among 216,000 on a touching lattice: found in one linked-cell pass.
TEST(ParticleOverlap, FindsTheWorstPairAmongManyParticles) {
  const int side = 60;
  dem::ParticleStore p;
  dem::FillSpec spec;
  spec.diameter = 1e-3;
  spec.density = 925.0;
  spec.count = static_cast<std::size_t>(side) * side * side;
  const double edge = side * 1e-3 * (1.0 + 1e-9);  // whole spheres touching, with room for round-off
  spec.region = {{0.0, 0.0, 0.0}, {edge, edge, edge}};
  dem::fill_lattice(p, spec);
  ASSERT_EQ(p.size(), spec.count);
  const std::size_t moved = p.size() / 2 + side / 2;
  p.x[moved].x += 0.3e-3;  // into its neighbour along +x by 0.3 mm
  dem::Domain domain;
  domain.box = spec.region;
  const auto start = std::chrono::steady_clock::now();
  const ParticleOverlap w = worst_overlap(p, domain);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_NEAR(w.overlap, 0.3e-3, 1e-9);
  EXPECT_TRUE(w.first == moved || w.second == moved);
  EXPECT_LT(seconds, 20.0) << "a linked-cell pass, not all pairs";
}

}  // namespace
}  // namespace bedmix::sim
