#include "closures/kinetic_theory.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "core/constants.hpp"
#include "core/error.hpp"

namespace bedmix::closures {
namespace {

constexpr double pi = constants::pi;
constexpr double sqrt_pi = 1.0 / std::numbers::inv_sqrtpi;

void require(bool ok, const std::string& what, std::string_view where, const std::string& hint) {
  if (!ok) throw Error(what, std::string(where), hint);
}

// The dense Enskog form of Gidaspow's (1994) viscosity and conductivity,
//   c a^2 rho_s d g0 (1+e) sqrt(Theta/pi) + sonine (n/m) rho_s d sqrt(pi Theta) / ((1+e) g0) [1 + k (1+e) g0 a]^2,
// whose kinetic part is 2 f_dil / ((1+e) g0) [..]^2 with f_dil = sonine (n/(2m)) pi rho_s d sqrt(Theta/pi):
// sonine = 1 for Gidaspow, the Chapman-Cowling factor for the Nieuwland / Goldschmidt set (issue 18).
// With sonine = 1 the arithmetic is Gidaspow's to the last bit (1 * n is n).
struct EnskogForm {
  double collisional;  // c: 4/5 (viscosity), 2 (conductivity)
  double enhancement;  // k: 4/5, 6/5
  double numerator;    // n: 10, 150
  double denominator;  // m: 96, 384
};
constexpr EnskogForm viscosity_form{0.8, 0.8, 10.0, 96.0};
constexpr EnskogForm conductivity_form{2.0, 1.2, 150.0, 384.0};

double enskog_form(const EnskogForm& f, const GranularMaterial& m, double a, double theta, double g0, double sonine) {
  theta = std::max(theta, 0.0);  // a solver iterate may undershoot; never a NaN
  const double e1 = 1.0 + m.restitution;
  const double rho_d = m.particle_density * m.particle_diameter;
  const double collisional = f.collisional * a * a * rho_d * g0 * e1 * std::sqrt(theta / pi);
  const double enhancement = 1.0 + f.enhancement * e1 * g0 * a;
  const double kinetic =
      sonine * f.numerator * rho_d * std::sqrt(pi * theta) / (f.denominator * e1 * g0) * enhancement * enhancement;
  return collisional + kinetic;
}

}  // namespace

void validate(const GranularMaterial& m, std::string_view where) {
  require(std::isfinite(m.particle_density) && m.particle_density > 0.0,
          "particle density must be positive and finite, got " + std::to_string(m.particle_density), where,
          "give the solids density in kg/m3, e.g. 925");
  require(std::isfinite(m.particle_diameter) && m.particle_diameter > 0.0,
          "particle diameter must be positive and finite, got " + std::to_string(m.particle_diameter), where,
          "give the diameter in metres, e.g. 1e-3");
  require(std::isfinite(m.restitution) && m.restitution > 0.0 && m.restitution <= 1.0,
          "restitution coefficient must lie in (0, 1], got " + std::to_string(m.restitution), where,
          "typical values are 0.9 to 0.99");
  require(std::isfinite(m.max_packing) && m.max_packing > 0.0 && m.max_packing < 1.0,
          "maximum packing must lie in (0, 1), got " + std::to_string(m.max_packing), where,
          "random close packing of spheres is about 0.64");
}

double jenkins_zhang_effective_restitution(double e, double mu, std::string_view where) {
  require(std::isfinite(mu) && mu >= 0.0 && mu <= jenkins_zhang_max_friction,
          "particle friction coefficient must lie in [0, pi/18 = 0.1745] for the Jenkins-Zhang effective "
          "restitution, got " + std::to_string(mu),
          where,
          "the expansion is of second order in mu and turns back up beyond pi/18; for rougher particles give "
          "an effective restitution directly and leave the friction at 0");
  return e - 0.5 * pi * mu + 4.5 * mu * mu;
}

double lun_solids_pressure(const GranularMaterial& m, double a, double theta, double g0) {
  theta = std::max(theta, 0.0);  // a solver iterate may undershoot; never a NaN
  return a * m.particle_density * theta * (1.0 + 2.0 * (1.0 + m.restitution) * a * g0);
}

double lun_bulk_viscosity(const GranularMaterial& m, double a, double theta, double g0) {
  theta = std::max(theta, 0.0);  // a solver iterate may undershoot; never a NaN
  return (4.0 / 3.0) * a * a * m.particle_density * m.particle_diameter * g0 * (1.0 + m.restitution) *
         std::sqrt(theta / pi);
}

double gidaspow_shear_viscosity(const GranularMaterial& m, double a, double theta, double g0) {
  return enskog_form(viscosity_form, m, a, theta, g0, 1.0);  // Gidaspow (1994)
}

double gidaspow_conductivity(const GranularMaterial& m, double a, double theta, double g0) {
  return enskog_form(conductivity_form, m, a, theta, g0, 1.0);  // Gidaspow (1994)
}

double nieuwland_shear_viscosity(const GranularMaterial& m, double a, double theta, double g0) {
  return enskog_form(viscosity_form, m, a, theta, g0, sonine_viscosity_factor);  // issue 18; Chapman & Cowling's 1.016
}

double nieuwland_conductivity(const GranularMaterial& m, double a, double theta, double g0) {
  return enskog_form(conductivity_form, m, a, theta, g0, sonine_conductivity_factor);  // issue 18; Chapman & Cowling's 1.025
}

double lun_dissipation(const GranularMaterial& m, double a, double theta, double g0, double /*div_v*/) {
  theta = std::max(theta, 0.0);  // a solver iterate may undershoot; never a NaN
  const double e = m.restitution;
  return 12.0 * (1.0 - e * e) * a * a * m.particle_density * g0 * theta * std::sqrt(theta) /
         (m.particle_diameter * sqrt_pi);
}

double jenkins_savage_dissipation(const GranularMaterial& m, double a, double theta, double g0, double div_v) {
  theta = std::max(theta, 0.0);  // a solver iterate may undershoot; never a NaN
  const double e = m.restitution;
  return 3.0 * (1.0 - e * e) * a * a * m.particle_density * g0 * theta *
         (4.0 / m.particle_diameter * std::sqrt(theta / pi) - div_v);
}

void validate(const KineticTheoryClosures& c) {
  if (!(c.radial_distribution && c.solids_pressure && c.bulk_viscosity && c.shear_viscosity && c.conductivity &&
        c.dissipation)) {
    throw Error("a kinetic theory closure set is missing a closure", "kinetic theory closures",
                "start from a preset (kinetic_theory_presets) and replace members from the family tables",
                ErrorKind::runtime);
  }
}

SolidsStress evaluate(const KineticTheoryClosures& c, const GranularMaterial& m, double a, double theta) {
  return evaluate(c, m, a, theta, c.radial_distribution(a, m.max_packing));
}

SolidsStress evaluate_stress(const KineticTheoryClosures& c, const GranularMaterial& m, double a, double theta, double g0) {
  SolidsStress s;
  s.g0 = g0;
  s.pressure = c.solids_pressure(m, a, theta, s.g0);
  s.bulk_viscosity = c.bulk_viscosity(m, a, theta, s.g0);
  s.shear_viscosity = c.shear_viscosity(m, a, theta, s.g0);
  return s;
}

SolidsStress evaluate(const KineticTheoryClosures& c, const GranularMaterial& m, double a, double theta, double g0) {
  SolidsStress s = evaluate_stress(c, m, a, theta, g0);
  s.conductivity = c.conductivity(m, a, theta, s.g0);
  return s;
}

double homogeneous_granular_temperature_rate(const KineticTheoryClosures& c, const GranularMaterial& m,
                                             double a, double theta, double beta) {
  if (a <= 0.0) return 0.0;  // no solids, no granular temperature to change
  const double g0 = c.radial_distribution(a, m.max_packing);
  const double gamma = c.dissipation(m, a, theta, g0, 0.0);
  return -(gamma + drag_damping(beta, theta)) / (1.5 * a * m.particle_density);
}

double haff_cooling_time(const GranularMaterial& m, double a, double g0, double theta0) {
  const double e = m.restitution;
  const double denominator = 4.0 * (1.0 - e * e) * a * g0 * std::sqrt(theta0);
  if (denominator <= 0.0) return std::numeric_limits<double>::infinity();
  return m.particle_diameter * sqrt_pi / denominator;
}

}  // namespace bedmix::closures

namespace bedmix::closures {

double granular_production(const KineticTheoryClosures& c, const GranularMaterial& m, double a, double theta,
                           const StrainRate& d) {
  const SolidsStress s = evaluate(c, m, a, theta);
  const double tr = d.trace();
  return -s.pressure * tr + 2.0 * s.shear_viscosity * d.double_dot() +
         (s.bulk_viscosity - (2.0 / 3.0) * s.shear_viscosity) * tr * tr;
}

double algebraic_granular_temperature(const KineticTheoryClosures& c, const GranularMaterial& m, double a,
                                      const StrainRate& d, double beta) {
  // Coefficients at Theta = 1: p_s = p1 Theta, mu = mu1 sqrt(Theta), lambda = lambda1 sqrt(Theta),
  // gamma = g3 Theta^1.5 + g1 Theta. With s = sqrt(Theta), dividing the balance by s:
  //   g3 s^2 + (g1 + 3 beta + p1 tr D) s - [2 mu1 D:D + (lambda1 - 2/3 mu1) (tr D)^2] = 0.
  const SolidsStress unit = evaluate(c, m, a, 1.0);
  const double tr = d.trace();
  const double g3 = c.dissipation(m, a, 1.0, unit.g0, 0.0);
  const double g1 = c.dissipation(m, a, 1.0, unit.g0, tr) - g3;
  const double b = g1 + 3.0 * beta + unit.pressure * tr;
  const double q = std::max(0.0, 2.0 * unit.shear_viscosity * d.double_dot() +
                                     (unit.bulk_viscosity - (2.0 / 3.0) * unit.shear_viscosity) * tr * tr);
  if (q == 0.0) return 0.0;
  double s = 0.0;
  if (g3 > 0.0) {
    const double root = std::sqrt(b * b + 4.0 * g3 * q);
    s = b >= 0.0 ? 2.0 * q / (b + root) : (root - b) / (2.0 * g3);  // the forms without cancellation
  } else if (b > 0.0) {
    s = q / b;
  } else {
    return std::numeric_limits<double>::infinity();
  }
  return s * s;
}

}  // namespace bedmix::closures
