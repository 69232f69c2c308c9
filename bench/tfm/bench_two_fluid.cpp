// Wall time per simulated second of the paper's 2-bar bed (cases/paper/tfm.toml: 20 x 120 cells,
// dt = 2e-5 s): the bed is first run for 0.01 s (start-up), then the benchmark times solver steps.
// Counter "wall_s_per_simulated_s" = wall time per step / dt. Target (issue 5): at most 60.
#include <benchmark/benchmark.h>

#include <chrono>
#include <string>

#include "config/case_file.hpp"
#include "sim/tfm_case.hpp"
#include "tfm/tfm_case.hpp"
#include "tfm/two_fluid.hpp"

namespace {

void BM_PaperBedTwoBar(benchmark::State& bench) {
  using namespace bedmix;
  auto file = config::CaseFile::from_file(std::string(BEDMIX_SOURCE_DIR) + "/cases/paper/tfm.toml");
  if (bench.range(0) > 0) file.set("numerics.max_outer_iterations=" + std::to_string(bench.range(0)));
  const tfm::TfmCase c = sim::read_tfm_case(file.root());
  tfm::TwoFluidSolver solver(c.grid, c.settings);
  tfm::TwoFluidState st = solver.initial_bed(c.bed_height, c.bed_solids_fraction);
  solver.advance_to(st, 0.01);
  double simulated = 0.0, wall = 0.0;
  long outer = 0, steps = 0;
  for (auto _ : bench) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = solver.step(st);
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    simulated += r.time_step;
    outer += r.outer_iterations;
    ++steps;
  }
  bench.counters["wall_s_per_simulated_s"] = wall / simulated;
  bench.counters["outer_iterations_per_step"] = static_cast<double>(outer) / static_cast<double>(steps);
}
// argument: max_outer_iterations (0: the case's 30, converged to 1e-5; 1: non-iterative steps)
BENCHMARK(BM_PaperBedTwoBar)->Arg(0)->Arg(1)->Iterations(2500)->Unit(benchmark::kMillisecond);  // 0.05 s simulated

}  // namespace
