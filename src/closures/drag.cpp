#include "closures/drag.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace bedmix::closures {
namespace {

// F0 of van der Hoef et al. (2005) eq (5.1) written per superficial velocity (PHYSICS.md section 2):
// F0 = 10 phi / eps^2 + eps^2 (1 + 1.5 sqrt(phi)).
double stokes_drag_f0(double phi) {
  const double eps = 1.0 - phi;
  return 10.0 * phi / (eps * eps) + eps * eps * (1.0 + 1.5 * std::sqrt(phi));
}

double beta_from_normalised(double normalised, double phi, double viscosity, double diameter) {
  const double eps = 1.0 - phi;
  return 18.0 * viscosity * eps * phi * normalised / (diameter * diameter);
}

}  // namespace

double particle_reynolds(double solids_fraction, double gas_density, double slip_speed, double viscosity,
                         double diameter) {
  return (1.0 - solids_fraction) * gas_density * std::abs(slip_speed) * diameter / viscosity;
}

double normalised_drag(double beta, double solids_fraction, double viscosity, double diameter) {
  const double eps = 1.0 - solids_fraction;
  return beta * diameter * diameter / (18.0 * viscosity * eps * solids_fraction);
}

// Paper eq (4) = van der Hoef et al., J. Fluid Mech. 528 (2005) 233, eq (5.1), Re -> 0:
// beta = 18 mu/d^2 (10 phi^2/eps + eps^3 phi (1 + 1.5 sqrt(phi))) = 18 mu eps phi F0 / d^2.
double drag_van_der_hoef_2005(double solids_fraction, double /*reynolds*/, double viscosity, double diameter) {
  const double phi = solids_fraction;
  return beta_from_normalised(stokes_drag_f0(phi), phi, viscosity, diameter);
}

// Beetstra, van der Hoef & Kuipers, AIChE J. 53 (2007) 489, eq 16:
// F = F0 + 0.413 Re/(24 eps^2) [1/eps + 3 eps phi + 8.4 Re^-0.343] / [1 + 10^(3 phi) Re^-(1+4 phi)/2].
// The bracket's denominator as 1 + exp(3 phi ln 10 - (1+4 phi)/2 ln Re) (one log and two exp per call
// instead of three pow: the drag is evaluated per particle and gas step in the CFD-DEM coupling);
// Re -> 0 gives exp -> inf and the inertial term -> 0, as it should.
double drag_beetstra_2007(double solids_fraction, double reynolds, double viscosity, double diameter) {
  const double phi = solids_fraction;
  const double eps = 1.0 - phi;
  const double re = std::max(reynolds, 0.0);
  double f = stokes_drag_f0(phi);
  if (re > 0.0) {
    const double log_re = std::log(re);
    const double numerator = re / eps + 3.0 * eps * phi * re + 8.4 * std::exp((1.0 - 0.343) * log_re);
    const double denominator = 1.0 + std::exp(3.0 * phi * std::numbers::ln10 - 0.5 * (1.0 + 4.0 * phi) * log_re);
    f += 0.413 / (24.0 * eps * eps) * numerator / denominator;
  }
  return beta_from_normalised(f, phi, viscosity, diameter);
}

// Ergun (1952) as written by Gidaspow (1994) eq 5.68:
// beta = 150 phi^2 mu / (eps d^2) + 1.75 phi rho_g |u - v| / d, rho_g |u - v| = Re mu / (eps d).
double drag_ergun_1952(double solids_fraction, double reynolds, double viscosity, double diameter) {
  const double phi = solids_fraction;
  const double eps = 1.0 - phi;
  const double d2 = diameter * diameter;
  return 150.0 * phi * phi * viscosity / (eps * d2) + 1.75 * phi * std::max(reynolds, 0.0) * viscosity / (eps * d2);
}

// Wen & Yu (1966) as written by Gidaspow (1994) eq 5.69 (MFiX, OpenFOAM GidaspowErgunWenYu):
// beta = 0.75 C_d phi eps rho_g |u - v| eps^-2.65 / d, C_d = 24 (1 + 0.15 Re^0.687)/Re (0.44 for Re >= 1000).
// C_d Re is evaluated directly so that Re -> 0 gives the Stokes value 24.
double drag_wen_yu_1966(double solids_fraction, double reynolds, double viscosity, double diameter) {
  const double phi = solids_fraction;
  const double eps = 1.0 - phi;
  const double re = std::max(reynolds, 0.0);
  const double cd_times_re = re < 1000.0 ? 24.0 * (1.0 + 0.15 * std::pow(re, 0.687)) : 0.44 * re;
  // 0.75 C_d phi eps (Re mu / (eps d)) eps^-2.65 / d
  return 0.75 * cd_times_re * phi * viscosity * std::pow(eps, -2.65) / (diameter * diameter);
}

// Gidaspow (1994): Ergun for eps <= 0.8, Wen-Yu above (a jump at the switch, as in the source).
double drag_gidaspow_1994(double solids_fraction, double reynolds, double viscosity, double diameter) {
  const double eps = 1.0 - solids_fraction;
  return eps <= 0.8 ? drag_ergun_1952(solids_fraction, reynolds, viscosity, diameter)
                    : drag_wen_yu_1966(solids_fraction, reynolds, viscosity, diameter);
}

DragLaw drag_law(DragModel model) {
  switch (model) {
    case DragModel::van_der_hoef_2005: return &drag_van_der_hoef_2005;
    case DragModel::beetstra_2007: return &drag_beetstra_2007;
    case DragModel::gidaspow_1994: return &drag_gidaspow_1994;
    case DragModel::ergun: return &drag_ergun_1952;
    case DragModel::wen_yu: return &drag_wen_yu_1966;
  }
  return &drag_beetstra_2007;
}

DragLaw drag_law(std::string_view name, std::string_view where) {
  return drag_law(lookup(drag_models, name, "drag model", where));
}

double drag_coefficient(DragLaw law, double solids_fraction, double gas_density, double slip_speed,
                        double viscosity, double diameter) {
  return law(solids_fraction,
             particle_reynolds(solids_fraction, gas_density, slip_speed, viscosity, diameter), viscosity,
             diameter);
}

}  // namespace bedmix::closures
