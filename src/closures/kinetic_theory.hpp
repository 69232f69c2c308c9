#pragma once
// Closures of the kinetic theory of granular flow (KTGF) for the solids phase of the two-fluid model:
// solids pressure, bulk and shear viscosity, granular conductivity, collisional dissipation, and the
// drag damping of the granular temperature, eq. (11) of the reference paper. Each concern is a family
// of plain functions chosen by name (like OpenFOAM's kineticTheoryModels); a preset names one
// function per family. Sources and what could not be sourced: docs/tfm.md.
//
// Notation: a = eps_s solids volume fraction (-), Theta granular temperature (m2 s-2),
// rho_s particle density (kg m-3), d particle diameter (m), e normal restitution coefficient (-),
// g0 radial distribution at contact (-, closures/radial_distribution.hpp).
#include <array>
#include <string_view>

#include "closures/radial_distribution.hpp"
#include "core/named.hpp"

namespace bedmix::closures {

struct GranularMaterial {
  double particle_density = 0.0;   ///< rho_s, kg m-3
  double particle_diameter = 0.0;  ///< d, m
  double restitution = 1.0;        ///< e, particle-particle normal restitution, (0, 1]
  double max_packing = 0.64;       ///< maximum solids fraction, (0, 1)
  friend constexpr bool operator==(const GranularMaterial&, const GranularMaterial&) = default;
};

/// Throws bedmix::Error (naming `where`) when a property is out of its physical range.
void validate(const GranularMaterial& material, std::string_view where = {});

/// Largest Coulomb friction coefficient for which jenkins_zhang_effective_restitution applies: its
/// second-order expansion in mu has its minimum at mu = pi/18 and would make rougher spheres more
/// elastic beyond it.
inline constexpr double jenkins_zhang_max_friction = 0.17453292519943295;  // pi / 18

/// Effective restitution coefficient of nearly elastic spheres with Coulomb friction mu, for use in
/// a smooth-sphere kinetic theory: e_eff = e - (pi/2) mu + (9/2) mu^2 (Jenkins & Zhang, Phys. Fluids
/// 14 (2002) 1228, small mu). Held against this code's DEM in homogeneous cooling (tests/dem/
/// slow_bulk.cpp: within 0.002 at mu = 0.05 and 0.1 for e = 0.97, e_t = 0.33; docs/tfm.md).
/// Throws an input Error (naming `where`) for mu outside [0, jenkins_zhang_max_friction].
double jenkins_zhang_effective_restitution(double restitution, double friction, std::string_view where = {});

/// A closure of the form f(material, a, Theta, g0): pressure (Pa), viscosities (Pa s), conductivity
/// (kg m-1 s-1, so that the flux is q = -kappa grad Theta).
using GranularClosureFn = double (*)(const GranularMaterial&, double solids_fraction,
                                     double granular_temperature, double g0);
/// Collisional dissipation gamma (W m-3 = kg m-1 s-3); `velocity_divergence` is div v_s (s-1).
using DissipationFn = double (*)(const GranularMaterial&, double solids_fraction,
                                 double granular_temperature, double g0, double velocity_divergence);

// --- solids pressure ---
/// Lun, Savage, Jeffrey & Chepurniy, J. Fluid Mech. 140 (1984) 223 (OpenFOAM LunPressure):
/// p_s = a rho_s Theta [1 + 2 (1 + e) a g0]. The same form is the Nieuwland/Goldschmidt set's.
double lun_solids_pressure(const GranularMaterial& m, double a, double theta, double g0);

// --- bulk viscosity ---
/// Lun et al. (1984), as in OpenFOAM's kineticTheoryModel (lambda):
/// lambda_s = (4/3) a^2 rho_s d g0 (1 + e) sqrt(Theta/pi).
double lun_bulk_viscosity(const GranularMaterial& m, double a, double theta, double g0);

// --- shear viscosity ---
/// Gidaspow, Multiphase Flow and Fluidization (1994), as OpenFOAM's GidaspowViscosity:
/// mu_s = (4/5) a^2 rho_s d g0 (1+e) sqrt(Theta/pi)
///      + 10 rho_s d sqrt(pi Theta) / (96 (1+e) g0) [1 + (4/5)(1+e) g0 a]^2.
double gidaspow_shear_viscosity(const GranularMaterial& m, double a, double theta, double g0);
/// The paper's reference set (Goldschmidt, Kuipers & van Swaaij, Chem. Eng. Sci. 56 (2001) 571, after
/// Nieuwland et al., Chem. Eng. Sci. 51 (1996) 4087) in the form issue 18 gives, not checked against
/// those papers (docs/tfm.md): Gidaspow's dense Enskog form with the Sonine factor on the dilute part,
/// mu_s = (4/5) a^2 rho_s d g0 (1+e) sqrt(Theta/pi) + 2 mu_dil / ((1+e) g0) [1 + (4/5)(1+e) g0 a]^2,
/// mu_dil = 1.01600 (5 pi / 96) rho_s d sqrt(Theta/pi).
double nieuwland_shear_viscosity(const GranularMaterial& m, double a, double theta, double g0);

// --- granular conductivity ---
/// Gidaspow (1994), as OpenFOAM's GidaspowConductivity:
/// kappa = 2 a^2 rho_s d g0 (1+e) sqrt(Theta/pi)
///       + 150 rho_s d sqrt(pi Theta) / (384 (1+e) g0) [1 + (6/5)(1+e) g0 a]^2.
double gidaspow_conductivity(const GranularMaterial& m, double a, double theta, double g0);
/// The paper's reference set as nieuwland_shear_viscosity (issue 18's form, not checked against the papers):
/// kappa = 2 a^2 rho_s d g0 (1+e) sqrt(Theta/pi) + 2 kappa_dil / ((1+e) g0) [1 + (6/5)(1+e) g0 a]^2,
/// kappa_dil = 1.02513 (75 pi / 384) rho_s d sqrt(Theta/pi).
double nieuwland_conductivity(const GranularMaterial& m, double a, double theta, double g0);

/// The ratios of the Chapman-Enskog viscosity and conductivity of elastic hard spheres to their first
/// (Sonine) approximations, Chapman & Cowling, The Mathematical Theory of Non-uniform Gases, as issue 18
/// gives them for the Nieuwland / Goldschmidt set (docs/tfm.md: what was found and checked).
inline constexpr double sonine_viscosity_factor = 1.01600;
inline constexpr double sonine_conductivity_factor = 1.02513;

// --- collisional dissipation ---
/// Lun et al. (1984), as OpenFOAM's kineticTheoryModel (gammaCoeff):
/// gamma = 12 (1 - e^2) a^2 rho_s g0 Theta^1.5 / (d sqrt(pi)); independent of div v.
double lun_dissipation(const GranularMaterial& m, double a, double theta, double g0, double div_v);
/// Jenkins & Savage, J. Fluid Mech. 130 (1983) 187, the form of the Nieuwland (1996) / Goldschmidt
/// (2001) set as listed in PHYSICS.md section 4:
/// gamma = 3 (1 - e^2) a^2 rho_s g0 Theta [(4/d) sqrt(Theta/pi) - div v]. Equals lun_dissipation
/// when div v = 0.
double jenkins_savage_dissipation(const GranularMaterial& m, double a, double theta, double g0,
                                  double div_v);

// --- drag damping ---
/// The drag term of the granular temperature equation, eq. (11): 3 beta Theta (W m-3), with beta the
/// gas-solid momentum exchange coefficient (kg m-3 s-1) of closures/drag.hpp.
constexpr double drag_damping(double beta, double granular_temperature) {
  return 3.0 * beta * granular_temperature;
}

inline constexpr std::array<Named<GranularClosureFn>, 1> solids_pressures{{{"lun", &lun_solids_pressure}}};
inline constexpr std::array<Named<GranularClosureFn>, 1> bulk_viscosities{{{"lun", &lun_bulk_viscosity}}};
inline constexpr std::array<Named<GranularClosureFn>, 2> shear_viscosities{{
    {"gidaspow", &gidaspow_shear_viscosity},
    {"nieuwland", &nieuwland_shear_viscosity},
}};
inline constexpr std::array<Named<GranularClosureFn>, 2> conductivities{{
    {"gidaspow", &gidaspow_conductivity},
    {"nieuwland", &nieuwland_conductivity},
}};
inline constexpr std::array<Named<DissipationFn>, 2> dissipations{{
    {"lun", &lun_dissipation},
    {"jenkins_savage", &jenkins_savage_dissipation},
}};

/// One function per concern. All members are set in every preset.
struct KineticTheoryClosures {
  RadialDistributionFn radial_distribution = nullptr;
  GranularClosureFn solids_pressure = nullptr;
  GranularClosureFn bulk_viscosity = nullptr;
  GranularClosureFn shear_viscosity = nullptr;
  GranularClosureFn conductivity = nullptr;
  DissipationFn dissipation = nullptr;
  friend constexpr bool operator==(const KineticTheoryClosures&, const KineticTheoryClosures&) = default;
};

/// Presets (docs/tfm.md):
/// - "gidaspow": OpenFOAM's twoPhaseEulerFoam fluidised-bed choice (Gidaspow viscosity and
///   conductivity, Lun pressure, bulk viscosity and dissipation, Sinclair-Jackson g0).
/// - "ma_ahmadi_gidaspow": "nieuwland" with Gidaspow's shear viscosity and conductivity (no Sonine
///   factors).
/// - "nieuwland": the paper's reference set, Goldschmidt et al. (2001) after Nieuwland et al. (1996):
///   Ma-Ahmadi g0, Lun pressure and bulk viscosity, the Nieuwland shear viscosity and conductivity
///   (issue 18's forms, see above), the Jenkins-Savage dissipation with its div v term.
inline constexpr std::array<Named<KineticTheoryClosures>, 3> kinetic_theory_presets{{
    {"gidaspow",
     {&sinclair_jackson_g0, &lun_solids_pressure, &lun_bulk_viscosity, &gidaspow_shear_viscosity,
      &gidaspow_conductivity, &lun_dissipation}},
    {"ma_ahmadi_gidaspow",
     {&ma_ahmadi_g0, &lun_solids_pressure, &lun_bulk_viscosity, &gidaspow_shear_viscosity,
      &gidaspow_conductivity, &jenkins_savage_dissipation}},
    {"nieuwland",
     {&ma_ahmadi_g0, &lun_solids_pressure, &lun_bulk_viscosity, &nieuwland_shear_viscosity,
      &nieuwland_conductivity, &jenkins_savage_dissipation}},
}};

inline const KineticTheoryClosures& kinetic_theory_preset(std::string_view name, std::string_view where = {}) {
  return lookup(kinetic_theory_presets, name, "kinetic theory closure set", where);
}

/// Symmetric strain-rate tensor D = (grad v + grad v^T)/2 of the solids, s-1.
struct StrainRate {
  double xx = 0.0, yy = 0.0, zz = 0.0, xy = 0.0, xz = 0.0, yz = 0.0;
  constexpr double trace() const { return xx + yy + zz; }
  /// D:D = sum_ij D_ij D_ij.
  constexpr double double_dot() const {
    return xx * xx + yy * yy + zz * zz + 2.0 * (xy * xy + xz * xz + yz * yz);
  }
};

// Stress convention: the viscosities here are those of the whole solids phase (as in Gidaspow 1994
// and OpenFOAM): the solids stress is sigma_s = -p_s I + 2 mu_s D + (lambda_s - 2/3 mu_s) tr(D) I
// with no further eps_s factor. Where eq. (11) of the paper writes eps_s tau_s, its tau_s is per
// unit solids volume; with these closures the production term is sigma_s : grad v.

/// Throws bedmix::Error if a member is missing (a set assembled by hand).
void validate(const KineticTheoryClosures& closures);

/// All closures evaluated at one state (the solver's per-cell call). Every closure treats a negative
/// granular temperature as zero (a solver iterate may undershoot) rather than returning a NaN.
struct SolidsStress {
  double g0 = 0.0;
  double pressure = 0.0;         ///< Pa
  double bulk_viscosity = 0.0;   ///< Pa s
  double shear_viscosity = 0.0;  ///< Pa s
  double conductivity = 0.0;     ///< kg m-1 s-1
};
SolidsStress evaluate(const KineticTheoryClosures& closures, const GranularMaterial& material,
                      double solids_fraction, double granular_temperature);
/// The same with g0 given (closures.radial_distribution's value at this solids fraction).
SolidsStress evaluate(const KineticTheoryClosures& closures, const GranularMaterial& material,
                      double solids_fraction, double granular_temperature, double g0);
/// The stress closures only (g0, pressure, viscosities; conductivity left at zero), for a caller
/// that takes the conductivity from elsewhere.
SolidsStress evaluate_stress(const KineticTheoryClosures& closures, const GranularMaterial& material,
                             double solids_fraction, double granular_temperature, double g0);

/// d Theta/dt of eq. (11) in a homogeneous state (no mean flow, no gradients): only dissipation and
/// drag damping remain, (3/2) a rho_s dTheta/dt = -gamma - 3 beta Theta. `beta` in kg m-3 s-1.
/// Zero where there are no solids (a <= 0).
double homogeneous_granular_temperature_rate(const KineticTheoryClosures& closures,
                                             const GranularMaterial& material, double solids_fraction,
                                             double granular_temperature, double beta = 0.0);

/// Haff's law for the Lun / Jenkins-Savage dissipation without drag: Theta(t) = Theta0/(1 + t/tau)^2
/// with tau = d sqrt(pi) / (4 (1 - e^2) a g0 sqrt(Theta0)) (s). Infinite for e = 1.
double haff_cooling_time(const GranularMaterial& material, double solids_fraction, double g0,
                         double initial_granular_temperature);

/// Production of granular energy by the solids stress, sigma_s : grad v (W m-3), at Theta.
double granular_production(const KineticTheoryClosures& closures, const GranularMaterial& material,
                           double solids_fraction, double granular_temperature, const StrainRate& strain_rate);

/// The algebraic (local-equilibrium) granular temperature, the selectable simplification of eq. (11):
/// its transport terms dropped, production equals dissipation plus drag damping,
///   sigma_s(Theta) : D = gamma(Theta) + 3 beta Theta.
/// With p_s proportional to Theta, the viscosities to sqrt(Theta) and gamma = g3 Theta^1.5 + g1 Theta
/// (every closure in the tables above; a test checks it) this is a quadratic in sqrt(Theta), solved
/// here in closed form (the structure of van Wachem et al., AIChE J. 47 (2001) 1035, and of
/// OpenFOAM's "equilibrium" option, derived for whatever closures are chosen). Returns 0 without
/// strain and +infinity when nothing dissipates (e = 1 and beta = 0, or a = 0 and beta = 0).
double algebraic_granular_temperature(const KineticTheoryClosures& closures, const GranularMaterial& material,
                                      double solids_fraction, const StrainRate& strain_rate, double beta = 0.0);

}  // namespace bedmix::closures
