// The gas solver with a porosity field and a drag source: a fixed bed's pressure drop against
// Ergun (1952), and the discrete continuity equation (1) with a porosity that changes in time.
#include <gtest/gtest.h>

#include <cmath>

#include "closures/drag.hpp"
#include "core/rng.hpp"
#include "fluid/gas.hpp"
#include "fluid/gas_solver.hpp"
#include "support/gas_flows.hpp"

namespace bedmix::fluid {
namespace {

// A fixed bed of 1 mm particles, eps = 0.4 below z = 0.03 m of a 0.06 m column, air at 1 bar and
// U = 0.2 m/s through a distributor at the bottom. The drag is evaluated from the gas velocity of
// the latest step with the Gidaspow (Ergun) law, as a coupled code would.
struct BedResult {
  double gradient = 0.0;  // -dp/dz in the bed, Pa/m
  double ergun = 0.0;
  double law = 0.0;  // beta U / eps^2 of the drag law used
};

BedResult fixed_bed(int dimension, closures::DragLaw law) {
  const double width = 0.01, height = 0.06, bed_top = 0.03, diameter = 1e-3, voidage = 0.4, superficial = 0.2;
  const Grid grid = dimension == 2 ? Grid::planar({{0, 0, 0}, {width, width, height}}, 4, 48)
                                   : Grid::box({{0, 0, 0}, {width, width, height}}, 4, 4, 48);
  Boundaries bc = Boundaries::fluidized_bed(superficial);
  bc.at(0, 0).kind = bc.at(0, 1).kind = BoundaryKind::free_slip_wall;
  bc.at(1, 0).kind = bc.at(1, 1).kind = BoundaryKind::free_slip_wall;
  const GasProperties gas{ideal_gas_density(1e5, 293.15), 1.8e-5};
  GasSolverSettings settings;
  settings.density = gas.density;
  settings.viscosity = gas.viscosity;
  settings.gravity = {0, 0, 0};  // Ergun's pressure drop is the frictional part
  settings.max_outer_iterations = 10;
  settings.outer_tolerance = 1e-10;
  GasSolver solver(grid, bc, settings);
  Field porosity = make_cell_field(grid, 1.0);
  for_each_cell(grid, [&](const Index3& c) {
    if (grid.cell_centre(c).z < bed_top) porosity(c) = voidage;
  });
  FaceField drag = make_face_field(grid, 0.0);
  GasState state = make_gas_state(grid);
  const PhaseCoupling coupling{&porosity, &porosity, &drag, nullptr};
  double t = 0.0;
  for (int n = 0; n < 400; ++n) {
    for (int a = 0; a < 3; ++a) {
      if (!grid.is_active(a)) continue;
      const Index3 e = unit_index(a);
      for_each_face(grid, a, 0, grid.count(a), [&](const Index3& f) {
        const Index3 below = f[static_cast<std::size_t>(a)] == 0 ? f : f - e;
        const Index3 above = f[static_cast<std::size_t>(a)] == grid.count(a) ? f - e : f;
        const double eps = 0.5 * (porosity(below) + porosity(above));
        drag[a](f) = eps < 1.0 ? closures::drag_coefficient(law, 1.0 - eps, gas.density, state.velocity[a](f),
                                                            gas.viscosity, diameter)
                               : 0.0;
      });
    }
    const StepReport r = solver.step(state, coupling, 1e-3, t);
    t = r.time;
  }
  BedResult result;
  // Between cell centres at z = 0.0056 and 0.0244 m (well inside the bed).
  const int k_lo = 4, k_hi = 19;
  const double dz = (k_hi - k_lo) * grid.h(2);
  result.gradient = (state.pressure({1, 0, k_lo}) - state.pressure({1, 0, k_hi})) / dz;
  result.ergun = ergun_pressure_gradient(gas, PackedBed{diameter, 925.0, voidage}, superficial);
  result.law = drag_pressure_gradient(law, gas, PackedBed{diameter, 925.0, voidage}, superficial);
  return result;
}

TEST(FixedBed, PressureDropMatchesErgunIn2D) {
  const BedResult r = fixed_bed(2, &closures::drag_gidaspow_1994);
  std::printf("fixed bed 2D: -dp/dz = %.2f Pa/m, Ergun %.2f Pa/m, deviation %.4f%%\n", r.gradient, r.ergun,
              100.0 * (r.gradient / r.ergun - 1.0));
  EXPECT_NEAR(r.gradient / r.ergun, 1.0, 0.02);
}

TEST(FixedBed, PressureDropMatchesErgunIn3D) {
  const BedResult r = fixed_bed(3, &closures::drag_gidaspow_1994);
  std::printf("fixed bed 3D: -dp/dz = %.2f Pa/m, Ergun %.2f Pa/m, deviation %.4f%%\n", r.gradient, r.ergun,
              100.0 * (r.gradient / r.ergun - 1.0));
  EXPECT_NEAR(r.gradient / r.ergun, 1.0, 0.02);
}

// With Beetstra drag the solver reproduces that law's packed-bed gradient beta U / eps^2, which is
// within 15% of Ergun (PHYSICS.md section 2).
TEST(FixedBed, BeetstraBedGivesItsOwnPressureDropNearErgun) {
  const BedResult r = fixed_bed(2, &closures::drag_beetstra_2007);
  std::printf("fixed bed 2D, Beetstra: -dp/dz = %.2f Pa/m, beta U/eps^2 %.2f, Ergun %.2f (%.2f%%)\n", r.gradient, r.law,
              r.ergun, 100.0 * (r.gradient / r.ergun - 1.0));
  EXPECT_NEAR(r.gradient / r.law, 1.0, 0.02);
  EXPECT_NEAR(r.gradient / r.ergun, 1.0, 0.15);
}

// Continuity (1) with eps changing in time: the corrected velocity satisfies
// sum_f eps_f u.n A + V d(eps)/dt = 0 in every cell to the pressure solver's tolerance.
void check_mass_conservation(const Grid& grid, PressureSolver pressure_solver = PressureSolver::automatic) {
  Boundaries bc = Boundaries::fluidized_bed(0.3);
  GasSolverSettings settings;
  settings.density = 1.19;
  settings.viscosity = 1.8e-5;
  settings.max_outer_iterations = 30;
  settings.outer_tolerance = 1e-8;
  settings.pressure_tolerance = 1e-10;
  settings.pressure_solver = pressure_solver;
  GasSolver solver(grid, bc, settings);
  GasState state = make_gas_state(grid);
  Rng rng(20261213);
  Field eps_old = make_cell_field(grid, 0.7);
  Field eps_new = make_cell_field(grid, 0.7);
  FaceField drag = make_face_field(grid, 0.0);
  for (int a = 0; a < 3; ++a)
    for (double& b : drag[a].values()) b = rng.uniform(0.0, 2e4);
  const double dt = 2e-5;
  double t = 0.0;
  for (int n = 0; n < 10; ++n) {
    eps_old = eps_new;
    for_each_cell(grid, [&](const Index3& c) {
      eps_new(c) = std::clamp(eps_old(c) + rng.uniform(-0.02, 0.02), 0.4, 1.0);
    });
    const PhaseCoupling coupling{&eps_old, &eps_new, &drag, nullptr};
    const StepReport report = solver.step(state, coupling, dt, t);
    t = report.time;
    EXPECT_TRUE(report.converged);
    const Field residual = solver.continuity_residual(state, coupling, dt);
    double rate_norm = 0.0, residual_norm = 0.0;
    for_each_cell(grid, [&](const Index3& c) {
      const double rate = grid.cell_volume() * (eps_new(c) - eps_old(c)) / dt;
      rate_norm += rate * rate;
      residual_norm += residual(c) * residual(c);
    });
    // The pressure solve leaves ||r|| <= tol ||rhs||; the rhs is dominated by V d(eps)/dt.
    EXPECT_LT(std::sqrt(residual_norm / rate_norm), 1e-8)
        << "step " << n << ", pressure iterations " << report.pressure_iterations << ", error " << report.pressure_error;
    EXPECT_LT(report.mass_residual, 1e-6) << "step " << n;
  }
}

TEST(MassConservation, TimeVaryingPorosity2D) {
  check_mass_conservation(Grid::planar({{0, 0, 0}, {0.025, 0.025, 0.15}}, 20, 120));
}

TEST(MassConservation, EveryPressureSolverReachesItsTolerance) {
  for (const auto& entry : pressure_solvers) {
    if (!pressure_solver_available(entry.value)) continue;  // pfmg, smg in a build without hypre
    SCOPED_TRACE(std::string(entry.name));
    check_mass_conservation(Grid::planar({{0, 0, 0}, {0.025, 0.025, 0.15}}, 8, 24), entry.value);
    check_mass_conservation(Grid::box({{0, 0, 0}, {0.025, 0.025, 0.15}}, 4, 4, 12), entry.value);
  }
}

TEST(MassConservation, TimeVaryingPorosity3D) {
  check_mass_conservation(Grid::box({{0, 0, 0}, {0.025, 0.025, 0.15}}, 10, 10, 60));
}

}  // namespace
}  // namespace bedmix::fluid

namespace bedmix::fluid {
namespace {

// A column closed at the bottom whose gas fraction falls uniformly at rate r (particles entering):
// continuity (1) gives the superficial gas velocity q(z) = eps u = r z, expelled through the outlet.
TEST(MassConservation, ShrinkingPorosityExpelsGasAsContinuityPredicts) {
  const double height = 0.1, rate = 0.5;  // d(eps)/dt = -0.5 1/s
  const Grid grid = Grid::planar({{0, 0, 0}, {0.02, 0.01, height}}, 4, 20);
  Boundaries bc;
  bc.at(0, 0).kind = bc.at(0, 1).kind = BoundaryKind::free_slip_wall;
  bc.at(2, 1).kind = BoundaryKind::pressure_outlet;
  GasSolverSettings settings;
  settings.gravity = {0, 0, 0};
  GasSolver solver(grid, bc, settings);
  GasState state = make_gas_state(grid);
  Field eps_old = make_cell_field(grid, 0.8);
  Field eps_new = make_cell_field(grid, 0.8);
  const double dt = 1e-3;
  double t = 0.0;
  for (int n = 0; n < 50; ++n) {
    eps_old = eps_new;
    for (double& e : eps_new.values()) e -= rate * dt;
    t = solver.step(state, {&eps_old, &eps_new}, dt, t).time;
    for_each_face(grid, 2, 0, 20, [&](const Index3& f) {
      const double z = f[2] * grid.h(2);
      ASSERT_NEAR(eps_new({f[0], 0, std::min(f[2], 19)}) * state.velocity[2](f), rate * z, 1e-10) << "step " << n;
    });
  }
}

}  // namespace
}  // namespace bedmix::fluid
