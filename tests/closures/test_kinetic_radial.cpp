// Radial distribution functions: dilute limit, divergence at packing, the hard-sphere virial series,
// a value at a stated point, and the analytic slopes.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "closures/radial_distribution.hpp"
#include "core/error.hpp"

namespace bedmix::closures {
namespace {

constexpr double max_packing = 0.64;

// Hard-sphere virial coefficients B_n / V^(n-1) (V the sphere volume): B4 exact (van Laar,
// Boltzmann) 18.3647684; B5 = 0.110252 B2^4 = 28.2245 (Clisby & McCoy, J. Stat. Phys. 122 (2006) 15,
// Table 1). With the contact theorem Z = 1 + 4 eta g0 the Taylor series of g0 is
// 1 + (10/4) eta + (B4/4) eta^2 + (B5/4) eta^3 + ...
constexpr double virial_g0_c1 = 10.0 / 4.0;
constexpr double virial_g0_c2 = 18.3647684 / 4.0;          // 4.59119
constexpr double virial_g0_c3 = 0.110252 * 256.0 / 4.0;    // 7.05613

// Taylor coefficients of g0 at 0 by Richardson-extrapolated difference quotients.
double taylor_c1(RadialDistributionFn g0, double h) {
  auto q = [&](double x) { return (g0(x, max_packing) - 1.0) / x; };
  return 2.0 * q(h / 2) - q(h);
}
double taylor_c2(RadialDistributionFn g0, double c1, double h) {
  auto q = [&](double x) { return (g0(x, max_packing) - 1.0 - c1 * x) / (x * x); };
  return 2.0 * q(h / 2) - q(h);
}
double taylor_c3(RadialDistributionFn g0, double c1, double c2, double h) {
  auto q = [&](double x) { return (g0(x, max_packing) - 1.0 - c1 * x - c2 * x * x) / (x * x * x); };
  return 2.0 * q(h / 2) - q(h);
}

TEST(RadialDistribution, DiluteLimitIsOne) {
  for (const auto& entry : radial_distributions) {
    EXPECT_DOUBLE_EQ(entry.value(0.0, max_packing), 1.0) << entry.name;
    EXPECT_NEAR(entry.value(1e-9, max_packing), 1.0, 2e-3) << entry.name;  // SJ goes as (a/amax)^(1/3)
  }
}

TEST(RadialDistribution, NegativeFractionIsTreatedAsZero) {
  for (const auto& entry : radial_distributions) EXPECT_DOUBLE_EQ(entry.value(-0.01, max_packing), 1.0) << entry.name;
}

TEST(RadialDistribution, DivergesAtPackingAndStaysFiniteBeyond) {
  for (auto [g0, packing] : {std::pair{&ma_ahmadi_g0, ma_ahmadi_packing}, std::pair{&sinclair_jackson_g0, max_packing}}) {
    double previous = 0.0;
    for (double gap : {1e-1, 1e-2, 1e-3, 1e-4, 1e-5}) {
      const double value = g0(packing * (1.0 - gap), max_packing);
      EXPECT_GT(value, previous);
      previous = value;
    }
    EXPECT_GT(previous, 1e3);
    const double beyond = g0(packing * 1.2, max_packing);
    EXPECT_TRUE(std::isfinite(beyond));
    EXPECT_GE(beyond, previous);
  }
  // Carnahan-Starling is singular only at a = 1; it is evaluated at most at the maximum packing.
  EXPECT_DOUBLE_EQ(carnahan_starling_g0(0.9, max_packing), carnahan_starling_g0(max_packing, max_packing));
}

TEST(RadialDistribution, MaAhmadiReproducesTheHardSphereVirialSeries) {
  const double h = 2e-3;
  const double c1 = taylor_c1(&ma_ahmadi_g0, 2e-4);
  const double c2 = taylor_c2(&ma_ahmadi_g0, 2.5, h);
  const double c3 = taylor_c3(&ma_ahmadi_g0, 2.5, 4.5904, 0.02);
  EXPECT_NEAR(c1, virial_g0_c1, 1e-6);
  // The literature constant 4.5904 is B4/4 = 4.59119 to 0.02 %; MFiX's 4.5094 is 1.8 % off.
  EXPECT_NEAR(c2, virial_g0_c2, 2e-3 * virial_g0_c2);
  const double c2_mfix = taylor_c2(&ma_ahmadi_mfix_g0, 2.5, h);
  EXPECT_GT(std::abs(c2_mfix - virial_g0_c2), 1.5e-2 * virial_g0_c2);
  // The eta^3 term: 4.515439 + 0.678021 / 0.64356^3 = 7.0592 against B5/4 = 7.0561.
  EXPECT_NEAR(c3, virial_g0_c3, 2e-3 * virial_g0_c3);
}

TEST(RadialDistribution, CarnahanStarlingSeriesIsItsOwnRoundedVirials) {
  // (1 - a/2)/(1 - a)^3 = 1 + 2.5 a + 4.5 a^2 + 7 a^3 + ...
  EXPECT_NEAR(taylor_c1(&carnahan_starling_g0, 2e-4), 2.5, 1e-6);
  EXPECT_NEAR(taylor_c2(&carnahan_starling_g0, 2.5, 2e-3), 4.5, 1e-3);
  EXPECT_NEAR(taylor_c3(&carnahan_starling_g0, 2.5, 4.5, 0.02), 7.0, 1e-2);
}

TEST(RadialDistribution, ValuesAtAStatedPoint) {
  // a = 0.4: Ma-Ahmadi numerator 1 + 1 + 0.734464 + 0.288988 = 3.023452, (0.4/0.64356)^3 = 0.240109,
  // 0.759891^0.678021 = 0.830131 -> 3.642144. Carnahan-Starling 0.8 / 0.216 = 3.703704.
  // Sinclair-Jackson 1 / (1 - 0.625^(1/3)) = 1 / (1 - 0.855009) = 6.895980.
  EXPECT_NEAR(ma_ahmadi_g0(0.4, max_packing), 3.642144, 2e-6);
  EXPECT_NEAR(carnahan_starling_g0(0.4, max_packing), 0.8 / 0.216, 1e-12);
  EXPECT_NEAR(sinclair_jackson_g0(0.4, max_packing), 6.895980, 2e-6);
}

// The analytic slopes against Richardson-extrapolated central differences of the functions
// themselves (error O(h^4)), with g0 the function's own value bit for bit, zero slope where the
// function clamps, and a difference quotient for a function the slope code does not know.
double g0_of_mfix(double a, double m) { return ma_ahmadi_mfix_g0(a, m); }  // same values, unknown pointer

TEST(RadialDistribution, SlopesAreTheDerivativesOfTheFunctions) {
  const std::vector<RadialDistributionFn> functions{&ma_ahmadi_g0, &ma_ahmadi_mfix_g0, &carnahan_starling_g0, &sinclair_jackson_g0};
  for (RadialDistributionFn fn : functions)
    for (double a : {0.001, 0.05, 0.2, 0.4, 0.55, 0.6, 0.63}) {
      const auto d = [&](double h) { return (fn(a + h, max_packing) - fn(a - h, max_packing)) / (2.0 * h); };
      const double h = 1e-4 * std::min(a, max_packing - a);
      const double reference = (4.0 * d(h / 2) - d(h)) / 3.0;
      const RadialDistributionSlope s = radial_distribution_with_slope(fn, a, max_packing);
      EXPECT_EQ(s.g0, fn(a, max_packing)) << a;
      EXPECT_NEAR(s.slope, reference, 1e-7 * std::abs(reference)) << "a = " << a;
      EXPECT_GT(s.smooth_below, 0.63);
    }
  // clamped: above the singularity and below zero
  for (RadialDistributionFn fn : functions) {
    EXPECT_EQ(radial_distribution_with_slope(fn, 0.7, max_packing).slope, 0.0);
    EXPECT_EQ(radial_distribution_with_slope(fn, -0.1, max_packing).slope, 0.0);
  }
  // at a = 0 the fits' slopes are their first Taylor coefficient, 5/2 (Ma-Ahmadi, Carnahan-Starling)
  EXPECT_DOUBLE_EQ(radial_distribution_with_slope(&ma_ahmadi_g0, 0.0, max_packing).slope, 2.5);
  EXPECT_DOUBLE_EQ(radial_distribution_with_slope(&carnahan_starling_g0, 0.0, max_packing).slope, 2.5);
  // Carnahan-Starling at a = 0.4: (5/2 - a) / (1 - a)^4 = 2.1 / 0.1296
  EXPECT_NEAR(radial_distribution_with_slope(&carnahan_starling_g0, 0.4, max_packing).slope, 2.1 / 0.1296, 1e-12);
  const RadialDistributionSlope unknown = radial_distribution_with_slope(&g0_of_mfix, 0.4, max_packing);
  EXPECT_EQ(unknown.smooth_below, 0.0);
  EXPECT_NEAR(unknown.slope, radial_distribution_with_slope(&ma_ahmadi_mfix_g0, 0.4, max_packing).slope, 1e-4);
}

TEST(RadialDistribution, ChosenByName) {
  EXPECT_EQ(radial_distribution("ma_ahmadi"), &ma_ahmadi_g0);
  EXPECT_EQ(radial_distribution("sinclair_jackson"), &sinclair_jackson_g0);
  try {
    radial_distribution("carnahan_starlin", "case.toml:7");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("did you mean 'carnahan_starling'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("case.toml:7"), std::string::npos) << msg;
  }
}

}  // namespace
}  // namespace bedmix::closures
