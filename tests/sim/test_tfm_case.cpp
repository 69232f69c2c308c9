// The TFM case reader: the paper's case file, the pressure override, unknown keys, bad names.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "config/case_file.hpp"
#include "core/error.hpp"
#include "fluid/gas.hpp"
#include "sim/tfm_case.hpp"

namespace bedmix::tfm {
namespace {

using sim::read_tfm_case;

const std::string paper_case = std::string(BEDMIX_SOURCE_DIR) + "/cases/paper/tfm.toml";

TEST(TfmCase, ReadsThePaperBed) {
  auto file = config::CaseFile::from_file(paper_case);
  const TfmCase c = read_tfm_case(file.root());
  file.check_unused();
  EXPECT_EQ(c.grid.dimension, 2);
  EXPECT_EQ(c.grid.cells[0], 20);
  EXPECT_EQ(c.grid.cells[2], 120);
  EXPECT_NEAR(c.grid.h(0), 1.25e-3, 1e-15);
  EXPECT_NEAR(c.grid.h(2), 1.25e-3, 1e-15);
  EXPECT_DOUBLE_EQ(c.settings.time_step, 2e-5);
  EXPECT_DOUBLE_EQ(c.pressure, 2e5);
  // u = u_mf(Ergun, eps 0.4) + 0.177; PHYSICS.md table: u_mf(2 bar) = 0.226 m/s
  EXPECT_NEAR(c.settings.superficial_velocity, 0.226 + 0.177, 0.0015);
  EXPECT_NEAR(c.settings.gas_density, 2.38, 0.01);
  EXPECT_EQ(c.settings.wall, WallSlip::no_slip);
  // the tracers the initial bed holds over a square cross-section: 17,905 (0.025 m at 0.6) times
  // 0.58 / 0.6 (the paper's static bed, 0.025 m packed at 0.58)
  EXPECT_DOUBLE_EQ(c.bed_height, 0.025);
  EXPECT_DOUBLE_EQ(c.bed_solids_fraction, 0.58);
  EXPECT_NEAR(static_cast<double>(c.tracer_count), 17905.0 * 0.58 / 0.6, 2.0);
  EXPECT_EQ(c.settings.fraction_scheme, FractionScheme::superbee);
}

TEST(TfmCase, FractionSchemeIsACaseKey) {
  auto file = config::CaseFile::from_file(paper_case);
  file.set("numerics.fraction_scheme=\"van_leer\"");
  EXPECT_EQ(read_tfm_case(file.root()).settings.fraction_scheme, FractionScheme::van_leer);
  file.set("numerics.fraction_scheme=\"upwind\"");
  EXPECT_EQ(read_tfm_case(file.root()).settings.fraction_scheme, FractionScheme::upwind);
}

// gas.excess_velocity is above the u_mf of the case's own gravity: on Mars (3.71 m/s2) Ergun's
// u_mf is that of a bed weighing 3.71 / 9.80665 as much.
TEST(TfmCase, ExcessVelocityIsAboveTheUmfOfTheCasesGravity) {
  auto file = config::CaseFile::from_file(paper_case);
  file.set("gravity.g=[0.0, 0.0, -3.71]");
  const TfmCase c = read_tfm_case(file.root());
  const fluid::GasProperties gas{c.settings.gas_density, c.settings.gas_viscosity};
  const fluid::PackedBed bed{1e-3, 925.0, 0.4};
  EXPECT_DOUBLE_EQ(c.settings.superficial_velocity, fluid::ergun_minimum_fluidization_velocity(gas, bed, 3.71) + 0.177);
  EXPECT_LT(c.settings.superficial_velocity, fluid::ergun_minimum_fluidization_velocity(gas, bed) + 0.177 - 0.05);
}

TEST(TfmCase, LinearSolverIsACaseKey) {
  auto file = config::CaseFile::from_file(paper_case);
  EXPECT_EQ(read_tfm_case(file.root()).settings.linear_solver, TfmLinearSolver::automatic);
  file.set("numerics.linear_solver=\"iterative\"");
  file.set("numerics.linear_tolerance=1e-8");
  const TfmCase c = read_tfm_case(file.root());
  EXPECT_EQ(c.settings.linear_solver, TfmLinearSolver::iterative);
  EXPECT_DOUBLE_EQ(c.settings.linear_tolerance, 1e-8);
  file.set("numerics.linear_solver=\"multigrid_please\"");
  EXPECT_THROW(read_tfm_case(file.root()), Error);
}

TEST(TfmCase, KineticTheoryPresetIsChosenByName) {
  auto file = config::CaseFile::from_file(paper_case);
  file.set("kinetic_theory.preset=\"nieuwland\"");
  const TfmCase c = read_tfm_case(file.root());
  EXPECT_EQ(c.settings.kinetic_theory, closures::kinetic_theory_preset("nieuwland"));
  EXPECT_EQ(c.settings.kinetic_theory.shear_viscosity, &closures::nieuwland_shear_viscosity);
  EXPECT_EQ(c.settings.kinetic_theory.conductivity, &closures::nieuwland_conductivity);
}

// contact.friction: the kinetic theory takes the Jenkins-Zhang effective restitution of the normal one.
TEST(TfmCase, ParticleFrictionGivesTheEffectiveRestitution) {
  auto file = config::CaseFile::from_file(paper_case);
  file.set("contact.restitution=0.97");
  file.set("contact.friction=0.1");
  EXPECT_NEAR(read_tfm_case(file.root()).settings.solids.restitution, 0.8579204, 1e-7);
  file.set("contact.friction=0.0");
  EXPECT_EQ(read_tfm_case(file.root()).settings.solids.restitution, 0.97);
  file.set("contact.friction=0.3");
  try {
    read_tfm_case(file.root());
    FAIL() << "expected an input error";
  } catch (const Error& e) {
    EXPECT_NE(e.where().find("friction"), std::string::npos) << e.where();
  }
}

TEST(TfmCase, PressureOverrideChangesDensityAndVelocity) {
  auto file = config::CaseFile::from_file(paper_case);
  file.set("gas.pressure=6.4e6");
  const TfmCase c = read_tfm_case(file.root());
  EXPECT_NEAR(c.settings.gas_density, 76.1, 0.2);
  EXPECT_NEAR(c.settings.superficial_velocity, 0.057 + 0.177, 0.0015);
}

TEST(TfmCase, UnknownKeysAndNamesAreInputErrors) {
  auto file = config::CaseFile::from_file(paper_case);
  file.set("solids.restitusion=0.8");
  read_tfm_case(file.root());
  EXPECT_THROW(file.check_unused(), Error);

  auto bad = config::CaseFile::from_file(paper_case);
  bad.set("kinetic_theory.preset=\"goldschmidt\"");
  try {
    read_tfm_case(bad.root());
    FAIL() << "an unknown preset was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::input);
    EXPECT_NE(std::string(e.what()).find("ma_ahmadi_gidaspow"), std::string::npos) << e.what();
  }
  auto scheme = config::CaseFile::from_file(paper_case);
  scheme.set("numerics.fraction_scheme=\"superbe\"");
  try {
    read_tfm_case(scheme.root());
    FAIL() << "an unknown volume fraction scheme was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::input);
    EXPECT_NE(std::string(e.what()).find("superbee"), std::string::npos) << e.what();
  }
  auto packing = config::CaseFile::from_file(paper_case);
  packing.set("solids.bed_solids_fraction=0.7");
  EXPECT_THROW(read_tfm_case(packing.root()), Error);
}

}  // namespace
}  // namespace bedmix::tfm
