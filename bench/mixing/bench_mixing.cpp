// Mixing analysis speed and memory (results in bench/results/mixing.md):
//  - BM_AddFrame: add() of one frame of 10^6 particles after the reference frame, the paper's four
//    methods (or all six) on three axes; target <= 1 s wall on the 2-core test machine.
//  - BM_KNearest: the k = 12 nearest neighbours of the 10^6 points of such a frame, build and
//    queries, with the cell grid (0) and the nanoflann k-d tree (1) (mixing/neighbours.hpp).
//  - BM_Stream100Frames: 100 frames of 10^6 particles streamed through one Analysis; reports the
//    peak resident set (getrusage), target < 1 GiB. Run it alone (--benchmark_filter) so the
//    peak belongs to it.
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <cmath>

#include "mixing/analysis.hpp"
#include "mixing/neighbours.hpp"
#include "support/mixing_frames.hpp"

using namespace bedmix;
using namespace bedmix::mixing;

namespace {

/// CPU seconds of the whole process (all threads), to separate work from waiting on a shared machine.
double process_cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

// 10^6 particles of 1 mm at a solids fraction ~0.6 fill a cube of ~0.0955 m.
constexpr std::size_t particles = 1000000;
const Box bed{{0, 0, 0}, {0.0955, 0.0955, 0.0955}};

void perturb(Snapshot& s, Rng& rng, double step) {
  for (auto& p : s.positions) {
    p += step * Vec3{rng.normal(), rng.normal(), rng.normal()};
    for (std::size_t d = 0; d < 3; ++d) p[d] = std::clamp(p[d], bed.lower[d], bed.upper[d]);
  }
}

AnalysisOptions options(bool all_six) {
  AnalysisOptions o;
  if (all_six) {
    o.methods = {Method::average_height, Method::lacey, Method::nearest_neighbours, Method::neighbour_distance,
                 Method::doucet, Method::dispersion};
  }
  return o;
}

void BM_AddFrame(benchmark::State& state) {
  Rng rng(1);
  const Snapshot f0 = test::random_frame(particles, bed, rng);
  Snapshot f1 = f0;
  perturb(f1, rng, 2e-3);
  Analysis analysis(options(state.range(0) != 0));
  analysis.add(f0);
  double t = 0;
  const double cpu0 = process_cpu_seconds();
  for (auto _ : state) {
    f1.time = (t += 0.01);
    analysis.add(f1);
    benchmark::DoNotOptimize(analysis.curves().data());
  }
  state.counters["process_cpu_s_per_add"] = (process_cpu_seconds() - cpu0) / static_cast<double>(state.iterations());
  state.counters["particles"] = static_cast<double>(particles);
}
BENCHMARK(BM_AddFrame)->Arg(0)->Arg(1)->ArgName("all_six")->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(5);

void BM_KNearest(benchmark::State& state) {
  Rng rng(1);
  const Snapshot f0 = test::random_frame(particles, bed, rng);
  PointSet points;
  points.coordinates.reserve(3 * particles);
  for (const Vec3& p : f0.positions) points.coordinates.insert(points.coordinates.end(), {p[0], p[1], p[2]});
  const auto kind = state.range(0) == 0 ? NeighbourSearch::Kind::grid : NeighbourSearch::Kind::kd_tree;
  std::vector<std::uint32_t> first(particles);
  const double cpu0 = process_cpu_seconds();
  for (auto _ : state) {
    NeighbourSearch search(points, kind);
    search.for_each_k_nearest(12, [&](std::size_t i, std::span<const std::uint32_t> nb) { first[i] = nb[0]; });
    benchmark::DoNotOptimize(first.data());
  }
  state.counters["process_cpu_s"] = (process_cpu_seconds() - cpu0) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_KNearest)->Arg(0)->Arg(1)->ArgName("kd_tree")->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

void BM_Stream100Frames(benchmark::State& state) {
  for (auto _ : state) {
    Rng rng(2);
    Snapshot frame = test::random_frame(particles, bed, rng);
    Analysis analysis(options(true));
    for (int f = 0; f < 100; ++f) {
      frame.time = 0.01 * f;
      analysis.add(frame);
      perturb(frame, rng, 5e-4);
    }
    benchmark::DoNotOptimize(analysis.curves().data());
  }
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  state.counters["peak_rss_MiB"] = static_cast<double>(usage.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}
BENCHMARK(BM_Stream100Frames)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);

}  // namespace
