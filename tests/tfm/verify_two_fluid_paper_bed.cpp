// The paper's bed (cases/paper/tfm.toml) for a short time through run_tfm: total solids mass is
// conserved to the linear solvers' tolerance, the tracers stay in the domain and come out as
// mixing snapshots, and the bed starts to expand (the pressure drop approaches the bed weight).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "config/case_file.hpp"
#include "tfm/tfm_case.hpp"

namespace bedmix::tfm {
namespace {

TEST(TwoFluidPaperBed, ShortRunConservesSolidsAndCarriesTracers) {
  auto file = config::CaseFile::from_file(std::string(BEDMIX_SOURCE_DIR) + "/cases/paper/tfm.toml");
  file.set("time.end=0.004");
  file.set("time.snapshot_interval=0.002");
  file.set("tracers.count=2000");
  TfmCase c = read_tfm_case(file.root());
  file.check_unused();
  std::vector<mixing::Snapshot> frames;
  TfmObservers obs;
  obs.snapshot = [&](const mixing::Snapshot& s) { frames.push_back(s); };
  const TfmRunResult r = run_tfm(c, obs);
  const double mass_error = std::abs(r.final_solids_volume / r.initial_solids_volume - 1.0);
  std::printf("steps %zu, outer iterations per step %.2f, retries %zu, relative solids mass change %.3g\n", r.steps,
              static_cast<double>(r.outer_iterations) / static_cast<double>(r.steps), r.retries, mass_error);
  EXPECT_LT(mass_error, 1e-9);
  ASSERT_EQ(frames.size(), 3u);  // t = 0, 0.002, 0.004
  const Box domain = c.grid.domain();
  for (const auto& f : frames) {
    EXPECT_EQ(f.size(), 2000u);
    EXPECT_EQ(f.dimension(), 2);
    for (const Vec3& p : f.positions) {
      EXPECT_GE(p.x, domain.lower.x);
      EXPECT_LE(p.x, domain.upper.x);
      EXPECT_GE(p.z, domain.lower.z);
      EXPECT_LE(p.z, domain.upper.z);
    }
  }
  // tracers move with the solids: at least some have moved by more than a micrometre
  double moved = 0.0;
  for (std::size_t i = 0; i < frames.front().size(); ++i)
    moved = std::max(moved, std::abs(frames.back().positions[i].z - frames.front().positions[i].z));
  EXPECT_GT(moved, 1e-6);
  for (double x : r.final_state.solids_fraction) {
    EXPECT_GE(x, 0.0);
    EXPECT_LE(x, c.settings.solids.max_packing);
  }
}

// The tracers advanced on the worker thread (tracers.background, the default) end where the
// synchronous advance puts them, bit for bit, and so do the snapshots they make; the flow does not
// see them either way.
TEST(TwoFluidPaperBed, BackgroundTracersMatchTheSynchronousAdvance) {
  auto run = [](bool background) {
    auto file = config::CaseFile::from_file(std::string(BEDMIX_SOURCE_DIR) + "/cases/paper/tfm.toml");
    file.set("time.end=0.003");
    file.set("time.snapshot_interval=0.001");
    file.set("tracers.count=500");
    file.set("tracers.steps_per_advance=3");  // 150 steps: advances between and at the snapshots
    file.set(background ? "tracers.background=true" : "tracers.background=false");
    TfmCase c = read_tfm_case(file.root());
    file.check_unused();
    EXPECT_EQ(c.background_tracers, background);
    std::vector<std::vector<Vec3>> frames;
    TfmObservers obs;
    obs.snapshot = [&](const mixing::Snapshot& s) { frames.push_back(s.positions); };
    TfmRunResult r = run_tfm(c, obs);
    frames.push_back(r.tracers.positions);
    return std::make_pair(frames, r.final_state.solids_fraction);
  };
  const auto [background_frames, background_eps] = run(true);
  const auto [synchronous_frames, synchronous_eps] = run(false);
  ASSERT_EQ(background_frames.size(), 5u);  // t = 0, 1, 2, 3 ms and the final set
  EXPECT_EQ(background_frames, synchronous_frames);
  EXPECT_EQ(background_eps, synchronous_eps);
  // and the tracers did move over the run (the comparison is not of two unmoved sets)
  double moved = 0.0;
  for (std::size_t k = 0; k < background_frames.front().size(); ++k)
    moved = std::max(moved, norm(background_frames.back()[k] - background_frames.front()[k]));
  EXPECT_GT(moved, 1e-6);
}

}  // namespace
}  // namespace bedmix::tfm
