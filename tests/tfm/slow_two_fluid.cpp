// Long two-fluid checks: a fluidized bed's time-averaged pressure drop equals the bed weight per
// area (a 20 x 60 free-slip bed, and the paper's bubbling bed as shipped); the minimum fluidization
// velocity from a velocity ramp against Ergun (1952) at 1 and 64 bar.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "closures/drag.hpp"
#include "core/box.hpp"
#include "fluid/gas.hpp"
#include "config/case_file.hpp"
#include "sim/tfm_case.hpp"
#include "tfm/tfm_case.hpp"
#include "tfm/two_fluid.hpp"

namespace bedmix::tfm {
namespace {

using sim::read_tfm_case;

constexpr double g = constants::standard_gravity;

// Bed weight less buoyancy per area, Pa.
double weight_per_area(const TwoFluidSolver& solver, const TwoFluidState& st) {
  const auto& grid = solver.grid();
  const double area = grid.h(0) * grid.cells[0] * grid.h(1) * grid.cells[1];
  const auto& s = solver.settings();
  return solver.solids_volume(st) * (s.solids.particle_density - s.gas_density) * g / area;
}

TEST(TwoFluidSlow, FluidizedBedPressureDropEqualsBedWeight) {
  TwoFluidSettings s;
  s.gas_density = fluid::ideal_gas_density(2e5, 293.15);
  s.wall = WallSlip::free_slip;  // walls that carry no weight
  const double umf = fluid::ergun_minimum_fluidization_velocity({s.gas_density, s.gas_viscosity}, {1e-3, 925.0, 0.4});
  s.superficial_velocity = umf + 0.177;
  const double height = 0.075;
  const auto grid = fluid::Grid::planar(Box{{0, 0, 0}, {0.025, 1e-3, height}}, 20, 60);
  TwoFluidSolver solver(grid, s);
  TwoFluidState st = solver.initial_bed(0.025, 0.58, 0.0, 1e-4, 0.02, 7);  // random packing breaks the symmetry
  const double v0 = solver.solids_volume(st);
  solver.advance_to(st, 0.1);
  double sum = 0.0, lo = 1e30, hi = -1e30;
  int n = 0;
  // Averaged over 0.9 s: the packed start heaves the bed with a period of about 0.2 s, and the
  // running mean is still settling after it (measured: +4.9 % of the weight over 0.1-0.4 s, +3.1 %
  // to 0.5 s, +2.0 % to 1 s), so a window of one or two heaves is no time average.
  while (st.time < 1.0) {
    solver.step(st);
    const double dp = solver.pressure_drop(st) - s.gas_density * g * height;
    sum += dp;
    lo = std::min(lo, dp);
    hi = std::max(hi, dp);
    ++n;
  }
  const double mean = sum / n, w = weight_per_area(solver, st);
  std::printf("2 bar, free slip: mean pressure drop %.2f Pa (min %.2f, max %.2f) vs weight %.2f Pa: %.2f %%; mass change %.3g\n",
              mean, lo, hi, w, 100.0 * (mean / w - 1.0), solver.solids_volume(st) / v0 - 1.0);
  EXPECT_NEAR(mean, w, 0.03 * w);
  EXPECT_NEAR(solver.solids_volume(st), v0, 1e-9 * v0);
}

// u_mf from a slow velocity ramp, as in experiments: the intersection of a straight line through
// the packed branch (dp proportional to U, pressure drops below 60 % of the weight) with the
// weight. Compared with Ergun's u_mf at the voidage the packed bed actually has (Gidaspow's drag is
// Ergun in the dense branch; the bed's own voidage is set by the frictional pressure, not chosen).
TEST(TwoFluidSlow, MinimumFluidizationFromAVelocityRampMatchesErgun) {
  for (double bar : {1.0, 64.0}) {
    TwoFluidSettings s;
    s.gas_density = fluid::ideal_gas_density(bar * constants::bar, 293.15);
    s.drag = closures::drag_law("gidaspow_1994");
    s.time_step = 1e-4;
    const fluid::GasProperties gas{s.gas_density, s.gas_viscosity};
    const double umf_04 = fluid::ergun_minimum_fluidization_velocity(gas, {1e-3, 925.0, 0.4});
    const double height = 0.05;
    const auto grid = fluid::Grid::planar(Box{{0, 0, 0}, {0.01, 1e-3, height}}, 8, 40);
    s.superficial_velocity = 0.2 * umf_04;
    TwoFluidSolver solver(grid, s);
    TwoFluidState st = solver.initial_bed(0.025, 0.58);
    solver.advance_to(st, 0.05);
    // the packed bed's mean voidage over the cells that hold solids
    double es_sum = 0.0;
    int cells = 0;
    for (double e : st.solids_fraction)
      if (e > 0.3) {
        es_sum += e;
        ++cells;
      }
    const double voidage = 1.0 - es_sum / cells;
    const double w = weight_per_area(solver, st);
    std::vector<std::pair<double, double>> packed;  // (U, dp)
    const double ramp_time = 1.0, u_end = 2.0 * umf_04;
    const double t0 = st.time;
    double u = s.superficial_velocity;
    while (u < u_end) {
      u = 0.2 * umf_04 + (u_end - 0.2 * umf_04) * (st.time - t0) / ramp_time;
      solver.set_superficial_velocity(u);
      solver.step(st);
      const double dp = solver.pressure_drop(st) - s.gas_density * g * height;
      if (dp < 0.6 * w) packed.emplace_back(u, dp);
    }
    // least-squares slope through the origin of the packed branch (Darcy-like at low Re; the
    // inertial term enters at 64 bar, so fit dp = a U + b U^2)
    double s11 = 0, s12 = 0, s22 = 0, r1 = 0, r2 = 0;
    for (auto [uu, dp] : packed) {
      s11 += uu * uu;
      s12 += uu * uu * uu;
      s22 += uu * uu * uu * uu;
      r1 += uu * dp;
      r2 += uu * uu * dp;
    }
    const double det = s11 * s22 - s12 * s12;
    const double a = (r1 * s22 - r2 * s12) / det, b = (s11 * r2 - s12 * r1) / det;
    const double umf_ramp = b > 1e-12 ? (-a + std::sqrt(a * a + 4.0 * b * w)) / (2.0 * b) : w / a;
    const double umf_ergun = fluid::ergun_minimum_fluidization_velocity(gas, {1e-3, 925.0, voidage});
    std::printf("%g bar: packed voidage %.4f, u_mf from the ramp %.4f m/s, Ergun at that voidage %.4f m/s (%.1f %%), Ergun at 0.4: %.4f\n",
                bar, voidage, umf_ramp, umf_ergun, 100.0 * (umf_ramp / umf_ergun - 1.0), umf_04);
    EXPECT_NEAR(umf_ramp, umf_ergun, 0.15 * umf_ergun);
  }
}

// The paper's bed as shipped (cases/paper/tfm.toml, 2 bar, no-slip walls) bubbles: voids (cells
// with eps_s < 0.2 in rows whose mean is >= 0.3) appear in the bed, the pressure drop fluctuates,
// and its average over 0.3-1.0 s equals the weight less buoyancy per area within 3 % (issue 5).
// The case starts from the packed static bed (since 2026-12-22): the start-up bubble lifts the bed
// and it falls back within the first 0.2-0.3 s, so the mean starts after that (over 0.1-0.5 s it
// is 3.1 % below the weight; over 0.5-2 s of a 2 s run 2.5 %, as from the fluidized start; the
// rest is presumably carried by the no-slip walls, along which the solids fall: not measured).
TEST(TwoFluidSlow, PaperBedBubblesAndCarriesItsWeight) {
  auto file = config::CaseFile::from_file(std::string(BEDMIX_SOURCE_DIR) + "/cases/paper/tfm.toml");
  const TfmCase c = read_tfm_case(file.root());
  file.check_unused();
  TwoFluidSolver solver(c.grid, c.settings);
  TwoFluidState st = solver.initial_bed(c.bed_height, c.bed_solids_fraction, 0.0, c.initial_granular_temperature,
                                        c.initial_perturbation, c.initial_seed);
  const double v0 = solver.solids_volume(st);
  const double height = c.grid.h(2) * c.grid.cells[2];
  const int nx = c.grid.cells[0], nz = c.grid.cells[2];
  auto void_cells = [&]() {
    int voids = 0;
    for (int k = 0; k < nz; ++k) {
      double mean = 0.0;
      for (int i = 0; i < nx; ++i) mean += st.solids_fraction[static_cast<std::size_t>(i + nx * k)];
      if (mean / nx < 0.3) continue;
      for (int i = 0; i < nx; ++i) voids += st.solids_fraction[static_cast<std::size_t>(i + nx * k)] < 0.2;
    }
    return voids;
  };
  solver.advance_to(st, 0.3);
  double sum = 0.0, sum2 = 0.0;
  int n = 0, samples_with_voids = 0, samples = 0;
  double next = 0.3;
  while (st.time < 1.0) {
    solver.step(st);
    const double dp = solver.pressure_drop(st) - c.settings.gas_density * g * height;
    sum += dp;
    sum2 += dp * dp;
    ++n;
    if (st.time >= next) {
      ++samples;
      samples_with_voids += void_cells() > 0;
      next += 0.01;
    }
  }
  const double mean = sum / n, sd = std::sqrt(std::max(sum2 / n - mean * mean, 0.0)), w = weight_per_area(solver, st);
  std::printf("paper bed, 2 bar: mean pressure drop %.2f Pa (sd %.2f) vs weight %.2f Pa: %.2f %%; samples with voids %d of %d; "
              "mass change %.3g\n",
              mean, sd, w, 100.0 * (mean / w - 1.0), samples_with_voids, samples, solver.solids_volume(st) / v0 - 1.0);
  EXPECT_NEAR(mean, w, 0.03 * w);
  EXPECT_GT(sd, 0.03 * w);                      // a bubbling bed's pressure drop fluctuates
  EXPECT_GE(samples_with_voids, samples / 4);   // voids in the dense bed in at least a quarter of the samples
  EXPECT_NEAR(solver.solids_volume(st), v0, 1e-9 * v0);
}

}  // namespace
}  // namespace bedmix::tfm
