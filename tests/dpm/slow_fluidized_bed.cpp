// A small fluidized bed, two-way coupled: the time-mean pressure drop over the bed equals the
// bed's weight (less buoyancy) per unit area (the momentum balance of a fluidized bed).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "core/constants.hpp"
#include "core/rng.hpp"
#include "coupled_settings.hpp"
#include "dpm/coupled_solver.hpp"
#include "fluid/gas.hpp"

namespace bedmix::dpm {
namespace {

// max_outer: the gas solver's outer iterations per step (1: the non-iterative projection step).
void check_fluidized_bed(int max_outer) {
  const double d = 1e-3, rho_p = 2500.0;
  const fluid::GasProperties gas{fluid::ideal_gas_density(1e5, 293.15), 1.8e-5};
  const Box box{{0, 0, 0}, {0.01, 0.01, 0.05}};
  const fluid::Grid grid = fluid::Grid::box(box, 4, 4, 20);
  const double u_mf = fluid::ergun_minimum_fluidization_velocity(gas, {d, rho_p, 0.4});
  const double superficial = 2.0 * u_mf;
  fluid::GasSolverSettings gs = test::gas_solver_settings(gas, max_outer);
  CouplingSettings cs = test::coupling_settings(gas);
  dem::SolverSettings ds;
  ds.domain.box = box;
  ds.particle_contact = {7.0, 0.9, 0.33, 0.1};
  ds.wall_contact = {7.0, 0.9, 0.33, 0.1};
  dem::ParticleStore store;
  Rng rng(9);
  std::int64_t id = 0;
  for (int k = 0; k < 12; ++k)
    for (int j = 0; j < 7; ++j)
      for (int i = 0; i < 7; ++i)
        store.add_sphere(id++, 0, {0.00125 * (i + 1), 0.00125 * (j + 1), 0.001 + 0.00125 * k},
                         {rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05), 0.0}, d, rho_p);
  const double mass = static_cast<double>(id) * rho_p * constants::pi * d * d * d / 6.0;
  const double area = 0.01 * 0.01;
  const double weight_per_area = mass * (1.0 - gas.density / rho_p) * constants::standard_gravity / area;
  CoupledSolver solver(grid, fluid::Boundaries::fluidized_bed(superficial), gs, cs,
                       dem::Solver(ds, std::move(store)), 4);
  const double dt = 2e-4;
  const int steps = 5000, average_from = 1500;  // 1 s, mean over the last 0.7 s
  double sum = 0.0;
  int samples = 0;
  const int top = grid.count(2) - 1;
  for (int n = 0; n < steps; ++n) {
    solver.step(dt);
    if (n < average_from) continue;
    // Plane averages of the pressure; the bottom one extrapolated to the distributor z = 0.
    double p0 = 0.0, p1 = 0.0, p_top = 0.0;
    fluid::for_each_cell(grid, [&](const fluid::Index3& c) {
      const double p = solver.gas_state().pressure(c);
      if (c[2] == 0) p0 += p;
      if (c[2] == 1) p1 += p;
      if (c[2] == top) p_top += p;
    });
    const double cells = grid.count(0) * grid.count(1);
    p0 /= cells;
    p1 /= cells;
    p_top /= cells;
    const double p_bottom = p0 - 0.5 * (p1 - p0);
    const double z_top = grid.cell_centre({0, 0, top}).z;
    sum += p_bottom - p_top - gas.density * constants::standard_gravity * z_top;
    ++samples;
  }
  const double mean = sum / samples;
  double mean_height = 0.0, max_height = 0.0;
  for (const Vec3& x : solver.dem().particles().x) {
    mean_height += x.z;
    max_height = std::max(max_height, x.z);
  }
  mean_height /= static_cast<double>(solver.dem().particles().size());
  std::printf("fluidized bed: mean particle height %.4f m (lattice start 0.0079 m), highest %.4f m\n", mean_height,
              max_height);
  std::printf("fluidized bed, %d outer iterations: U = %.3f m/s (2 u_mf Ergun), mean pressure drop %.2f Pa, bed weight per area %.2f Pa, "
              "deviation %.2f%%\n",
              max_outer, superficial, mean, weight_per_area, 100.0 * (mean / weight_per_area - 1.0));
  EXPECT_NEAR(mean / weight_per_area, 1.0, 0.03);
}

TEST(FluidizedBed, MeanPressureDropEqualsBedWeightPerArea) { check_fluidized_bed(10); }

// The cheap gas step of cases/paper/dpm.toml (numerics.max_outer_iterations = 1), same tolerance.
TEST(FluidizedBed, MeanPressureDropEqualsBedWeightPerAreaWithOneOuterIteration) { check_fluidized_bed(1); }

}  // namespace
}  // namespace bedmix::dpm
