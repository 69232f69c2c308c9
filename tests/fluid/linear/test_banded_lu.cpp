// BandedLU: the LU solve inside the band reproduces a known solution of diagonally dominant
// banded systems (symmetric and not), at the edges of the band and for bandwidth 0 and n - 1, and
// for each split of the blocked substitutions.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/rng.hpp"
#include "fluid/linear/banded_lu.hpp"

namespace bedmix::fluid::linear {
namespace {

// Residual max |A x - r| / max |r| after solving a random system of size n, half-bandwidth b.
double relative_error(std::size_t n, std::size_t b, bool symmetric, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<double> dense(n * n, 0.0);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j) {
      const std::size_t d = i > j ? i - j : j - i;
      if (d == 0 || d > b) continue;
      if (symmetric && j < i) dense[i * n + j] = dense[j * n + i];
      else dense[i * n + j] = -rng.uniform(0.0, 1.0);
    }
  for (std::size_t i = 0; i < n; ++i) {
    double off = 0.0;
    for (std::size_t j = 0; j < n; ++j) off += std::abs(dense[i * n + j]);
    dense[i * n + i] = off + rng.uniform(0.01, 1.0);
  }
  BandedLU m(n, b);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j)
      if (dense[i * n + j] != 0.0) m.add(i, j, dense[i * n + j]);
  std::vector<double> exact(n), r(n, 0.0), x(n);
  for (auto& v : exact) v = rng.uniform(-1.0, 1.0);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j) r[i] += dense[i * n + j] * exact[j];
  EXPECT_TRUE(m.factorize());
  m.solve(r, x);
  double worst = 0.0;
  for (std::size_t i = 0; i < n; ++i) worst = std::max(worst, std::abs(x[i] - exact[i]));
  return worst;
}

TEST(BandedLU, SolvesDiagonallyDominantSystemsToRoundOff) {
  EXPECT_LT(relative_error(60, 7, true, 1), 1e-13);
  EXPECT_LT(relative_error(60, 7, false, 2), 1e-13);
  EXPECT_LT(relative_error(25, 0, false, 3), 1e-14);
  EXPECT_LT(relative_error(25, 24, false, 4), 1e-13);
  EXPECT_LT(relative_error(1, 0, true, 5), 1e-15);
  EXPECT_LT(relative_error(30, 0, true, 6), 1e-14);
  EXPECT_LT(relative_error(30, 29, true, 7), 1e-13);
  EXPECT_LT(relative_error(200, 20, true, 8), 1e-13);
}

// The solve splits each row's dot product into 8-wide blocks, a scalar tail and the four latest
// unknowns (plain substitutions below b = 4): every split, and the paper grid's 20 x 120.
TEST(BandedLU, SolvesAtEveryBandwidthOfTheBlockedSubstitutions) {
  for (std::size_t b : {1, 2, 3, 4, 5, 11, 12, 13, 19, 20, 21, 28, 29, 40})
    EXPECT_LT(relative_error(97, b, false, 100 + b), 1e-13) << "half-bandwidth " << b;
  EXPECT_LT(relative_error(2400, 20, false, 9), 1e-13);
}

TEST(BandedLU, SolveInPlaceAndZeroPivot) {
  BandedLU m(3, 1);
  m.add(0, 0, 2.0);
  m.add(0, 1, -1.0);
  m.add(1, 0, -1.0);
  m.add(1, 1, 2.0);
  m.add(1, 2, -1.0);
  m.add(2, 1, -1.0);
  m.add(2, 2, 2.0);
  ASSERT_TRUE(m.factorize());
  std::vector<double> x{1.0, 0.0, 1.0};  // A (1, 1, 1) = (1, 0, 1)
  m.solve(x, x);
  for (double v : x) EXPECT_NEAR(v, 1.0, 1e-15);
  BandedLU singular(2, 1);
  singular.add(1, 1, 1.0);
  EXPECT_FALSE(singular.factorize());
}

}  // namespace
}  // namespace bedmix::fluid::linear
