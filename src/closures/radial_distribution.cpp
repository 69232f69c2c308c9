#include "closures/radial_distribution.hpp"

#include <algorithm>
#include <cmath>

namespace bedmix::closures {
namespace {

RadialDistributionSlope ma_ahmadi_with_slope(double a, double second_coefficient) {
  const double hi = radial_distribution_cap * ma_ahmadi_packing;
  const bool clamped = !(a >= 0.0 && a < hi);
  a = std::clamp(a, 0.0, hi);
  const double numerator = 1.0 + 2.5 * a + second_coefficient * a * a + 4.515439 * a * a * a;
  const double r = a / ma_ahmadi_packing;
  // (1 - r^3)^0.678021 as exp(0.678021 ln(1 - r^3)): within an ulp of pow (1 - r^3 >= 3e-6 here)
  // and a quarter cheaper
  const double d = 1.0 - r * r * r;
  const double denominator = std::exp(0.678021 * std::log(d));
  RadialDistributionSlope out{numerator / denominator, 0.0, hi};
  if (!clamped) {
    // g0 = N / d^k: g0' = (N' + N k 3 r^2 / (a_max d)) / d^k
    const double dnumerator = 2.5 + 2.0 * second_coefficient * a + 3.0 * 4.515439 * a * a;
    out.slope = (dnumerator + numerator * 0.678021 * 3.0 * r * r / (ma_ahmadi_packing * d)) / denominator;
  }
  return out;
}

double ma_ahmadi_form(double a, double second_coefficient) { return ma_ahmadi_with_slope(a, second_coefficient).g0; }

}  // namespace

double ma_ahmadi_g0(double solids_fraction, double /*max_packing*/) {
  return ma_ahmadi_form(solids_fraction, 4.5904);
}

double ma_ahmadi_mfix_g0(double solids_fraction, double /*max_packing*/) {
  return ma_ahmadi_form(solids_fraction, 4.5094);
}

double carnahan_starling_g0(double solids_fraction, double max_packing) {
  const double a = std::clamp(solids_fraction, 0.0, std::min(max_packing, radial_distribution_cap));
  const double gas = 1.0 - a;
  return (1.0 - 0.5 * a) / (gas * gas * gas);
}

double sinclair_jackson_g0(double solids_fraction, double max_packing) {
  const double a = std::clamp(solids_fraction, 0.0, radial_distribution_cap * max_packing);
  return 1.0 / (1.0 - std::cbrt(a / max_packing));
}

RadialDistributionSlope radial_distribution_with_slope(RadialDistributionFn fn, double a, double max_packing) {
  if (fn == &ma_ahmadi_g0) return ma_ahmadi_with_slope(a, 4.5904);
  if (fn == &ma_ahmadi_mfix_g0) return ma_ahmadi_with_slope(a, 4.5094);
  if (fn == &carnahan_starling_g0) {
    const double hi = std::min(max_packing, radial_distribution_cap);
    const bool clamped = !(a >= 0.0 && a < hi);
    a = std::clamp(a, 0.0, hi);
    const double gas = 1.0 - a;
    // g0 = (1 - a/2) / (1 - a)^3: g0' = (5/2 - a) / (1 - a)^4
    return {(1.0 - 0.5 * a) / (gas * gas * gas), clamped ? 0.0 : (2.5 - a) / (gas * gas * gas * gas), hi};
  }
  if (fn == &sinclair_jackson_g0) {
    const double hi = radial_distribution_cap * max_packing;
    const bool clamped = !(a >= 0.0 && a < hi);
    a = std::clamp(a, 0.0, hi);
    const double c = std::cbrt(a / max_packing);
    const double g0 = 1.0 / (1.0 - c);
    // g0' = g0^2 dc/da with dc/da = 1 / (3 a_max c^2), infinite at a = 0 (where the solver's
    // p_s slope, which multiplies it by a^2, vanishes): zero below a = 1e-12
    return {g0, clamped || a < 1e-12 ? 0.0 : g0 * g0 / (3.0 * max_packing * c * c), hi};
  }
  constexpr double delta = 1e-6;
  const double lo = std::max(a - delta, 0.0), hi = a + delta;
  return {fn(a, max_packing), (fn(hi, max_packing) - fn(lo, max_packing)) / (hi - lo), 0.0};
}

}  // namespace bedmix::closures
