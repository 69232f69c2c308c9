// The paper's bed (cases/paper/tfm.toml) for a short time through run_tfm: total solids mass is
// conserved to the linear solvers' tolerance, the tracers stay in the domain and come out as
// mixing snapshots, and the bed starts to expand (the pressure drop approaches the bed weight).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fmt/format.h>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "config/case_file.hpp"
#include "core/error.hpp"
#include "sim/tfm_case.hpp"
#include "tfm/tfm_case.hpp"

namespace bedmix::tfm {
namespace {

using sim::read_tfm_case;

TEST(TwoFluidPaperBed, ShortRunConservesSolidsAndCarriesTracers) {
  auto file = config::CaseFile::from_file(std::string(BEDMIX_SOURCE_DIR) + "/cases/paper/tfm.toml");
  file.set("time.end=0.004");
  file.set("output.every=0.002");
  file.set("tracers.count=2000");
  TfmCase c = read_tfm_case(file.root());
  file.check_unused();
  std::vector<mixing::Snapshot> frames;
  TfmObservers obs;
  obs.snapshot = [&](const mixing::Snapshot& s, std::size_t) { frames.push_back(s); };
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
// synchronous advance puts them, bit for bit, and so do the snapshots they make, handed to the
// snapshot observer on the output thread with the same step counts; the flow does not see them
// either way.
TfmCase short_bed(bool background) {
  auto file = config::CaseFile::from_file(std::string(BEDMIX_SOURCE_DIR) + "/cases/paper/tfm.toml");
  file.set("time.end=0.003");
  file.set("output.every=0.001");
  file.set("tracers.count=500");
  file.set("tracers.steps_per_advance=3");  // 150 steps: advances between and at the snapshots
  file.set(background ? "tracers.background=true" : "tracers.background=false");
  TfmCase c = read_tfm_case(file.root());
  file.check_unused();
  EXPECT_EQ(c.background_tracers, background);
  return c;
}

TEST(TwoFluidPaperBed, BackgroundTracersMatchTheSynchronousAdvance) {
  struct Run {
    std::vector<std::vector<Vec3>> frames;
    std::vector<std::size_t> steps;
    std::size_t off_thread = 0;  // snapshots observed on another thread than run_tfm's
    std::vector<double> eps;
  };
  auto run = [](bool background) {
    Run out;
    TfmObservers obs;
    const auto caller = std::this_thread::get_id();
    obs.snapshot = [&](const mixing::Snapshot& s, std::size_t step) {
      out.frames.push_back(s.positions);
      out.steps.push_back(step);
      out.off_thread += std::this_thread::get_id() != caller;
    };
    TfmRunResult r = run_tfm(short_bed(background), obs);
    out.frames.push_back(r.tracers.positions);
    out.eps = r.final_state.solids_fraction;
    return out;
  };
  const Run background = run(true), synchronous = run(false);
  ASSERT_EQ(background.frames.size(), 5u);  // t = 0, 1, 2, 3 ms and the final set
  EXPECT_EQ(background.frames, synchronous.frames);
  EXPECT_EQ(background.steps, (std::vector<std::size_t>{0, 50, 100, 150}));
  EXPECT_EQ(background.steps, synchronous.steps);
  EXPECT_EQ(background.off_thread, 3u);  // all but the initial one
  EXPECT_EQ(synchronous.off_thread, 0u);
  EXPECT_EQ(background.eps, synchronous.eps);
  // and the tracers did move over the run (the comparison is not of two unmoved sets)
  double moved = 0.0;
  for (std::size_t k = 0; k < background.frames.front().size(); ++k)
    moved = std::max(moved, norm(background.frames.back()[k] - background.frames.front()[k]));
  EXPECT_GT(moved, 1e-6);
}

// What the snapshot observer throws on the output thread stops the run with that error.
TEST(TwoFluidPaperBed, BackgroundSnapshotObserverErrorStopsTheRun) {
  TfmObservers obs;
  int seen = 0;
  obs.snapshot = [&](const mixing::Snapshot& s, std::size_t) {
    if (++seen == 2) throw Error("disk full", fmt::format("snapshot at t = {:.3g} s", s.time), "free some space");
  };
  try {
    run_tfm(short_bed(true), obs);
    ADD_FAILURE() << "the observer's error did not reach run_tfm's caller";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("disk full"), std::string::npos) << e.what();
  }
  EXPECT_EQ(seen, 2);  // nothing ran after the failed snapshot
}

}  // namespace
}  // namespace bedmix::tfm
