// BandedCholesky: the band factor against a textbook dense Cholesky, its single-precision copy,
// and a matrix that is not positive definite.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/rng.hpp"
#include "fluid/linear/banded_cholesky.hpp"

namespace bedmix::fluid::linear {
namespace {

// Textbook dense Cholesky (Golub & Van Loan algorithm 4.2.1) as the reference.
std::vector<std::vector<double>> dense_cholesky(std::vector<std::vector<double>> a) {
  const std::size_t n = a.size();
  for (std::size_t j = 0; j < n; ++j) {
    for (std::size_t k = 0; k < j; ++k) a[j][j] -= a[j][k] * a[j][k];
    a[j][j] = std::sqrt(a[j][j]);
    for (std::size_t i = j + 1; i < n; ++i) {
      for (std::size_t k = 0; k < j; ++k) a[i][j] -= a[i][k] * a[j][k];
      a[i][j] /= a[j][j];
    }
  }
  return a;
}

TEST(BandedCholesky, FactorAndSolveMatchADenseCholesky) {
  // n from 61 to 64 and n < 4: every tail of the four-column blocks; bandwidth 100 as in 3D
  for (const auto& [n, bandwidth] : std::vector<std::pair<std::size_t, std::size_t>>{
           {61, 1}, {61, 7}, {61, 20}, {62, 20}, {63, 20}, {64, 20}, {62, 3}, {3, 2}, {2, 1}, {250, 100}, {251, 100}}) {
    Rng rng(17);
    std::vector<std::vector<double>> dense(n, std::vector<double>(n, 0.0));
    BandedCholesky band(n, bandwidth);
    for (std::size_t j = 0; j < n; ++j)
      for (std::size_t i = j; i < std::min(n, j + bandwidth + 1); ++i) {
        // Diagonally dominant, so positive definite.
        const double v = i == j ? 2.0 * static_cast<double>(bandwidth) + 1.0 : rng.uniform(-1.0, 1.0);
        band.add_lower(i, j, v);
        dense[i][j] = dense[j][i] = v;
      }
    ASSERT_TRUE(band.factorize());
    const auto l = dense_cholesky(dense);
    for (std::size_t j = 0; j < n; ++j)
      for (std::size_t i = j; i < std::min(n, j + bandwidth + 1); ++i) EXPECT_NEAR(band.lower(i, j), l[i][j], 1e-12);
    std::vector<double> b(n), x(n);
    for (double& v : b) v = rng.uniform(-1.0, 1.0);
    band.solve(b, x);
    double residual = 0.0, norm = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      double r = -b[i];
      for (std::size_t j = 0; j < n; ++j) r += dense[i][j] * x[j];
      residual += r * r;
      norm += b[i] * b[i];
    }
    EXPECT_LT(std::sqrt(residual / norm), 1e-14) << "n " << n << ", bandwidth " << bandwidth;
  }
}

// The single-precision copy solves to float accuracy, is refreshed by every factorisation, and
// leaves the double solve as it was.
TEST(BandedCholesky, SinglePrecisionCopySolvesToFloatAccuracy) {
  const std::size_t n = 203, bandwidth = 20;
  Rng rng(23);
  const auto fill = [&](BandedCholesky& band, double diagonal) {
    band.clear();
    for (std::size_t j = 0; j < n; ++j)
      for (std::size_t i = j; i < std::min(n, j + bandwidth + 1); ++i)
        band.add_lower(i, j, i == j ? diagonal : rng.uniform(-1.0, 1.0));
  };
  BandedCholesky band(n, bandwidth), plain(n, bandwidth);
  band.keep_single_precision_copy(true);
  ASSERT_TRUE(band.has_single_precision_copy());
  std::vector<double> b(n), x(n), x_single(n), x_plain(n);
  for (const double diagonal : {45.0, 80.0}) {  // a second matrix: the copy must follow it
    Rng again = rng;
    fill(band, diagonal);
    rng = again;
    fill(plain, diagonal);
    ASSERT_TRUE(band.factorize());
    ASSERT_TRUE(plain.factorize());
    for (double& v : b) v = rng.uniform(-1.0, 1.0);
    band.solve(b, x);
    plain.solve(b, x_plain);
    band.solve_single(b, x_single);
    double difference = 0.0, norm = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      EXPECT_EQ(x[i], x_plain[i]);
      difference = std::max(difference, std::abs(x_single[i] - x[i]));
      norm = std::max(norm, std::abs(x[i]));
    }
    EXPECT_LT(difference / norm, 1e-6) << "diagonal " << diagonal;
    EXPECT_GT(difference / norm, 1e-12) << "the copy is in single precision";
  }
}

TEST(BandedCholesky, RefusesAMatrixThatIsNotPositiveDefinite) {
  BandedCholesky band(3, 1);
  band.add_lower(0, 0, 1.0);
  band.add_lower(1, 0, 2.0);  // 1 - 2^2 < 0 at the second pivot
  band.add_lower(1, 1, 1.0);
  band.add_lower(2, 2, 1.0);
  EXPECT_FALSE(band.factorize());
  EXPECT_FALSE(band.factorized());
}

}  // namespace
}  // namespace bedmix::fluid::linear
