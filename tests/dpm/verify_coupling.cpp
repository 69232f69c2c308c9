// Physics checks of the CFD-DEM coupling: a single particle's terminal velocity against its drag
// law, a fixed bed's pressure drop against Ergun (1952), and the momentum exchanged in a coupled
// run of a small bed (Newton's third law on the grid).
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

constexpr double pi = constants::pi;

// The slip speed at which the drag of `law` (at solids fraction phi) carries the particle's
// weight less buoyancy: m g (1 - rho_g / rho_p) = V beta / phi * w, by bisection.
double terminal_slip(closures::DragLaw law, double phi, double d, double rho_p, const fluid::GasProperties& gas,
                     double g) {
  const double volume = pi * d * d * d / 6.0;
  const double weight = volume * (rho_p - gas.density) * g;
  double lo = 0.0, hi = 100.0;
  for (int it = 0; it < 200; ++it) {
    const double w = 0.5 * (lo + hi);
    const double drag = volume * closures::drag_coefficient(law, phi, gas.density, w, gas.viscosity, d) / phi * w;
    (drag > weight ? hi : lo) = w;
  }
  return 0.5 * (lo + hi);
}

struct FallResult {
  double slip = 0.0;      // -(v - u) . z at the particle, m/s
  double expected = 0.0;  // terminal slip of the law at the particle's porosity
  double change = 0.0;    // relative change of the slip over the last 10% of the run
  Vec3 exchange_error{};  // largest |drag on particles - gas sink| over the steps, N
};

// A 60 um glass sphere (2500 kg/m3) dropped from rest near the top of a closed 2 cm x 10 cm air
// column (2 mm cells), gas and particle two-way coupled.
// max_outer: the gas solver's outer iterations per step (1: the non-iterative projection step).
FallResult single_particle_fall(int dimension, int max_outer) {
  const double d = 60e-6, rho_p = 2500.0;
  const fluid::GasProperties gas{fluid::ideal_gas_density(1e5, 293.15), 1.8e-5};
  const Box box{{0, 0, 0}, {0.02, dimension == 2 ? 0.002 : 0.02, 0.1}};
  const fluid::Grid grid = dimension == 2 ? fluid::Grid::planar(box, 10, 50) : fluid::Grid::box(box, 10, 10, 50);
  fluid::GasSolverSettings gs = test::gas_solver_settings(gas, max_outer);
  CouplingSettings cs = test::coupling_settings(gas);
  dem::SolverSettings ds;
  ds.domain.box = box;
  ds.particle_contact = {0.01, 0.9, 0.4, 0.3};
  ds.wall_contact = {0.01, 0.9, 0.4, 0.3};
  dem::ParticleStore store;
  store.add_sphere(0, 0, {0.0103, 0.5 * box.upper.y + 1e-4, 0.095}, {}, d, rho_p);
  CoupledSolver solver(grid, fluid::Boundaries::closed_box(), gs, cs, dem::Solver(ds, std::move(store)), 10);
  const double dt = 5e-4;
  const int steps = 500;  // 0.25 s, about 10 particle relaxation times
  FallResult r;
  double slip_at_90 = 0.0;
  for (int n = 0; n < steps; ++n) {
    const CoupledStepReport rep = solver.step(dt);
    for (std::size_t a = 0; a < 3; ++a)
      r.exchange_error[a] = std::max(r.exchange_error[a], std::abs(rep.drag_on_particles[a] - rep.gas_drag_sink[a]));
    const dem::ParticleStore& p = solver.dem().particles();
    const Vec3 u = interpolate_velocity(grid, solver.boundaries(), solver.gas_state().velocity, p.x[0]);
    const double slip = u.z - p.v[0].z;
    if (n == steps * 9 / 10) slip_at_90 = slip;
    r.slip = slip;
  }
  const double eps = solver.particle_coupling().porosity[0];
  r.expected = terminal_slip(closures::drag_law(cs.drag), 1.0 - eps, d, rho_p, gas, constants::standard_gravity);
  r.change = std::abs(r.slip / slip_at_90 - 1.0);
  return r;
}

void check_fall(int max_outer) {
  for (int dim : {2, 3}) {
    const FallResult r = single_particle_fall(dim, max_outer);
    std::printf("single particle %dD, %d outer iterations: slip %.6f m/s, terminal slip of beetstra_2007 %.6f m/s, deviation %.4f%%, "
                "last-10%% change %.2e, max exchange mismatch (%.2e, %.2e, %.2e) N\n",
                dim, max_outer, r.slip, r.expected, 100.0 * (r.slip / r.expected - 1.0), r.change, r.exchange_error.x,
                r.exchange_error.y, r.exchange_error.z);
    EXPECT_NEAR(r.slip / r.expected, 1.0, 0.01) << dim;
    EXPECT_LT(r.change, 1e-3) << dim;
  }
}

TEST(SingleParticle, ReachesTheTerminalVelocityOfItsDragLaw) { check_fall(10); }

// The cheap gas step of cases/paper/dpm.toml (numerics.max_outer_iterations = 1) under the same tolerances.
TEST(SingleParticle, ReachesTheTerminalVelocityWithOneOuterIteration) { check_fall(1); }

// A fixed bed of 1 mm spheres on a simple cubic lattice (eps = 1 - pi/6) filling the lower half
// of a 1 cm x 1 cm x 4 cm column, air at 1 bar through the distributor at half of u_mf. The
// particles are held (v = 0, no DEM); the drag comes from the particles through the kernels.
struct BedDrop {
  double gradient = 0.0;  // -dp/dz inside the bed, Pa/m
  double ergun = 0.0;
};

BedDrop fixed_bed(closures::DragModel model, int max_outer) {
  const double d = 1e-3, spacing = 1e-3, rho_p = 2500.0, bed_top = 0.02;
  const fluid::GasProperties gas{fluid::ideal_gas_density(1e5, 293.15), 1.8e-5};
  const Box box{{0, 0, 0}, {0.01, 0.01, 0.04}};
  const fluid::Grid grid = fluid::Grid::box(box, 5, 5, 20);
  const double voidage = 1.0 - pi / 6.0;
  const fluid::PackedBed bed{d, rho_p, voidage};
  const double superficial = 0.5 * fluid::ergun_minimum_fluidization_velocity(gas, bed);
  fluid::Boundaries bc = fluid::Boundaries::fluidized_bed(superficial);
  for (int a = 0; a < 2; ++a) bc.at(a, 0).kind = bc.at(a, 1).kind = fluid::BoundaryKind::free_slip_wall;
  dem::ParticleStore particles;
  std::int64_t id = 0;
  for (double z = 0.5 * spacing; z < bed_top; z += spacing)
    for (double y = 0.5 * spacing; y < 0.01; y += spacing)
      for (double x = 0.5 * spacing; x < 0.01; x += spacing) particles.add_sphere(id++, 0, {x, y, z}, {}, d, rho_p);
  fluid::GasSolverSettings gs;
  gs.density = gas.density;
  gs.viscosity = gas.viscosity;
  gs.gravity = {0, 0, 0};  // Ergun's pressure drop is the frictional part
  gs.max_outer_iterations = max_outer;
  gs.outer_tolerance = 1e-10;
  fluid::GasSolver solver(grid, bc, gs);
  CouplingSettings cs = test::coupling_settings(gas);
  cs.drag = model;
  const fluid::Field eps = map_porosity(grid, bc, particles, cs.porosity_floor);
  fluid::GasState state = fluid::make_gas_state(grid);
  double t = 0.0;
  for (int n = 0; n < 300; ++n) {
    const DragFields f = map_drag(grid, bc, particles, eps, state.velocity, {}, {}, 0.0, cs, gas);
    const fluid::PhaseCoupling coupling{&eps, &eps, &f.drag, &f.drag_times_solids_velocity};
    solver.step(state, coupling, 1e-3, t);
    t += 1e-3;
  }
  // Pressure difference between cell centres at z = 5 mm and 15 mm (cells 2 and 7), mid column.
  const double dz = grid.cell_centre({2, 2, 7}).z - grid.cell_centre({2, 2, 2}).z;
  BedDrop r;
  r.gradient = (state.pressure({2, 2, 2}) - state.pressure({2, 2, 7})) / dz;
  r.ergun = fluid::ergun_pressure_gradient(gas, bed, superficial);
  return r;
}

void check_fixed_bed(int max_outer) {
  for (const auto model : {closures::DragModel::ergun, closures::DragModel::beetstra_2007}) {
    const BedDrop r = fixed_bed(model, max_outer);
    std::printf("fixed bed (%s), %d outer iterations: -dp/dz = %.1f Pa/m, Ergun %.1f Pa/m, deviation %.2f%%\n",
                model == closures::DragModel::ergun ? "ergun" : "beetstra_2007", max_outer, r.gradient, r.ergun,
                100.0 * (r.gradient / r.ergun - 1.0));
    EXPECT_NEAR(r.gradient / r.ergun, 1.0, 0.10);
  }
}

TEST(FixedBed, PressureDropFromMappedParticlesMatchesErgun) { check_fixed_bed(10); }

TEST(FixedBed, PressureDropMatchesErgunWithOneOuterIteration) { check_fixed_bed(1); }

// 392 particles falling onto the distributor through an upward gas flow, two-way coupled: every
// step the drag the particles receive equals minus the gas sink to round-off.
TEST(CoupledRun, MomentumExchangedBalancesToRoundOff) {
  const fluid::GasProperties gas{fluid::ideal_gas_density(1e5, 293.15), 1.8e-5};
  const Box box{{0, 0, 0}, {0.01, 0.01, 0.03}};
  const fluid::Grid grid = fluid::Grid::box(box, 4, 4, 12);
  fluid::GasSolverSettings gs = test::gas_solver_settings(gas, 8);
  CouplingSettings cs = test::coupling_settings(gas);
  dem::SolverSettings ds;
  ds.domain.box = box;
  ds.particle_contact = {7.0, 0.9, 0.4, 0.3};
  ds.wall_contact = {7.0, 0.9, 0.4, 0.3};
  ds.sort_every = 1;  // the DEM reorders its particles at every list build
  dem::ParticleStore store;
  Rng rng(5);  // a loose lattice (no overlaps) with random velocities
  std::int64_t id = 0;
  for (int k = 0; k < 8; ++k)
    for (int j = 0; j < 7; ++j)
      for (int i = 0; i < 7; ++i)
        store.add_sphere(id++, 0, {0.00125 * (i + 1), 0.00125 * (j + 1), 0.004 + 0.0015 * k},
                         {rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05), rng.uniform(-0.1, 0.0)}, 1e-3, 2500.0);
  CoupledSolver solver(grid, fluid::Boundaries::fluidized_bed(0.3), gs, cs, dem::Solver(ds, std::move(store)), 20);
  double worst = 0.0;
  Vec3 total_particles{}, total_gas{};
  int reorders = 0;
  for (int n = 0; n < 40; ++n) {
    const std::vector<std::int64_t> ids = solver.dem().particles().id;
    const CoupledStepReport r = solver.step(2e-4);
    // The forces kept for the next step's prediction follow the particles when the DEM reorders.
    const dem::ParticleStore& p = solver.dem().particles();
    reorders += ids != p.id ? 1 : 0;
    for (std::size_t k = 0; k < p.size(); ++k)
      ASSERT_EQ(norm(solver.drag_forces()[k] + solver.pressure_forces()[k] - p.external_force[k]), 0.0) << n << " " << k;
    double scale = 0.0;
    for (const Vec3& f : solver.drag_forces()) scale += norm(f);
    ASSERT_GT(scale, 0.0);
    worst = std::max(worst, norm(r.drag_on_particles - r.gas_drag_sink) / scale);
    total_particles += 2e-4 * r.drag_on_particles;
    total_gas += 2e-4 * r.gas_drag_sink;
  }
  std::printf("coupled run: largest |sum drag - sink| / sum |drag| = %.2e; impulse to particles (%.3e, %.3e, %.3e), "
              "from gas (%.3e, %.3e, %.3e) N s\n",
              worst, total_particles.x, total_particles.y, total_particles.z, total_gas.x, total_gas.y, total_gas.z);
  EXPECT_LT(worst, 1e-12);
  EXPECT_GT(reorders, 0) << "the check above needs the DEM to have reordered its particles";
}

}  // namespace
}  // namespace bedmix::dpm
