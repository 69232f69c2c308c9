// Mixing-time fits (eqs 25-27): exact recovery on noise-free curves, the refusals (no t95
// without a reason), the F distribution against tabulated values, bad input.
#include <algorithm>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "core/error.hpp"
#include "mixing/fit.hpp"

using namespace bedmix;
using namespace bedmix::mixing;

namespace {
struct CurveData {
  std::vector<double> t, m;
};
template <class F>
CurveData sample(double t0, double t1, int n, F f) {
  CurveData c;
  for (int i = 0; i < n; ++i) {
    const double t = t0 + (t1 - t0) * i / (n - 1);
    c.t.push_back(t);
    c.m.push_back(f(t - t0));
  }
  return c;
}
}  // namespace

TEST(Fit, NoiseFreeExponentialIsRecoveredExactly) {
  const auto c = sample(0, 3, 31, [](double t) { return 1 - 0.8 * std::exp(-2.0 * t); });
  const MixingTime r = fit_mixing_time(c.t, c.m, FitModel::exponential);
  EXPECT_NEAR(r.A, 0.8, 1e-8);
  EXPECT_NEAR(r.lambda, 2.0, 1e-8);
  ASSERT_TRUE(r.t95);
  EXPECT_NEAR(*r.t95, std::log(0.8 / 0.05) / 2.0, 1e-8);  // eq 26
  EXPECT_TRUE(r.note.empty()) << r.note;
  ASSERT_TRUE(r.t_first_95);
  EXPECT_NEAR(*r.t_first_95, std::log(16.0) / 2.0, 0.01);  // linear interpolation between samples
}

TEST(Fit, NoiseFreeOscillationIsRecoveredAndTimesCountFromTheFirstPoint) {
  const double w = 2 * std::numbers::pi * 1.3;
  const auto c = sample(5.0, 9.0, 81, [&](double t) { return 1 - 1.0 * std::exp(-1.1 * t) * std::cos(w * t); });
  for (FitModel model : {FitModel::oscillating, FitModel::automatic}) {
    const MixingTime r = fit_mixing_time(c.t, c.m, model);
    EXPECT_EQ(r.model, FitModel::oscillating);
    EXPECT_NEAR(r.A, 1.0, 1e-6);
    EXPECT_NEAR(r.lambda, 1.1, 1e-6);
    EXPECT_NEAR(r.omega, w, 1e-6);
    ASSERT_TRUE(r.t95);
    EXPECT_NEAR(*r.t95, std::log(1.0 / 0.05) / 1.1, 1e-5);  // from the envelope, since t = 5 s
  }
}

TEST(Fit, NoT95ForACurveLevellingAt08) {
  std::uint64_t state = 1;
  const auto noise = [&] {  // small deterministic pseudo-noise
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return (static_cast<double>(state >> 11) * 0x1.0p-53 - 0.5) * 0.02;
  };
  const auto c = sample(0, 3, 61, [&](double t) { return 0.8 * (1 - std::exp(-3.0 * t)) + noise(); });
  for (FitModel model : {FitModel::exponential, FitModel::automatic}) {
    const MixingTime r = fit_mixing_time(c.t, c.m, model);
    EXPECT_FALSE(r.t95);
    EXPECT_FALSE(r.t95_stderr);
    ASSERT_TRUE(r.free_asymptote);
    EXPECT_NEAR(*r.free_asymptote, 0.8, 0.02);
    EXPECT_NE(r.note.find("levels off"), std::string::npos) << r.note;
    EXPECT_FALSE(r.t_first_95);
  }
}

TEST(Fit, ACurveCutOffWhileStillRisingIsReportedAsTooShortNotAsLevellingOff) {
  // Flat, then climbing until the data end (a run stopped long before its mixing time): the
  // free-asymptote fit puts its plateau near the early values, but the curve has not levelled off.
  std::uint64_t state = 1;
  const auto noise = [&] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return (static_cast<double>(state >> 11) * 0x1.0p-53 - 0.5) * 0.004;
  };
  const auto c = sample(0, 0.5, 51, [&](double t) { return 0.015 + 0.3 * std::max(0.0, t - 0.25) + noise(); });
  const MixingTime r = fit_mixing_time(c.t, c.m, FitModel::automatic);
  EXPECT_FALSE(r.t95);
  // (with the exponential model, which automatic keeps for a curve without an overshoot, the
  // refusal is the far extrapolation; with the oscillating one, the still-rising check)
  EXPECT_TRUE(r.note.find("still rising") != std::string::npos || r.note.find("far beyond the data") != std::string::npos)
      << r.note;
  EXPECT_EQ(r.note.find("levels off"), std::string::npos) << r.note;
  const MixingTime osc = fit_mixing_time(c.t, c.m, FitModel::oscillating);
  EXPECT_FALSE(osc.t95);
  EXPECT_NE(osc.note.find("still rising"), std::string::npos) << osc.note;
  EXPECT_EQ(osc.note.find("levels off"), std::string::npos) << osc.note;
}

TEST(Fit, ASlowStartIsNotAnOscillation) {
  // A curve with a slow start and no overshoot, M = 1 - exp(-(t/1.2)^2), to 0.94 at 2 s (the shape
  // of a bed's mixing curves: quiet, then mixing). The oscillating model fits the slow start with a
  // quarter of a cosine, significantly better by the F-test, but the data never pass its first
  // overshoot: automatic keeps the exponential model and gives its t95.
  const auto c = sample(0, 2, 201, [](double t) { return 1 - std::exp(-(t / 1.2) * (t / 1.2)); });
  const MixingTime osc = fit_mixing_time(c.t, c.m, FitModel::oscillating);
  EXPECT_LT(std::abs(osc.omega) * 2.0, std::numbers::pi) << "the data reach the oscillating fit's first overshoot";
  const MixingTime r = fit_mixing_time(c.t, c.m, FitModel::automatic);
  EXPECT_EQ(r.model, FitModel::exponential);
  ASSERT_TRUE(r.oscillation_p_value);
  EXPECT_LT(*r.oscillation_p_value, 0.01) << "the F-test alone would keep the oscillating model";
  ASSERT_TRUE(r.t95) << r.note;
  const MixingTime e = fit_mixing_time(c.t, c.m, FitModel::exponential);
  ASSERT_TRUE(e.t95);
  EXPECT_DOUBLE_EQ(*r.t95, *e.t95);
}

TEST(Fit, AMixedCurveIsNotRefusedByItsFreeAsymptote) {
  // Mixed by 2 s (the last quarter above 0.95): whatever the free-asymptote fit of the slow-start
  // shape says, the curve approaches 1 and has a t95 (here the exponential fit's).
  const auto c = sample(0, 3, 151, [](double t) { return 1 - std::exp(-(t / 0.9) * (t / 0.9)); });
  for (FitModel model : {FitModel::exponential, FitModel::oscillating, FitModel::automatic}) {
    const MixingTime r = fit_mixing_time(c.t, c.m, model);
    EXPECT_TRUE(r.t95) << r.note;
    EXPECT_EQ(r.note.find("levels off"), std::string::npos) << r.note;
    EXPECT_EQ(r.note.find("still rising"), std::string::npos) << r.note;
  }
}

TEST(Fit, NoT95ForAGrowingDeviationTooFewPointsOrFarExtrapolation) {
  const auto away = sample(0, 2, 21, [](double t) { return 1 - 0.5 * std::exp(0.3 * t); });
  MixingTime r = fit_mixing_time(away.t, away.m, FitModel::exponential);
  EXPECT_FALSE(r.t95);
  EXPECT_NE(r.note.find("no t95"), std::string::npos) << r.note;

  const std::vector<double> t3{0, 1, 2}, m3{0, 0.5, 0.8};
  r = fit_mixing_time(t3, m3, FitModel::exponential);
  EXPECT_FALSE(r.t95);
  EXPECT_NE(r.note.find("too few points"), std::string::npos);

  const auto slow = sample(0, 1, 21, [](double t) { return 1 - 0.9 * std::exp(-0.2 * t); });
  r = fit_mixing_time(slow.t, slow.m, FitModel::exponential);
  EXPECT_FALSE(r.t95);
  EXPECT_NE(r.note.find("far beyond the data"), std::string::npos) << r.note;
}

TEST(Fit, FDistributionMatchesTables) {
  // Upper 5% and 1% points of F (e.g. NIST/SEMATECH e-Handbook, section 1.3.6.7.3).
  EXPECT_NEAR(f_distribution_upper_tail(4.965, 1, 10), 0.05, 2e-4);
  EXPECT_NEAR(f_distribution_upper_tail(10.044, 1, 10), 0.01, 1e-4);
  EXPECT_NEAR(f_distribution_upper_tail(4.103, 2, 10), 0.05, 2e-4);
  EXPECT_NEAR(f_distribution_upper_tail(2.711, 5, 20), 0.05, 2e-4);
  EXPECT_NEAR(f_distribution_upper_tail(6.851, 1, 120), 0.01, 1e-4);
  EXPECT_DOUBLE_EQ(f_distribution_upper_tail(0.0, 1, 10), 1.0);
}

TEST(Fit, BadInputIsAnError) {
  const std::vector<double> t{0, 1, 2, 3, 4}, m{0, 0.5, 0.7, 0.9};
  EXPECT_THROW(fit_mixing_time(t, m, FitModel::exponential), Error);
  const std::vector<double> t2{0, 1, 1, 3}, m2{0, 0.5, 0.7, 0.9};
  EXPECT_THROW(fit_mixing_time(t2, m2, FitModel::exponential), Error);
  const std::vector<double> t3{0, 1, 2, 3}, m3{0, NAN, 0.7, 0.9};
  EXPECT_THROW(fit_mixing_time(t3, m3, FitModel::exponential), Error);
}
