// Grid layout, ghost fills and the gas solver's refusals (bad input, divergence).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/rng.hpp"
#include "fluid/gas_solver.hpp"

namespace bedmix::fluid {
namespace {

std::string message_of(auto&& f, ErrorKind* kind = nullptr) {
  try {
    f();
  } catch (const Error& e) {
    if (kind) *kind = e.kind();
    return e.what();
  }
  return "(no error)";
}

TEST(Grid, PlanarAndBoxLayouts) {
  const Grid g = Grid::planar({{0, 0, 0}, {0.025, 0.01, 0.15}}, 20, 120);
  EXPECT_EQ(g.dimension, 2);
  EXPECT_DOUBLE_EQ(g.h(0), 0.00125);
  EXPECT_DOUBLE_EQ(g.h(2), 0.00125);
  EXPECT_DOUBLE_EQ(g.cell_volume(), 0.00125 * 0.00125 * 0.01);
  EXPECT_EQ(g.cell_count(), 2400u);
  const Layout cells = cell_layout(g);
  EXPECT_EQ(cells.lo, (Index3{-2, 0, -2}));
  EXPECT_EQ(cells.hi, (Index3{22, 1, 122}));
  const Layout wz = face_layout(g, 2);
  EXPECT_EQ(wz.hi, (Index3{22, 1, 123}));
  EXPECT_EQ(wz.index({21, 0, 122}) + 1, static_cast<std::ptrdiff_t>(wz.size()));
  const Grid b = Grid::box({{0, 0, 0}, {1, 2, 3}}, 10, 20, 30);
  EXPECT_DOUBLE_EQ(b.face_area(1), 0.1 * 0.1);
  const Vec3 f = b.face_centre(0, {0, 0, 0});
  EXPECT_DOUBLE_EQ(f.x, 0.0);
  EXPECT_DOUBLE_EQ(f.y, 0.05);
  EXPECT_THROW(Grid::box({{0, 0, 0}, {1, 1, 1}}, 0, 1, 1), Error);
}

TEST(Boundaries, GhostsMirrorWallsAndWrapPeriodicAxes) {
  const Grid g = Grid::planar({{0, 0, 0}, {1, 1, 1}}, 4, 4);
  Boundaries bc = Boundaries::closed_box();
  bc.at(0, 0).kind = bc.at(0, 1).kind = BoundaryKind::periodic;
  bc.at(2, 1).velocity = {2.0, 0, 0};  // moving lid
  FaceField u = make_face_field(g);
  for_each_face(g, 0, 0, 3, [&](const Index3& f) { u[0](f) = 1.0 + f[0] + 10.0 * f[2]; });
  const Field eps = make_cell_field(g, 1.0);
  fill_velocity_ghosts(g, bc, eps.view(), u);
  EXPECT_DOUBLE_EQ(u[0]({4, 0, 1}), u[0]({0, 0, 1}));    // the periodic duplicate face
  EXPECT_DOUBLE_EQ(u[0]({-1, 0, 1}), u[0]({3, 0, 1}));   // wrapped ghost
  EXPECT_DOUBLE_EQ(u[0]({1, 0, -1}), -u[0]({1, 0, 0}));  // no-slip: zero on the wall
  EXPECT_DOUBLE_EQ(u[0]({1, 0, 4}), 4.0 - u[0]({1, 0, 3}));  // lid speed 2 on the wall plane
  EXPECT_EQ(unknown_face_range(g, bc, 0), (std::array<int, 2>{0, 3}));
  EXPECT_EQ(unknown_face_range(g, bc, 2), (std::array<int, 2>{1, 3}));
  Boundaries bed = Boundaries::fluidized_bed(0.3);
  Field porosity = make_cell_field(g, 0.5);
  fill_velocity_ghosts(g, bed, porosity.view(), u);
  EXPECT_DOUBLE_EQ(u[2]({2, 0, 0}), 0.6);  // interstitial = superficial / eps at the distributor
  EXPECT_EQ(unknown_face_range(g, bed, 2), (std::array<int, 2>{1, 4}));
  Boundaries half;
  half.at(0, 0).kind = BoundaryKind::periodic;
  EXPECT_THROW(half.validate(g), Error);
}

constexpr Box bed_box{{0, 0, 0}, {0.025, 0.01, 0.15}};

struct Bed {
  Grid grid = Grid::planar(bed_box, 10, 30);
  Boundaries bc = Boundaries::fluidized_bed(0.3);
  GasSolverSettings settings;
};

TEST(GasSolver, ZeroPorosityIsADivergedErrorNamingTheCell) {
  Bed b;
  GasSolver solver(b.grid, b.bc, b.settings);
  GasState state = make_gas_state(b.grid);
  Field eps = make_cell_field(b.grid, 0.5);
  eps({3, 0, 7}) = 0.0;
  ErrorKind kind = ErrorKind::input;
  const std::string msg = message_of([&] { solver.step(state, {&eps, &eps}, 1e-4, 0.5); }, &kind);
  EXPECT_EQ(kind, ErrorKind::diverged);
  EXPECT_NE(msg.find("(3, 0, 7)"), std::string::npos) << msg;
  EXPECT_NE(msg.find("t = 0.5"), std::string::npos) << msg;
}

TEST(GasSolver, NonFiniteDragIsADivergedErrorNamingTheQuantity) {
  Bed b;
  GasSolver solver(b.grid, b.bc, b.settings);
  GasState state = make_gas_state(b.grid);
  FaceField drag = make_face_field(b.grid, 0.0);
  drag[2]({4, 0, 10}) = std::numeric_limits<double>::quiet_NaN();
  ErrorKind kind = ErrorKind::input;
  const std::string msg = message_of([&] { solver.step(state, {nullptr, nullptr, &drag}, 1e-4, 0.0); }, &kind);
  EXPECT_EQ(kind, ErrorKind::diverged);
  EXPECT_NE(msg.find("u_z"), std::string::npos) << msg;
  EXPECT_NE(msg.find("t = "), std::string::npos) << msg;
}

TEST(GasSolver, OuterIterationsThatDoNotConvergeStopTheRun) {
  Bed b;
  b.settings.max_outer_iterations = 2;
  b.settings.outer_tolerance = 1e-15;
  GasSolver solver(b.grid, b.bc, b.settings);
  GasState state = make_gas_state(b.grid);
  ErrorKind kind = ErrorKind::input;
  const std::string msg = message_of([&] { solver.step(state, {}, 1e-2, 0.0); }, &kind);
  EXPECT_EQ(kind, ErrorKind::diverged);
  EXPECT_NE(msg.find("did not converge in 2"), std::string::npos) << msg;
  // Reported instead of thrown when asked.
  b.settings.fail_if_not_converged = false;
  GasSolver lenient(b.grid, b.bc, b.settings);
  GasState s2 = make_gas_state(b.grid);
  const StepReport r = lenient.step(s2, {}, 1e-2, 0.0);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.outer_iterations, 2);
}

TEST(GasSolver, SettingsAreValidated) {
  Bed b;
  b.settings.viscosity = -1.0;
  EXPECT_THROW(GasSolver(b.grid, b.bc, b.settings), Error);
  Bed t;
  t.settings.threads = 0;
  EXPECT_THROW(GasSolver(t.grid, t.bc, t.settings), Error);
  Bed c;
  GasSolver solver(c.grid, c.bc, c.settings);
  GasState state = make_gas_state(c.grid);
  EXPECT_THROW(solver.step(state, {}, 0.0, 0.0), Error);
}

// In an empty column the gas leaves as it enters: uniform plug flow (free-slip walls) and a
// hydrostatic pressure rho g (H - z) relative to the outlet plane.
TEST(GasSolver, EmptyColumnIsPlugFlowWithHydrostaticPressure) {
  Bed b;
  b.bc.at(0, 0).kind = b.bc.at(0, 1).kind = BoundaryKind::free_slip_wall;
  b.settings.density = 10.0;
  GasSolver solver(b.grid, b.bc, b.settings);
  GasState state = make_gas_state(b.grid);
  double t = 0.0;
  for (int n = 0; n < 20; ++n) t = solver.step(state, {}, 1e-3, t).time;
  for_each_face(b.grid, 2, 0, 30, [&](const Index3& f) { EXPECT_NEAR(state.velocity[2](f), 0.3, 1e-9); });
  const double g = constants::standard_gravity;
  for_each_cell(b.grid, [&](const Index3& c) {
    EXPECT_NEAR(state.pressure(c), 10.0 * g * (0.15 - b.grid.cell_centre(c).z), 1e-6);
  });
}

}  // namespace
}  // namespace bedmix::fluid

namespace bedmix::fluid {
namespace {

// Only one porosity given: it stands for both times (no spurious d(eps)/dt).
TEST(GasSolver, OnePorosityStandsForBothTimes) {
  const Grid grid = Grid::planar(bed_box, 6, 12);
  Boundaries bc = Boundaries::fluidized_bed(0.2);
  bc.at(0, 0).kind = bc.at(0, 1).kind = BoundaryKind::free_slip_wall;
  GasSolver solver(grid, bc, GasSolverSettings{});
  Field eps = make_cell_field(grid, 0.5);
  for (const PhaseCoupling& coupling : {PhaseCoupling{nullptr, &eps}, PhaseCoupling{&eps, nullptr}}) {
    GasState state = make_gas_state(grid);
    solver.step(state, coupling, 1e-3, 0.0);
    for_each_face(grid, 2, 0, 12, [&](const Index3& f) { EXPECT_NEAR(state.velocity[2](f), 0.4, 1e-9); });
  }
}

}  // namespace
}  // namespace bedmix::fluid

namespace bedmix::fluid {
namespace {

// GasSolverSettings::threads splits rows over threads; every value is computed by the same
// arithmetic, so 2 threads give the same bits as 1 (3D bed, varying porosity and drag).
TEST(GasSolver, TwoThreadsGiveTheSameBitsAsOne) {
  const Grid grid = Grid::box(bed_box, 6, 5, 24);
  const Boundaries bc = Boundaries::fluidized_bed(0.3);
  std::array<GasState, 2> states{make_gas_state(grid), make_gas_state(grid)};
  for (int threads = 1; threads <= 2; ++threads) {
    GasSolverSettings settings;
    settings.threads = threads;
    GasSolver solver(grid, bc, settings);
    GasState& state = states[static_cast<std::size_t>(threads - 1)];
    Rng rng{5};
    Field eps_new = make_cell_field(grid, 1.0);
    for_each_cell(grid, [&](const Index3& c) { eps_new(c) = 0.45 + 0.1 * rng.uniform(); });
    Field eps_old = eps_new;
    FaceField drag = make_face_field(grid);
    double t = 0.0;
    for (int n = 0; n < 4; ++n) {
      eps_old = eps_new;
      for_each_cell(grid, [&](const Index3& c) { eps_new(c) += 0.002 * (rng.uniform() - 0.5); });
      for (int a = 0; a < 3; ++a)
        for_each_face(grid, a, 0, grid.count(a), [&](const Index3& f) { drag[a](f) = 1e3 * rng.uniform(); });
      const StepReport r = solver.step(state, {&eps_old, &eps_new, &drag}, 2e-5, t);
      EXPECT_TRUE(r.converged);
      EXPECT_GT(r.outer_iterations, 1);
      t = r.time;
    }
  }
  for (int a = 0; a < 3; ++a)
    EXPECT_EQ(states[0].velocity[a].values(), states[1].velocity[a].values()) << "component " << a;
  EXPECT_EQ(states[0].pressure.values(), states[1].pressure.values());
}

}  // namespace
}  // namespace bedmix::fluid
