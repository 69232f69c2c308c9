// KTGF closures: dilute (Chapman-Enskog) limits, a hand-computed state, agreement with OpenFOAM's
// expanded forms, agreement between the two dissipation forms, presets, input validation.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "closures/kinetic_theory.hpp"
#include "core/error.hpp"

namespace bedmix::closures {
namespace {

constexpr double pi = std::numbers::pi;
const GranularMaterial paper_solids{925.0, 1.0e-3, 0.9, 0.64};  // PHYSICS.md section 1, e = 0.9

TEST(KineticTheory, DiluteLimitOfThePressureIsTheIdealGranularGas) {
  const double theta = 0.02;
  for (double a : {1e-4, 1e-6}) {
    const double g0 = ma_ahmadi_g0(a, paper_solids.max_packing);
    const double ideal = a * paper_solids.particle_density * theta;
    EXPECT_NEAR(lun_solids_pressure(paper_solids, a, theta, g0) / ideal, 1.0, 5 * a);
  }
}

// Chapman & Cowling's first approximation for elastic hard spheres of mass m and diameter d at
// temperature k T = m Theta: mu = (5 / (16 d^2)) sqrt(m k T / pi), and the heat conductivity
// lambda = (75 k / (64 d^2)) sqrt(k T / (pi m)), which for the flux of Theta is (75 m / (64 d^2)) sqrt(Theta / pi).
TEST(KineticTheory, DiluteViscosityAndConductivityAreChapmanEnskog) {
  GranularMaterial elastic = paper_solids;
  elastic.restitution = 1.0;
  const double d = elastic.particle_diameter;
  const double mass = elastic.particle_density * pi * d * d * d / 6.0;
  for (double theta : {1e-4, 0.01, 1.0}) {
    const double mu_ce = 5.0 / (16.0 * d * d) * mass * std::sqrt(theta / pi);
    const double kappa_ce = 75.0 / (64.0 * d * d) * mass * std::sqrt(theta / pi);
    EXPECT_NEAR(gidaspow_shear_viscosity(elastic, 0.0, theta, 1.0) / mu_ce, 1.0, 1e-12);
    EXPECT_NEAR(gidaspow_conductivity(elastic, 0.0, theta, 1.0) / kappa_ce, 1.0, 1e-12);
    // the paper's reference set: the same times the Sonine factors 1.016 and 1.02513 (issue 18)
    EXPECT_NEAR(nieuwland_shear_viscosity(elastic, 0.0, theta, 1.0) / (1.016 * mu_ce), 1.0, 1e-12);
    EXPECT_NEAR(nieuwland_conductivity(elastic, 0.0, theta, 1.0) / (1.02513 * kappa_ce), 1.0, 1e-12);
    EXPECT_DOUBLE_EQ(lun_bulk_viscosity(elastic, 0.0, theta, 1.0), 0.0);
    EXPECT_DOUBLE_EQ(lun_dissipation(elastic, 0.3, theta, 2.0, 0.0), 0.0);  // e = 1 dissipates nothing
  }
}

TEST(KineticTheory, HandComputedStateOfThePaperSolids) {
  // a = 0.4, Theta = 0.01 m2/s2, rho_s = 925, d = 1 mm, e = 0.9, g0 (Ma-Ahmadi) = 3.6421444.
  // p_s = 0.4 * 925 * 0.01 * (1 + 2 * 1.9 * 0.4 * 3.6421444) = 3.7 * 6.5360555 = 24.18340 Pa
  // lambda_s = 4/3 * 0.16 * 0.925 * 3.6421444 * 1.9 * sqrt(0.01/pi) = 0.0770435 Pa s
  // gamma = 12 * 0.19 * 0.16 * 925 * 3.6421444 * 0.001 / (0.001 * sqrt(pi)) = 693.392 W/m3
  const double a = 0.4, theta = 0.01;
  const double g0 = ma_ahmadi_g0(a, paper_solids.max_packing);
  EXPECT_NEAR(g0, 3.6421444, 1e-6);
  EXPECT_NEAR(lun_solids_pressure(paper_solids, a, theta, g0), 24.18342, 1e-4);
  EXPECT_NEAR(lun_bulk_viscosity(paper_solids, a, theta, g0), 0.0770435, 1e-6);
  EXPECT_NEAR(lun_dissipation(paper_solids, a, theta, g0, 0.0), 693.392, 1e-2);
  // Shear viscosity and conductivity at the same state, from OpenFOAM's expanded forms (next test).
  EXPECT_NEAR(gidaspow_shear_viscosity(paper_solids, a, theta, g0), 0.0717262, 1e-6);
  EXPECT_NEAR(gidaspow_conductivity(paper_solids, a, theta, g0), 0.288412, 1e-5);
  // The paper's reference set (issue 18's form: Sonine factors on the kinetic parts), by hand with
  // python, not with this code: sqrt(Theta/pi) = 0.0564190, rho_s d = 0.925 kg/m2,
  // mu_dil = 1.016 * 5 pi/96 * 0.925 * 0.0564190 = 1.016 * 0.00853917 = 0.00867580
  // collisional = 0.8 * 0.16 * 0.925 * 3.6421444 * 1.9 * 0.0564190 = 0.0462261
  // kinetic = 2 * 0.00867580 / (1.9 * 3.6421444) * (1 + 0.8 * 1.9 * 3.6421444 * 0.4)^2
  //         = 0.00250743 * 3.2144238^2 = 0.0259080
  // mu_s = 0.0721342 Pa s
  // kappa_dil = 1.02513 * 75 pi/384 * 0.925 * 0.0564190 = 1.02513 * 0.0320219 = 0.0328266
  // collisional = 2 * 0.16 * 0.925 * 3.6421444 * 1.9 * 0.0564190 = 0.115565
  // kinetic = 2 * 0.0328266 / (1.9 * 3.6421444) * (1 + 1.2 * 1.9 * 3.6421444 * 0.4)^2
  //         = 0.00948735 * 4.3216357^2 = 0.177191
  // kappa = 0.292756 kg/(m s)
  EXPECT_NEAR(nieuwland_shear_viscosity(paper_solids, a, theta, g0), 0.0721342, 1e-6);
  EXPECT_NEAR(nieuwland_conductivity(paper_solids, a, theta, g0), 0.292756, 1e-5);
}

TEST(KineticTheory, GidaspowFormsEqualOpenFoamsExpandedSums) {
  // OpenFOAM GidaspowViscosity / GidaspowConductivity write the squares out term by term.
  for (double a : {0.01, 0.2, 0.5, 0.62}) {
    for (double e : {0.7, 0.9, 1.0}) {
      GranularMaterial m = paper_solids;
      m.restitution = e;
      const double theta = 0.003;
      const double g0 = carnahan_starling_g0(a, m.max_packing);
      const double rd = m.particle_density * m.particle_diameter;
      const double st = std::sqrt(theta), sp = std::sqrt(pi);
      const double mu = 0.8 * a * a * rd * g0 * (1 + e) * st / sp + (1.0 / 15.0) * st * sp * rd * g0 * (1 + e) * a * a +
                        (1.0 / 6.0) * st * sp * rd * a + (10.0 / 96.0) * st * sp * rd / ((1 + e) * g0);
      const double kappa = (2.0 * a * a * g0 * (1 + e) / sp + (9.0 / 8.0) * sp * g0 * 0.5 * (1 + e) * a * a +
                            (15.0 / 16.0) * sp * a + (25.0 / 64.0) * sp / ((1 + e) * g0)) * rd * st;
      EXPECT_NEAR(gidaspow_shear_viscosity(m, a, theta, g0) / mu, 1.0, 1e-13);
      EXPECT_NEAR(gidaspow_conductivity(m, a, theta, g0) / kappa, 1.0, 1e-13);
    }
  }
}

TEST(KineticTheory, JenkinsSavageDissipationEqualsLunWithoutDivergence) {
  const double a = 0.35, theta = 0.05, g0 = 3.0;
  EXPECT_NEAR(jenkins_savage_dissipation(paper_solids, a, theta, g0, 0.0) /
                  lun_dissipation(paper_solids, a, theta, g0, 0.0), 1.0, 1e-14);
  // Compression (div v < 0) adds 3 (1 - e^2) a^2 rho_s g0 Theta |div v|.
  const double div_v = -2.0;
  const double extra = 3.0 * (1.0 - 0.81) * a * a * 925.0 * g0 * theta * 2.0;
  EXPECT_NEAR(jenkins_savage_dissipation(paper_solids, a, theta, g0, div_v) -
                  lun_dissipation(paper_solids, a, theta, g0, div_v), extra, 1e-9 * extra);
}

TEST(KineticTheory, DragDampingIsThreeBetaTheta) {
  EXPECT_DOUBLE_EQ(drag_damping(2.0e4, 0.01), 600.0);
}

TEST(KineticTheory, PresetsAreCompleteAndChosenByName) {
  for (const auto& preset : kinetic_theory_presets) {
    const auto& c = preset.value;
    EXPECT_TRUE(c.radial_distribution && c.solids_pressure && c.bulk_viscosity && c.shear_viscosity &&
                c.conductivity && c.dissipation) << preset.name;
    const SolidsStress s = evaluate(c, paper_solids, 0.3, 0.01);
    EXPECT_GT(s.g0, 1.0);
    EXPECT_GT(s.pressure, 0.0);
    EXPECT_GT(s.shear_viscosity, 0.0);
    EXPECT_GT(s.conductivity, 0.0);
    EXPECT_GT(s.bulk_viscosity, 0.0);
    // the stress-only evaluation: the same numbers, no conductivity
    const SolidsStress t = evaluate_stress(c, paper_solids, 0.3, 0.01, s.g0);
    EXPECT_EQ(t.g0, s.g0);
    EXPECT_EQ(t.pressure, s.pressure);
    EXPECT_EQ(t.shear_viscosity, s.shear_viscosity);
    EXPECT_EQ(t.bulk_viscosity, s.bulk_viscosity);
    EXPECT_EQ(t.conductivity, 0.0);
  }
  EXPECT_EQ(kinetic_theory_preset("ma_ahmadi_gidaspow").radial_distribution, &ma_ahmadi_g0);
  EXPECT_EQ(kinetic_theory_preset("gidaspow").dissipation, &lun_dissipation);
  EXPECT_EQ(name_of(kinetic_theory_presets, kinetic_theory_preset("gidaspow")), "gidaspow");
  EXPECT_THROW(kinetic_theory_preset("goldschmidt"), Error);
}

TEST(KineticTheory, NegativeTemperatureAndNoSolidsGiveNumbersNotNaN) {
  for (const auto& preset : kinetic_theory_presets) {
    const SolidsStress s = evaluate(preset.value, paper_solids, 0.3, -1e-4);
    EXPECT_DOUBLE_EQ(s.pressure, 0.0);
    EXPECT_DOUBLE_EQ(s.shear_viscosity, 0.0);
    EXPECT_DOUBLE_EQ(s.conductivity, 0.0);
    EXPECT_DOUBLE_EQ(preset.value.dissipation(paper_solids, 0.3, -1e-4, 2.0, 1.0), 0.0);
    EXPECT_DOUBLE_EQ(homogeneous_granular_temperature_rate(preset.value, paper_solids, 0.0, 0.01), 0.0);
    EXPECT_NO_THROW(validate(preset.value));
  }
  KineticTheoryClosures incomplete = kinetic_theory_preset("gidaspow");
  incomplete.conductivity = nullptr;
  EXPECT_THROW(validate(incomplete), Error);
}

TEST(KineticTheory, ValidateRejectsUnphysicalMaterial) {
  EXPECT_NO_THROW(validate(paper_solids));
  for (auto bad : {GranularMaterial{-1.0, 1e-3, 0.9, 0.64}, GranularMaterial{925.0, 0.0, 0.9, 0.64},
                   GranularMaterial{925.0, 1e-3, 1.1, 0.64}, GranularMaterial{925.0, 1e-3, 0.0, 0.64},
                   GranularMaterial{925.0, 1e-3, 0.9, 1.0}, GranularMaterial{925.0, NAN, 0.9, 0.64}}) {
    try {
      validate(bad, "case.toml, [solids]");
      FAIL() << "expected an error";
    } catch (const Error& e) {
      EXPECT_EQ(e.where(), "case.toml, [solids]");
      EXPECT_FALSE(e.hint().empty());
      EXPECT_EQ(e.exit_code(), 2);
    }
  }
}

// Jenkins & Zhang (2002): e_eff = e - (pi/2) mu + (9/2) mu^2, by hand for the paper's DEM particles
// (e_n 0.97, mu 0.1): 0.97 - 0.1570796 + 0.045 = 0.8579204. The DEM's own cooling rate is the check
// against an answer not chosen here (tests/dem/slow_bulk.cpp).
TEST(KineticTheory, JenkinsZhangEffectiveRestitution) {
  EXPECT_NEAR(jenkins_zhang_effective_restitution(0.97, 0.1), 0.8579204, 1e-7);
  EXPECT_EQ(jenkins_zhang_effective_restitution(0.9, 0.0), 0.9);
  EXPECT_NEAR(jenkins_zhang_max_friction, std::numbers::pi / 18.0, 1e-16);
  // the expansion's minimum: rougher spheres must not come out more elastic
  const double at_min = jenkins_zhang_effective_restitution(0.97, jenkins_zhang_max_friction);
  EXPECT_LT(at_min, jenkins_zhang_effective_restitution(0.97, 0.17));
  for (double bad : {-0.01, 0.2, static_cast<double>(NAN)}) {
    try {
      jenkins_zhang_effective_restitution(0.97, bad, "case.toml:12, [solids] friction");
      FAIL() << "expected an error for mu = " << bad;
    } catch (const Error& e) {
      EXPECT_EQ(e.where(), "case.toml:12, [solids] friction");
      EXPECT_NE(std::string(e.what()).find("pi/18"), std::string::npos);
      EXPECT_FALSE(e.hint().empty());
    }
  }
}

TEST(KineticTheory, HaffTimeIsInfiniteForElasticParticles) {
  GranularMaterial elastic = paper_solids;
  elastic.restitution = 1.0;
  EXPECT_TRUE(std::isinf(haff_cooling_time(elastic, 0.3, 2.0, 0.01)));
  // a = 0.3 with Ma-Ahmadi g0: tau = 1e-3 sqrt(pi) / (4 * 0.19 * 0.3 * g0 * 0.1) = 0.0316442 s.
  const double g0 = ma_ahmadi_g0(0.3, 0.64);
  EXPECT_NEAR(haff_cooling_time(paper_solids, 0.3, g0, 0.01), 0.0316442, 1e-6);
}

}  // namespace
}  // namespace bedmix::closures
