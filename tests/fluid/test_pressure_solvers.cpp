// The pressure-correction solvers: the gas solver's paths that reuse an earlier step's factor
// (lagged_banded, lagged_ldlt) or number the cells for a band (banded) against a fresh sparse
// factorisation every step (ldlt), and hypre's multigrid (pfmg, smg) against ldlt. The band
// Cholesky and the multigrid on their own: tests/fluid/linear/.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "core/rng.hpp"
#include "fluid/gas_solver.hpp"

namespace bedmix::fluid {
namespace {

// Steps of a bed-like flow (random porosity change and drag every step, as in
// bench/fluid/bench_gas_step.cpp) with two pressure solvers side by side from the same start;
// returns the largest difference of the velocities relative to the velocity scale, and of the
// pressures relative to the pressure range, over all steps. `reused` counts the steps in which
// the first solver solved with CG on an older factor (more pressure iterations than outer ones).
struct Comparison {
  double velocity = 0.0, pressure = 0.0;
  int reused = 0;
};

Comparison compare(const Grid& grid, const Boundaries& bc, PressureSolver first, PressureSolver second,
                   bool vary_porosity = true) {
  GasSolverSettings settings;
  settings.density = 1.19;
  settings.viscosity = 1.8e-5;
  settings.outer_tolerance = 1e-10;
  settings.max_outer_iterations = 50;
  settings.pressure_tolerance = 1e-12;
  settings.pressure_solver = first;
  GasSolver a(grid, bc, settings);
  settings.pressure_solver = second;
  GasSolver b(grid, bc, settings);
  GasState sa = make_gas_state(grid), sb = make_gas_state(grid);
  Rng rng(4);
  Field eps_old = make_cell_field(grid, 0.6), eps_new = eps_old;
  FaceField drag = make_face_field(grid);
  Comparison result;
  double t = 0.0;
  for (int n = 0; n < 12; ++n) {
    eps_old = eps_new;
    if (vary_porosity)
      for_each_cell(grid, [&](const Index3& c) { eps_new(c) = std::clamp(eps_old(c) + rng.uniform(-0.002, 0.002), 0.4, 1.0); });
    for (int ax = 0; ax < 3; ++ax)
      for (double& v : drag[ax].values()) v = rng.uniform(5e3, 2e4);
    const PhaseCoupling coupling{&eps_old, &eps_new, &drag, nullptr};
    const StepReport ra = a.step(sa, coupling, 2e-5, t);
    const StepReport rb = b.step(sb, coupling, 2e-5, t);
    t = ra.time;
    if (ra.pressure_iterations > ra.outer_iterations) ++result.reused;
    double du = 0.0, dp = 0.0, p_lo = 1e300, p_hi = -1e300;
    for (int ax = 0; ax < 3; ++ax) {
      if (!grid.is_active(ax)) continue;
      const auto [lo, hi] = unknown_face_range(grid, bc, ax);
      for_each_face(grid, ax, lo, hi, [&](const Index3& f) { du = std::max(du, std::abs(sa.velocity[ax](f) - sb.velocity[ax](f))); });
    }
    for_each_cell(grid, [&](const Index3& c) {
      dp = std::max(dp, std::abs(sa.pressure(c) - sb.pressure(c)));
      p_lo = std::min(p_lo, sb.pressure(c));
      p_hi = std::max(p_hi, sb.pressure(c));
    });
    result.velocity = std::max(result.velocity, du / std::max(ra.velocity_scale, rb.velocity_scale));
    result.pressure = std::max(result.pressure, dp / std::max(p_hi - p_lo, 1e-300));
  }
  std::printf("%s vs %s, %dD %d x %d x %d: max velocity difference %.2e of the scale, pressure %.2e of the range, %d steps on a reused factor\n",
              std::string(name_of(pressure_solvers, first)).c_str(), std::string(name_of(pressure_solvers, second)).c_str(),
              grid.dimension, grid.cells[0], grid.cells[1], grid.cells[2], result.velocity, result.pressure, result.reused);
  return result;
}

// Both runs converge their outer iterations to 1e-10 of the velocity scale with pressure solves to
// 1e-12; iterates that close to the same fixed point differ by about that much.
constexpr double same_answer = 1e-8;

TEST(PressureSolvers, ReusedBandFactorGivesTheAnswerOfAFreshFactorisation) {
  const Box bed{{0, 0, 0}, {0.025, 0.025, 0.15}};
  for (const Grid& grid : {Grid::planar(bed, 20, 120), Grid::box(bed, 6, 6, 36)}) {
    SCOPED_TRACE(grid.dimension);
    const Comparison c = compare(grid, Boundaries::fluidized_bed(0.4), PressureSolver::lagged_banded, PressureSolver::sparse_ldlt);
    EXPECT_GT(c.reused, 0) << "the lagged path never reused a factor: nothing was tested";
    EXPECT_LT(c.velocity, same_answer);
    EXPECT_LT(c.pressure, same_answer);
    const Comparison l = compare(grid, Boundaries::fluidized_bed(0.4), PressureSolver::lagged_ldlt, PressureSolver::sparse_ldlt);
    EXPECT_GT(l.reused, 0);
    EXPECT_LT(l.velocity, same_answer);
    EXPECT_LT(l.pressure, same_answer);
  }
}

TEST(PressureSolvers, BandNumberingWithPeriodicAxesAndAPinnedLevel) {
  // Periodic along the longer axis x: the band runs along z (bandwidth 30, the wrap inside it).
  Boundaries periodic_x = Boundaries::fluidized_bed(0.3);
  periodic_x.at(0, 0).kind = periodic_x.at(0, 1).kind = BoundaryKind::periodic;
  const Grid wide = Grid::planar({{0, 0, 0}, {0.06, 0.01, 0.02}}, 30, 10);
  for (const PressureSolver s : {PressureSolver::banded, PressureSolver::lagged_banded}) {
    const Comparison c = compare(wide, periodic_x, s, PressureSolver::sparse_ldlt);
    EXPECT_LT(c.velocity, same_answer);
    EXPECT_LT(c.pressure, same_answer);
  }
  // A closed box driven by a lid (no outlet: the pressure level pinned in cell 0; a fixed porosity,
  // as a closed box needs), 3D, periodic in y.
  Boundaries closed;
  closed.at(1, 0).kind = closed.at(1, 1).kind = BoundaryKind::periodic;
  closed.at(2, 1).velocity = {0.2, 0.0, 0.0};
  const Grid box = Grid::box({{0, 0, 0}, {0.01, 0.01, 0.02}}, 4, 5, 8);
  for (const PressureSolver s : {PressureSolver::banded, PressureSolver::lagged_banded}) {
    const Comparison c = compare(box, closed, s, PressureSolver::sparse_ldlt, false);
    EXPECT_LT(c.velocity, same_answer);
    EXPECT_LT(c.pressure, same_answer);
  }
}

// hypre's multigrid (pfmg, smg) in the gas solver against ldlt: the fluidized bed (an outlet on
// top), a periodic long axis and a closed box with the pinned level, as above.
TEST(PressureSolvers, MultigridGivesTheAnswerOfLdlt) {
  if (!pressure_solver_available(PressureSolver::pfmg))
    GTEST_SKIP() << "this build has no hypre (libhypre-dev): pfmg and smg are not built in";
  const Box bed{{0, 0, 0}, {0.025, 0.025, 0.15}};
  Boundaries periodic_x = Boundaries::fluidized_bed(0.3);
  periodic_x.at(0, 0).kind = periodic_x.at(0, 1).kind = BoundaryKind::periodic;
  Boundaries closed;
  closed.at(1, 0).kind = closed.at(1, 1).kind = BoundaryKind::periodic;
  closed.at(2, 1).velocity = {0.2, 0.0, 0.0};
  for (const PressureSolver s : {PressureSolver::pfmg, PressureSolver::smg}) {
    SCOPED_TRACE(std::string(name_of(pressure_solvers, s)));
    for (const Grid& grid : {Grid::planar(bed, 20, 120), Grid::box(bed, 6, 6, 36)}) {
      const Comparison c = compare(grid, Boundaries::fluidized_bed(0.4), s, PressureSolver::sparse_ldlt);
      EXPECT_LT(c.velocity, same_answer);
      EXPECT_LT(c.pressure, same_answer);
    }
    const Comparison p = compare(Grid::planar({{0, 0, 0}, {0.06, 0.01, 0.02}}, 32, 10), periodic_x, s, PressureSolver::sparse_ldlt);
    EXPECT_LT(p.velocity, same_answer);
    EXPECT_LT(p.pressure, same_answer);
    const Comparison b = compare(Grid::box({{0, 0, 0}, {0.01, 0.01, 0.02}}, 5, 4, 8), closed, s, PressureSolver::sparse_ldlt, false);
    EXPECT_LT(b.velocity, same_answer);
    EXPECT_LT(b.pressure, same_answer);
    // A periodic axis of 30 cells: cg_ichol instead (StructMultigrid::supports)
    GasSolverSettings settings;
    settings.pressure_solver = s;
    EXPECT_EQ(GasSolver(Grid::planar({{0, 0, 0}, {0.06, 0.01, 0.02}}, 30, 10), periodic_x, settings).settings().pressure_solver,
              PressureSolver::conjugate_gradient_ichol);
  }
}

// auto: the band factor up to bandwidth 128 at any length, the sparse factor on small 2D grids with
// a wider band, else pfmg with hypre and the earlier choice without (bench/results/fluid.md).
TEST(PressureSolvers, AutoChoosesByBandwidthCellCountAndHypre) {
  const auto chosen = [](const Grid& grid) {
    return GasSolver(grid, Boundaries::fluidized_bed(0.4), GasSolverSettings{}).settings().pressure_solver;
  };
  const bool hypre = pressure_solver_available(PressureSolver::pfmg);
  const Box bed{{0, 0, 0}, {0.025, 0.025, 0.15}};
  EXPECT_EQ(chosen(Grid::planar(bed, 20, 120)), PressureSolver::banded);
  EXPECT_EQ(chosen(Grid::box(bed, 10, 10, 60)), PressureSolver::banded);
  EXPECT_EQ(chosen(Grid::planar(bed, 80, 480)), hypre ? PressureSolver::banded : PressureSolver::conjugate_gradient_ichol);
  EXPECT_EQ(chosen(Grid::planar(bed, 130, 140)), PressureSolver::sparse_ldlt);
  EXPECT_EQ(chosen(Grid::box(bed, 12, 12, 60)), hypre ? PressureSolver::pfmg : PressureSolver::lagged_ldlt);
  EXPECT_EQ(chosen(Grid::box(bed, 20, 20, 60)), hypre ? PressureSolver::pfmg : PressureSolver::conjugate_gradient_ichol);
}

TEST(PressureSolvers, WithoutHypreTheMultigridNamesAreAnInputError) {
  if (pressure_solver_available(PressureSolver::pfmg)) GTEST_SKIP() << "this build has hypre";
  GasSolverSettings settings;
  settings.pressure_solver = PressureSolver::pfmg;
  try {
    settings.validate();
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::input);
    EXPECT_NE(std::string(e.what()).find("hypre"), std::string::npos) << e.what();
  }
}

// save_state/load_state: a solver loaded from a checkpoint continues bit for bit (the lagged
// solvers carry their factor's matrix); a checkpoint of another solver's factor is accepted and
// ignored.
TEST(PressureSolvers, CheckpointContinuesBitForBit) {
  const Grid grid = Grid::box({{0, 0, 0}, {0.025, 0.025, 0.15}}, 5, 5, 30);
  const Boundaries bc = Boundaries::fluidized_bed(0.4);
  GasSolverSettings settings;
  settings.density = 1.19;
  Rng rng(9);
  Field eps_old = make_cell_field(grid, 0.6), eps_new = eps_old;
  FaceField drag = make_face_field(grid, 1e4);
  const auto step = [&](GasSolver& solver, GasState& state, int n) {
    for_each_cell(grid, [&](const Index3& c) { eps_new(c) = 0.6 + 0.01 * std::sin(0.3 * n + c[0] + 2 * c[2]); });
    for_each_cell(grid, [&](const Index3& c) { eps_old(c) = 0.6 + 0.01 * std::sin(0.3 * (n - 1) + c[0] + 2 * c[2]); });
    solver.step(state, {&eps_old, &eps_new, &drag, nullptr}, 1e-4, 1e-4 * n);
  };
  for (const PressureSolver kind : {PressureSolver::lagged_banded, PressureSolver::lagged_ldlt, PressureSolver::banded,
                                    PressureSolver::pfmg, PressureSolver::smg}) {
    if (!pressure_solver_available(kind)) continue;  // pfmg, smg without hypre
    SCOPED_TRACE(std::string(name_of(pressure_solvers, kind)));
    settings.pressure_solver = kind;
    GasSolver straight(grid, bc, settings);
    GasState state = make_gas_state(grid);
    for (int n = 1; n <= 6; ++n) step(straight, state, n);
    std::stringstream checkpoint;
    straight.save_state(checkpoint);
    GasState copy = state;
    GasSolver resumed(grid, bc, settings);
    resumed.load_state(checkpoint);
    for (int n = 7; n <= 12; ++n) {
      step(straight, state, n);
      step(resumed, copy, n);
    }
    for (int a = 0; a < 3; ++a) EXPECT_TRUE(state.velocity[a].values() == copy.velocity[a].values()) << "u_" << a;
    EXPECT_TRUE(state.pressure.values() == copy.pressure.values());
  }
  // A lagged_ldlt checkpoint into a banded solver: accepted, the factor ignored.
  settings.pressure_solver = PressureSolver::lagged_ldlt;
  GasSolver old_default(grid, bc, settings);
  GasState state = make_gas_state(grid);
  for (int n = 1; n <= 3; ++n) step(old_default, state, n);
  std::stringstream checkpoint;
  old_default.save_state(checkpoint);
  settings.pressure_solver = PressureSolver::banded;
  GasSolver banded(grid, bc, settings);
  EXPECT_NO_THROW(banded.load_state(checkpoint));
  EXPECT_NO_THROW(step(banded, state, 4));
}

}  // namespace
}  // namespace bedmix::fluid
