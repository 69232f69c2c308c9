// One gas time step (all outer iterations) on the paper's 20 x 120 grid and on 10 x 10 x 60, with a
// bubbling-bed-like porosity field that changes every step and Beetstra drag from the current slip.
// Counters: linear_share (pressure solver time / step time), outer iterations and pressure
// iterations per step. Step3DDpm: 10 x 10 x 60 with the CFD-DEM paper case's gas settings.
// PressureSystem2D: the 20 x 120 pressure matrix alone (one factorisation, three solves).
// Step2DThreads, Step3DDpmThreads: GasSolverSettings::threads = 1, 2 (wall and process CPU time).
// Step3DScaling, Step2DScaling: 3D beds from 10 x 10 x 60 to 100 x 100 x 120 cells, 2D beds from
// 20 x 120 to 160 x 960, per pressure solver.
// The issue-4 figures (bench/results/fluid.md):
//   bench_fluid --benchmark_filter='Step2D/solver:0/|Step3D/solver:0/|Step3DDpm/solver:0/outer:20|Step3DDpm/solver:6/outer:1|PressureSystem2D' --benchmark_min_time=2
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include <Eigen/OrderingMethods>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <vector>

#include "closures/drag.hpp"
#include "fluid/linear/banded_cholesky.hpp"
#include "core/rng.hpp"
#include "fluid/gas.hpp"
#include "fluid/gas_solver.hpp"

namespace bedmix::fluid {
namespace {
using linear::BandedCholesky;

struct BedFixture {
  Grid grid;
  GasSolver solver;
  GasState state;
  Field eps_old, eps_new;
  FaceField drag;
  Rng rng{7};
  double t = 0.0;
  double dt;
  GasProperties gas{ideal_gas_density(1e5, 293.15), 1.8e-5};

  // dpm: the CFD-DEM paper case's gas settings (the solver's default tolerances, outer 1e-6 and
  // pressure 1e-10, and its gas step of 5 x 2e-5 s) instead of the benchmark's 1e-4, 1e-8, 2e-5 s.
  static GasSolverSettings settings(PressureSolver solver, int outer, bool dpm, int threads) {
    GasSolverSettings s;
    s.threads = threads;
    s.density = ideal_gas_density(1e5, 293.15);
    s.viscosity = 1.8e-5;
    s.max_outer_iterations = outer;
    if (!dpm) {
      s.outer_tolerance = 1e-4;
      s.pressure_tolerance = 1e-8;
    }
    s.pressure_solver = solver;
    return s;
  }

  // warmup: steps to develop the flow before the measured ones.
  BedFixture(const Grid& g, PressureSolver pressure_solver, int outer, bool dpm = false, int threads = 1, int warmup = 20)
      : grid(g),
        solver(g, Boundaries::fluidized_bed(0.267 + 0.177), settings(pressure_solver, outer, dpm, threads)),
        state(make_gas_state(g)),
        eps_old(make_cell_field(g, 1.0)),
        eps_new(make_cell_field(g, 1.0)),
        drag(make_face_field(g)),
        dt(dpm ? 1e-4 : 2e-5) {
    // A bed of height 0.04 m with a bubble-like void in it, in a domain of 0.025 x 0.15 m (x, z);
    // in other domains the same shape scaled with the domain's height, centred in x.
    const Box domain = grid.domain();
    const double scale = (domain.upper.z - domain.lower.z) / 0.15, centre = 0.5 * (domain.lower.x + domain.upper.x);
    for_each_cell(grid, [&](const Index3& c) {
      const Vec3 x = grid.cell_centre(c);
      const double r = std::hypot(x.x - centre, x.z - 0.02 * scale);
      eps_new(c) = x.z > 0.04 * scale ? 1.0 : (r < 0.006 * scale ? 0.95 : 0.42 + 0.05 * rng.uniform());
    });
    eps_old = eps_new;
    for (int n = 0; n < warmup; ++n) advance();  // develop the flow
  }

  void update_coupling() {
    eps_old = eps_new;
    for_each_cell(grid, [&](const Index3& c) {
      if (eps_new(c) < 1.0) eps_new(c) = std::clamp(eps_new(c) + 0.002 * (rng.uniform() - 0.5), 0.4, 0.99);
    });
    for (int a = 0; a < 3; ++a) {
      if (!grid.is_active(a)) continue;
      const Index3 e = unit_index(a);
      for_each_face(grid, a, 1, grid.count(a) - 1, [&](const Index3& f) {
        const double eps = 0.5 * (eps_new(f) + eps_new(f - e));
        drag[a](f) = eps < 0.999 ? closures::drag_coefficient(&closures::drag_beetstra_2007, 1.0 - eps, gas.density,
                                                              state.velocity[a](f), gas.viscosity, 1e-3)
                                 : 0.0;
      });
    }
  }

  StepReport advance() {
    update_coupling();
    const StepReport r = solver.step(state, {&eps_old, &eps_new, &drag, nullptr}, dt, t);
    t = r.time;
    return r;
  }
};

void run(benchmark::State& bench, const Grid& grid, PressureSolver solver, int outer, bool dpm = false, int threads = 1,
         int warmup = 20) {
  BedFixture bed(grid, solver, outer, dpm, threads, warmup);
  double linear = 0.0, total = 0.0, outer_sum = 0.0, pressure_sum = 0.0;
  for (auto _ : bench) {
    bench.PauseTiming();
    bed.update_coupling();
    bench.ResumeTiming();
    const StepReport r = bed.solver.step(bed.state, {&bed.eps_old, &bed.eps_new, &bed.drag, nullptr}, bed.dt, bed.t);
    bed.t = r.time;
    linear += r.linear_solver_seconds;
    total += r.step_seconds;
    outer_sum += r.outer_iterations;
    pressure_sum += r.pressure_iterations;
  }
  const double n = static_cast<double>(bench.iterations());
  bench.counters["linear_share"] = total > 0.0 ? linear / total : 0.0;
  bench.counters["outer_per_step"] = outer_sum / n;
  bench.counters["pressure_iterations_per_step"] = pressure_sum / n;
  bench.counters["cells"] = static_cast<double>(grid.cell_count());
}

const Box bed_2d{{0, 0, 0}, {0.025, 0.025, 0.15}};

void Step2D(benchmark::State& s) {
  run(s, Grid::planar(bed_2d, 20, 120), static_cast<PressureSolver>(s.range(0)), static_cast<int>(s.range(1)));
}
void Step3D(benchmark::State& s) {
  run(s, Grid::box(bed_2d, 10, 10, 60), static_cast<PressureSolver>(s.range(0)), static_cast<int>(s.range(1)));
}

// The pressure system alone: a 5-point matrix on nx x nz cells with coefficients varying by 10x
// (outlet on top), one factorisation and three solves, as in a step with three outer iterations.
// range(0): 0 Eigen SimplicialLDLT (AMD, pattern analysed once), 1 BandedCholesky.
void PressureSystem2D(benchmark::State& bench) {
  const int nx = 20, nz = 120, n = nx * nz;
  Rng rng{3};
  std::vector<double> cx(static_cast<std::size_t>(n)), cz(static_cast<std::size_t>(n));
  for (auto& c : cx) c = 1.0 + 9.0 * rng.uniform();
  for (auto& c : cz) c = 1.0 + 9.0 * rng.uniform();
  std::vector<Eigen::Triplet<double>> t;
  const auto at = [&](int i, int k) { return i + nx * k; };
  for (int k = 0; k < nz; ++k)
    for (int i = 0; i < nx; ++i) {
      const int r = at(i, k);
      const auto couple = [&](int q, double c) {
        t.emplace_back(r, r, c);
        t.emplace_back(q, q, c);
        t.emplace_back(r, q, -c);
        t.emplace_back(q, r, -c);
      };
      if (i > 0) couple(at(i - 1, k), cx[static_cast<std::size_t>(r)]);
      if (k > 0) couple(at(i, k - 1), cz[static_cast<std::size_t>(r)]);
      if (k == nz - 1) t.emplace_back(r, r, 2.0 * cz[static_cast<std::size_t>(r)]);
    }
  Eigen::SparseMatrix<double> a(n, n);
  a.setFromTriplets(t.begin(), t.end());
  Eigen::VectorXd b = Eigen::VectorXd::Random(n), x(n);
  const bool banded = bench.range(0) == 1;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower, Eigen::AMDOrdering<int>> ldlt;
  ldlt.analyzePattern(a);
  BandedCholesky band(static_cast<std::size_t>(n), static_cast<std::size_t>(nx));
  for (auto _ : bench) {
    if (banded) {
      band.clear();
      for (int j = 0; j < n; ++j)
        for (Eigen::SparseMatrix<double>::InnerIterator it(a, j); it; ++it)
          if (it.row() >= j) band.add_lower(static_cast<std::size_t>(it.row()), static_cast<std::size_t>(j), it.value());
      band.factorize();
      for (int s = 0; s < 3; ++s) band.solve({b.data(), static_cast<std::size_t>(n)}, {x.data(), static_cast<std::size_t>(n)});
    } else {
      ldlt.factorize(a);
      for (int s = 0; s < 3; ++s) x = ldlt.solve(b);
    }
    benchmark::DoNotOptimize(x.data());
  }
  bench.counters["residual"] = (a * x - b).norm() / b.norm();
}
BENCHMARK(PressureSystem2D)->ArgNames({"banded"})->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// The band factor and one solve alone, for the pressure matrices of the paper's grids: range(0)
// cells, range(1) bandwidth (2400, 20: the 20 x 120 TFM/gas grid; 6000, 100: the 10 x 10 x 60
// CFD-DEM grid). A 5- or 7-point-like SPD matrix (coupling to the neighbours at 1 and b).
BandedCholesky band_fixture(std::size_t n, std::size_t b) {
  BandedCholesky band(n, b);
  Rng rng{5};
  for (std::size_t j = 0; j < n; ++j) band.add_lower(j, j, 1e-3);
  for (std::size_t j = 0; j < n; ++j)
    for (const std::size_t offset : {std::size_t{1}, b}) {
      if (j + offset >= n) continue;
      const double c = 1.0 + 9.0 * rng.uniform();
      band.add_lower(j, j, c);
      band.add_lower(j + offset, j + offset, c);
      band.add_lower(j + offset, j, -c);
    }
  return band;
}
void BandFactor(benchmark::State& bench) {
  const auto n = static_cast<std::size_t>(bench.range(0)), b = static_cast<std::size_t>(bench.range(1));
  const BandedCholesky matrix = band_fixture(n, b);
  BandedCholesky band = matrix;
  for (auto _ : bench) {
    bench.PauseTiming();
    band = matrix;
    bench.ResumeTiming();
    benchmark::DoNotOptimize(band.factorize());
  }
}
void BandSolve(benchmark::State& bench) {
  const auto n = static_cast<std::size_t>(bench.range(0)), b = static_cast<std::size_t>(bench.range(1));
  const bool single = bench.range(2) == 1;  // the single-precision copy (lagged_banded's preconditioner)
  BandedCholesky band = band_fixture(n, b);
  band.keep_single_precision_copy(single);
  band.factorize();
  std::vector<double> rhs(n, 1.0), x(n);
  for (auto _ : bench) {
    if (single)
      band.solve_single(rhs, x);
    else
      band.solve(rhs, x);
    benchmark::DoNotOptimize(x.data());
  }
}
BENCHMARK(BandFactor)->ArgNames({"n", "b"})->Args({2400, 20})->Args({6000, 100})->Unit(benchmark::kMicrosecond);
BENCHMARK(BandSolve)->ArgNames({"n", "b", "single"})->Args({2400, 20, 0})->Args({6000, 100, 0})->Args({6000, 100, 1})->Unit(benchmark::kMicrosecond);

// The DPM paper case's 10 x 10 x 60 grid with its gas settings (dt 1e-4 s, tolerances 1e-6, 1e-10);
// range(1) the outer iterations (1: the paper case's non-iterative step, not required to converge).
void Step3DDpm(benchmark::State& s) {
  run(s, Grid::box(bed_2d, 10, 10, 60), static_cast<PressureSolver>(s.range(0)), static_cast<int>(s.range(1)), true);
}

// GasSolverSettings::threads = range(0) (default solver): wall time and the CPU time of all threads.
void Step2DThreads(benchmark::State& s) {
  run(s, Grid::planar(bed_2d, 20, 120), PressureSolver::automatic, 20, false, static_cast<int>(s.range(0)));
}
void Step3DDpmThreads(benchmark::State& s) {
  run(s, Grid::box(bed_2d, 10, 10, 60), PressureSolver::automatic, 20, true, static_cast<int>(s.range(0)));
}
BENCHMARK(Step2DThreads)->ArgNames({"threads"})->Arg(1)->Arg(2)->UseRealTime()->MeasureProcessCPUTime()->Unit(benchmark::kMillisecond);
BENCHMARK(Step3DDpmThreads)->ArgNames({"threads"})->Arg(1)->Arg(2)->UseRealTime()->MeasureProcessCPUTime()->Unit(benchmark::kMillisecond);

// 3D beds of growing size at the 10 x 10 x 60 grid's cell size (2.5 mm), the bed and its void
// scaled with the domain's height, with the CFD-DEM paper case's gas settings and converged outer
// iterations (up to 20): cost per cell against cell count for each pressure solver. range: nx, ny,
// nz, PressureSolver. Two warm-up steps only and a fixed count of measured steps, so that the
// large grids (a step of seconds) stay affordable: bench/results/fluid.md, 2026-12-22 (issue 21).
void Step3DScaling(benchmark::State& s) {
  const int nx = static_cast<int>(s.range(0)), ny = static_cast<int>(s.range(1)), nz = static_cast<int>(s.range(2));
  const double h = 0.0025;
  run(s, Grid::box({{0, 0, 0}, {nx * h, ny * h, nz * h}}, nx, ny, nz), static_cast<PressureSolver>(s.range(3)), 20, true, 1, 2);
}
void scaling_grids(benchmark::internal::Benchmark* b) {
  b->ArgNames({"nx", "ny", "nz", "solver"});
  // 1 cg_ichol, 3 ldlt, 4 lagged_ldlt, 5 banded, 7 pfmg, 8 smg; the direct factors only where their fill fits
  for (const int solver : {7, 8, 1, 3, 4, 5}) b->Args({10, 10, 60, solver});
  for (const int solver : {7, 8, 1, 3, 4}) b->Args({20, 20, 60, solver});
  for (const int solver : {7, 8, 1, 4}) b->Args({40, 40, 120, solver});
  for (const int solver : {7, 1}) b->Args({60, 60, 120, solver});
  for (const int solver : {7, 1}) b->Args({100, 100, 120, solver});
}
BENCHMARK(Step3DScaling)->Apply(scaling_grids)->Iterations(5)->Unit(benchmark::kMillisecond);

// The same for 2D beds (x-z, depth 2.5 mm) from the paper's 20 x 120 grid up: range nx, nz, PressureSolver.
void Step2DScaling(benchmark::State& s) {
  const int nx = static_cast<int>(s.range(0)), nz = static_cast<int>(s.range(1));
  const double h = 0.0025;
  run(s, Grid::planar({{0, 0, 0}, {nx * h, h, nz * h}}, nx, nz), static_cast<PressureSolver>(s.range(2)), 20, true, 1, 2);
}
void scaling_grids_2d(benchmark::internal::Benchmark* b) {
  b->ArgNames({"nx", "nz", "solver"});
  for (const auto& [nx, nz] : {std::pair{20, 120}, std::pair{40, 240}, std::pair{80, 480}, std::pair{160, 960}})
    for (const int solver : {7, 1, 3, 5}) b->Args({nx, nz, solver});
}
BENCHMARK(Step2DScaling)->Apply(scaling_grids_2d)->Iterations(5)->Unit(benchmark::kMillisecond);

// range(0): PressureSolver (0 auto, 1 cg_ichol, 2 bicgstab_ilut, 3 ldlt, 4 lagged_ldlt, 5 banded, 6 lagged_banded, 7 pfmg, 8 smg); range(1): max outer iterations.
BENCHMARK(Step2D)->ArgNames({"solver", "outer"})->Args({0, 20})->Args({0, 1})->Args({6, 20})->Args({6, 1})->Args({5, 20})->Args({5, 1})->Args({3, 20})->Args({3, 1})->Args({4, 20})->Args({4, 1})->Args({1, 20})->Args({2, 20})->Unit(benchmark::kMillisecond);
BENCHMARK(Step3DDpm)->ArgNames({"solver", "outer"})->Args({0, 20})->Args({4, 20})->Args({5, 20})->Args({6, 20})->Args({6, 1})->Args({5, 1})->Unit(benchmark::kMillisecond);
BENCHMARK(Step3D)->ArgNames({"solver", "outer"})->Args({0, 20})->Args({0, 1})->Args({6, 20})->Args({6, 1})->Args({5, 20})->Args({1, 20})->Args({1, 1})->Args({3, 20})->Args({4, 20})->Args({4, 1})->Args({2, 20})->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace bedmix::fluid
