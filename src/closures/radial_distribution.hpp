#pragma once
// Radial distribution function at contact g0(eps_s) of the kinetic theory of granular flow: how much
// more often particles collide in a dense assembly than in a dilute one. One family of closures
// chosen by name (like OpenFOAM's kineticTheoryModels/radialModel). Every function is exact below
// its singularity and clamps the solids fraction to [0, cap] above it, so that a solver iterate that
// overshoots packing gets a large finite g0 instead of a NaN.
#include <array>
#include <string_view>

#include "core/named.hpp"

namespace bedmix::closures {

/// g0 as a function of the solids volume fraction eps_s (-) and the maximum packing fraction (-).
using RadialDistributionFn = double (*)(double solids_fraction, double max_packing);

/// The singular fits are evaluated at most at this fraction of their singular solids fraction.
inline constexpr double radial_distribution_cap = 1.0 - 1.0e-6;

/// The packing fraction at which the Ma-Ahmadi fit diverges; a constant of the fit, not an input.
inline constexpr double ma_ahmadi_packing = 0.64356;

/// Ma & Ahmadi, J. Chem. Phys. 84 (1986) 3449:
/// g0 = (1 + 2.5 a + 4.5904 a^2 + 4.515439 a^3) / [1 - (a/0.64356)^3]^0.678021.
/// The constant 4.5904 (not MFiX's 4.5094) is the one consistent with the hard-sphere virial series;
/// see docs/tfm.md and the test that checks it. `max_packing` is ignored: the fit carries its own.
double ma_ahmadi_g0(double solids_fraction, double max_packing);
/// The same fit with MFiX's printed constant 4.5094 (model/rdf_mod.f, MFiX 21.3), for comparison only.
double ma_ahmadi_mfix_g0(double solids_fraction, double max_packing);
/// Carnahan & Starling, J. Chem. Phys. 51 (1969) 635: g0 = (1 - a/2) / (1 - a)^3; a <= max_packing.
double carnahan_starling_g0(double solids_fraction, double max_packing);
/// Sinclair & Jackson, AIChE J. 35 (1989) 1473, after Lun & Savage (1986); as OpenFOAM's
/// SinclairJacksonRadial: g0 = 1 / (1 - (a/a_max)^(1/3)).
double sinclair_jackson_g0(double solids_fraction, double max_packing);

/// g0 and its derivative with respect to the solids fraction at one point.
struct RadialDistributionSlope {
  double g0 = 1.0;
  double slope = 0.0;  ///< dg0/d eps_s (-); zero where the function clamps eps_s
  /// The solids fraction from which the function clamps (g0 constant above it); 0 for a function
  /// not known here, whose slope is a difference quotient.
  double smooth_below = 0.0;
};
/// g0 = fn(solids_fraction, max_packing) with its analytic derivative, for the functions declared
/// above, with the value fn returns (the same expression, so g0 is fn's to the last bit); any other
/// function gets a central difference of step 1e-6. The two-fluid solver's solids-pressure slope
/// dp_s/d eps_s uses it.
RadialDistributionSlope radial_distribution_with_slope(RadialDistributionFn fn, double solids_fraction, double max_packing);

inline constexpr std::array<Named<RadialDistributionFn>, 3> radial_distributions{{
    {"ma_ahmadi", &ma_ahmadi_g0},
    {"carnahan_starling", &carnahan_starling_g0},
    {"sinclair_jackson", &sinclair_jackson_g0},
}};

inline RadialDistributionFn radial_distribution(std::string_view name, std::string_view where = {}) {
  return lookup(radial_distributions, name, "radial distribution", where);
}

}  // namespace bedmix::closures
