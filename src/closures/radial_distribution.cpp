#include "closures/radial_distribution.hpp"

#include <algorithm>
#include <cmath>

namespace bedmix::closures {
namespace {

double ma_ahmadi_form(double a, double second_coefficient) {
  a = std::clamp(a, 0.0, radial_distribution_cap * ma_ahmadi_packing);
  const double numerator = 1.0 + 2.5 * a + second_coefficient * a * a + 4.515439 * a * a * a;
  const double r = a / ma_ahmadi_packing;
  // (1 - r^3)^0.678021 as exp(0.678021 ln(1 - r^3)): within an ulp of pow (1 - r^3 >= 3e-6 here)
  // and a quarter cheaper; the two-fluid solver evaluates g0 three times per cell and iteration
  return numerator / std::exp(0.678021 * std::log(1.0 - r * r * r));
}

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

}  // namespace bedmix::closures
