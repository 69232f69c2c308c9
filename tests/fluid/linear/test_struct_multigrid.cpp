// hypre's structured multigrid (PFMG and SMG as CG preconditioners) against Eigen's sparse LDL^T
// on the same 5- and 7-point systems: variable couplings (a factor of 100 between cells, as
// porosity and drag make them), with an outlet (the top layer tied to p' = 0) or with no outlet
// and the level pinned in cell 0 (the gas solver's closed and periodic boxes), with and without
// periodic axes. Skipped when the build has no hypre.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "core/rng.hpp"
#include "fluid/linear/sparse_solvers.hpp"
#include "fluid/linear/struct_multigrid.hpp"

namespace bedmix::fluid::linear {
namespace {

struct System {
  int dimension = 3;
  std::array<int, 3> cells{1, 1, 1};
  std::array<bool, 3> periodic{false, false, false};
  Vector diagonal;
  std::array<std::vector<double>, 3> lower;
  SparseMatrix matrix;  // the same system for Eigen
};

// Couplings c in [0.1, 10] to the cell below on each active axis (none across a closed lower
// boundary), the diagonal their sum; `outlet`: the top layer's cells also tied to the boundary
// (2c, as an outlet face adds), else cell 0's diagonal doubled (the pinned level).
System make_system(int dimension, std::array<int, 3> cells, std::array<bool, 3> periodic, bool outlet, unsigned seed) {
  System s;
  s.dimension = dimension;
  s.cells = cells;
  s.periodic = periodic;
  const auto nx = static_cast<std::size_t>(cells[0]), ny = static_cast<std::size_t>(cells[1]),
             nz = static_cast<std::size_t>(cells[2]);
  const std::size_t n = nx * ny * nz;
  const std::array<std::size_t, 3> stride{1, nx, nx * ny};
  Rng rng(seed);
  s.diagonal.setZero(static_cast<Eigen::Index>(n));
  std::vector<Eigen::Triplet<double>> triplets;
  for (int a = 0; a < 3; ++a) {
    const auto sa = static_cast<std::size_t>(a);
    const bool active = dimension == 3 || a != 1;
    s.lower[sa].assign(active ? n : 0, 0.0);
    if (!active) continue;
    for (std::size_t k = 0; k < nz; ++k)
      for (std::size_t j = 0; j < ny; ++j)
        for (std::size_t i = 0; i < nx; ++i) {
          const std::array<std::size_t, 3> at{i, j, k};
          const std::size_t r = i + nx * (j + ny * k);
          const auto count = static_cast<std::size_t>(cells[sa]);
          if (count == 1 || (at[sa] == 0 && !periodic[sa])) continue;
          const std::size_t below = at[sa] > 0 ? r - stride[sa] : r + (count - 1) * stride[sa];
          const double c = 0.1 * std::pow(100.0, rng.uniform());
          s.lower[sa][r] = c;
          s.diagonal[static_cast<Eigen::Index>(r)] += c;
          s.diagonal[static_cast<Eigen::Index>(below)] += c;
          triplets.emplace_back(r, below, -c);
          triplets.emplace_back(below, r, -c);
        }
  }
  if (outlet) {
    for (std::size_t j = 0; j < ny; ++j)
      for (std::size_t i = 0; i < nx; ++i) s.diagonal[static_cast<Eigen::Index>(i + nx * (j + ny * (nz - 1)))] += 2.0 * (1.0 + rng.uniform());
  } else {
    s.diagonal[0] *= 2.0;
  }
  for (std::size_t r = 0; r < n; ++r) triplets.emplace_back(r, r, s.diagonal[static_cast<Eigen::Index>(r)]);
  s.matrix.resize(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
  s.matrix.setFromTriplets(triplets.begin(), triplets.end());
  return s;
}

void expect_same_solution(const System& s, StructMultigrid::Cycle cycle, double tolerance) {
  const auto n = s.matrix.rows();
  Rng rng(11);
  Vector b(n);
  for (Eigen::Index r = 0; r < n; ++r) b[r] = rng.uniform(-1.0, 1.0);
  SparseLdlt ldlt;
  ASSERT_TRUE(ldlt.factorize(s.matrix));
  Vector exact;
  ldlt.solve(b, exact);
  StructMultigrid multigrid(s.dimension, s.cells, s.periodic, cycle, tolerance, 500);
  multigrid.set_matrix(s.diagonal, s.lower);
  Vector x;
  for (int repeat = 0; repeat < 2; ++repeat) {  // a second solve with the same set-up
    const SolveReport report = multigrid.solve(b, x);
    const double residual = (s.matrix * x - b).norm() / b.norm();
    const double difference = (x - exact).norm() / exact.norm();
    std::printf("%s %dD %d x %d x %d periodic %d%d%d: %d iterations, reported residual %.2e, true %.2e, |x - x_ldlt| / |x_ldlt| %.2e\n",
                cycle == StructMultigrid::Cycle::pfmg ? "pfmg" : "smg", s.dimension, s.cells[0], s.cells[1], s.cells[2],
                s.periodic[0], s.periodic[1], s.periodic[2], report.iterations, report.relative_residual, residual, difference);
    EXPECT_TRUE(report.success);
    EXPECT_LE(report.relative_residual, tolerance);
    // CG's recurrence for the residual drifts from the true one by rounding only: a factor 10 of slack.
    EXPECT_LE(residual, 10.0 * tolerance);
    // |dx| / |x| <= cond(A) |r| / |b|; these matrices' condition numbers are below 1e5.
    EXPECT_LE(difference, 1e5 * 10.0 * tolerance);
  }
}

class StructMultigridTest : public ::testing::TestWithParam<StructMultigrid::Cycle> {
 protected:
  void SetUp() override {
    if (!StructMultigrid::available()) GTEST_SKIP() << "this build has no hypre (libhypre-dev): pfmg and smg are not built in";
  }
};

TEST_P(StructMultigridTest, MatchesLdltWithAnOutlet) {
  expect_same_solution(make_system(2, {20, 1, 120}, {false, false, false}, true, 1), GetParam(), 1e-10);
  expect_same_solution(make_system(3, {10, 10, 60}, {false, false, false}, true, 2), GetParam(), 1e-10);
  expect_same_solution(make_system(3, {7, 5, 13}, {false, false, false}, true, 3), GetParam(), 1e-12);
}

TEST_P(StructMultigridTest, MatchesLdltWithPeriodicAxes) {
  // Periodic axes of power-of-two length (StructMultigrid::supports), the others of any length.
  expect_same_solution(make_system(2, {32, 1, 10}, {true, false, false}, true, 4), GetParam(), 1e-10);
  expect_same_solution(make_system(3, {8, 16, 21}, {true, true, false}, true, 5), GetParam(), 1e-10);
  expect_same_solution(make_system(3, {6, 1, 12}, {false, true, false}, true, 6), GetParam(), 1e-10);  // a periodic axis of one cell
}

TEST_P(StructMultigridTest, MatchesLdltWithThePinnedLevel) {
  expect_same_solution(make_system(2, {16, 1, 24}, {false, false, false}, false, 7), GetParam(), 1e-10);
  expect_same_solution(make_system(3, {5, 4, 9}, {false, true, false}, false, 8), GetParam(), 1e-10);
  expect_same_solution(make_system(3, {8, 8, 8}, {true, true, true}, false, 9), GetParam(), 1e-10);
}

TEST_P(StructMultigridTest, ANewMatrixReplacesTheOld) {
  const System first = make_system(3, {6, 6, 18}, {false, false, false}, true, 10);
  const System second = make_system(3, {6, 6, 18}, {false, false, false}, true, 12);
  StructMultigrid multigrid(3, first.cells, first.periodic, GetParam(), 1e-10, 500);
  multigrid.set_matrix(first.diagonal, first.lower);
  multigrid.set_matrix(second.diagonal, second.lower);
  const Vector b = Vector::Ones(second.matrix.rows());
  Vector x;
  EXPECT_TRUE(multigrid.solve(b, x).success);
  EXPECT_LE((second.matrix * x - b).norm() / b.norm(), 1e-9);
}

TEST_P(StructMultigridTest, TooFewIterationsIsAFailure) {
  const System s = make_system(3, {10, 10, 60}, {false, false, false}, true, 13);
  StructMultigrid multigrid(3, s.cells, s.periodic, GetParam(), 1e-14, 1);
  multigrid.set_matrix(s.diagonal, s.lower);
  Vector x;
  const SolveReport report = multigrid.solve(Vector::Ones(s.matrix.rows()), x);
  EXPECT_FALSE(report.success);
  EXPECT_EQ(report.iterations, 1);
}

INSTANTIATE_TEST_SUITE_P(Cycles, StructMultigridTest, ::testing::Values(StructMultigrid::Cycle::pfmg, StructMultigrid::Cycle::smg),
                         [](const auto& test) { return test.param == StructMultigrid::Cycle::pfmg ? "pfmg" : "smg"; });

// Periodic axes of 30 (2D, 30 x 10) and 5 cells (3D, 4 x 5 x 8, pinned) made CG with PFMG or SMG
// break down after 1-71 iterations at relative residuals of 0.26-1.8 (hypre 2.26): such grids are
// refused, and the gas solver uses cg_ichol there.
TEST(StructMultigrid, PeriodicAxesMustHavePowerOfTwoCounts) {
  EXPECT_TRUE(StructMultigrid::supports({20, 1, 120}, {false, false, false}));
  EXPECT_TRUE(StructMultigrid::supports({7, 5, 13}, {false, false, false}));
  EXPECT_TRUE(StructMultigrid::supports({32, 1, 10}, {true, false, false}));
  EXPECT_FALSE(StructMultigrid::supports({6, 1, 12}, {true, true, false}));
  EXPECT_TRUE(StructMultigrid::supports({8, 1, 12}, {true, true, false}));  // one cell: no coupling, not periodic
  EXPECT_FALSE(StructMultigrid::supports({30, 1, 10}, {true, false, false}));
  EXPECT_FALSE(StructMultigrid::supports({4, 5, 8}, {false, true, false}));
}

TEST(StructMultigrid, WithoutHypreTheConstructorSaysWhatToDo) {
  if (StructMultigrid::available()) GTEST_SKIP() << "this build has hypre";
  try {
    StructMultigrid multigrid(2, {4, 1, 4}, {false, false, false}, StructMultigrid::Cycle::pfmg, 1e-10, 100);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("hypre"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace bedmix::fluid::linear
