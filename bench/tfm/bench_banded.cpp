// The two-fluid solver's direct solvers on the paper's 20 x 120 grid: the banded LU of the
// granular-temperature matrix (fluid::linear::BandedLU, half-bandwidth nx = 20) and, for comparison, the
// band Cholesky of the pressure matrix (fluid::linear::BandedCholesky), each with a five-point matrix of
// the solver's shape (strictly diagonally dominant; symmetric for the Cholesky). Times
// factorisation and solve separately.
#include <benchmark/benchmark.h>

#include <cstddef>
#include <vector>

#include "fluid/linear/banded_cholesky.hpp"
#include "fluid/linear/banded_lu.hpp"

namespace {

using namespace bedmix;

constexpr std::size_t nx = 20, nz = 120, n = nx * nz;

// Off-diagonal coupling of cells p and q (symmetric, varying from cell to cell).
double coupling(std::size_t p, std::size_t q) { return 1.0 + 0.3 * static_cast<double>((p * 7 + q * 13) % 11) / 11.0; }

void assemble(fluid::linear::BandedLU& a) {
  a.clear();
  for (std::size_t p = 0; p < n; ++p) {
    double diag = 0.05 + 0.01 * static_cast<double>(p % 7);
    const std::size_t i = p % nx;
    for (std::size_t q : {i > 0 ? p - 1 : n, i + 1 < nx ? p + 1 : n, p >= nx ? p - nx : n, p + nx < n ? p + nx : n}) {
      if (q == n) continue;
      const double c = coupling(p, q) * (q > p ? 1.1 : 0.9);  // non-symmetric, as upwind convection makes it
      a.add(p, q, -c);
      diag += c;
    }
    a.add(p, p, diag);
  }
}

void assemble(fluid::linear::BandedCholesky& a) {
  a.clear();
  for (std::size_t p = 0; p < n; ++p) {
    double diag = 0.05;
    const std::size_t i = p % nx;
    for (std::size_t q : {i > 0 ? p - 1 : n, i + 1 < nx ? p + 1 : n, p >= nx ? p - nx : n, p + nx < n ? p + nx : n}) {
      if (q == n) continue;
      diag += coupling(std::min(p, q), std::max(p, q));
      if (q < p) a.add_lower(p, q, -coupling(q, p));
    }
    a.add_lower(p, p, diag);
  }
}

template <class Matrix>
void factorize(benchmark::State& state) {
  Matrix a(n, nx);
  for (auto _ : state) {
    state.PauseTiming();
    assemble(a);
    state.ResumeTiming();
    benchmark::DoNotOptimize(a.factorize());
  }
}

template <class Matrix>
void solve(benchmark::State& state) {
  Matrix a(n, nx);
  assemble(a);
  a.factorize();
  std::vector<double> r(n, 1.0), x(n);
  for (auto _ : state) {
    a.solve(r, x);
    benchmark::DoNotOptimize(x.data());
  }
}

void BM_BandedLuClear(benchmark::State& state) {
  fluid::linear::BandedLU a(n, nx);
  for (auto _ : state) {
    a.clear();
    benchmark::ClobberMemory();
  }
}

BENCHMARK_TEMPLATE(factorize, fluid::linear::BandedLU)->Name("BM_BandedLuFactorize")->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(solve, fluid::linear::BandedLU)->Name("BM_BandedLuSolve")->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_BandedLuClear)->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(factorize, fluid::linear::BandedCholesky)->Name("BM_BandedCholeskyFactorize")->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(solve, fluid::linear::BandedCholesky)->Name("BM_BandedCholeskySolve")->Unit(benchmark::kMicrosecond);

}  // namespace
