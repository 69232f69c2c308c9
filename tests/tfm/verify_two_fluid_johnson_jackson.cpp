// Johnson-Jackson (1987) partial-slip walls for the solids (tfm::WallSlip::johnson_jackson) through
// the solver, against analytic answers (docs/tfm.md section 7).
//
// The solver has no periodic direction (every velocity component is fixed at both ends of its own
// axis), so a fully developed, forced channel flow is not available. The closest analytic check is
// the decay of a fully developed shear mode between the two side walls: in a tall closed box
// (height 10 widths) without gravity, with uniform eps_s, a viscosity held constant (the kinetic
// viscosity capped by max_solids_viscosity) and a gas so light that its drag is negligible, the
// solids velocity v_z(x, t) in the middle of the box obeys
//     eps_s rho_s dv/dt = mu d2v/dx2,   mu dv/dn = -k v on the walls (n the outward normal),
// with k the Johnson-Jackson coefficient. The slowest mode with zero net flux (antisymmetric about
// the centre, so that the mixture continuity needs no pressure gradient) is v = A(t) sin(lambda xi),
// xi = x - L/2, with lambda from the Robin condition
//     tan(theta) = -theta / Bi,  theta = lambda L/2 in (pi/2, pi),  Bi = k L / (2 mu),
// and decays at s = mu lambda^2 / (eps_s rho_s). k -> 0 gives theta = pi/2 (free slip), k -> infinity
// theta = pi (no slip). The solver's implicit Euler step multiplies the mode by 1/(1 + s dt) per
// step, which the test undoes exactly; the remaining difference is the grid's (second order).
//
// The granular-temperature wall flux q = k |u_slip|^2 - c Theta^1.5 is checked by wall cooling: a
// closed box at rest with elastic particles (e = 1: no collisional dissipation in the bed) loses
// granular energy only through its walls (the two side walls and the distributor; the top is an
// adiabatic outlet). With a conductivity large against the wall sink (Biot number 0.007) Theta
// stays uniform and (3/2) eps_s rho_s V dTheta/dt = -A_wall c Theta^1.5, i.e.
// Theta = Theta0 / (1 + K sqrt(Theta0) t / 2)^2, K = A_wall c / ((3/2) eps_s rho_s V).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "config/case_file.hpp"
#include "core/box.hpp"
#include "core/error.hpp"
#include "sim/tfm_case.hpp"
#include "tfm/tfm_case.hpp"
#include "tfm/two_fluid.hpp"

namespace bedmix::tfm {
namespace {

using sim::read_tfm_case;

constexpr double width = 0.01, solids_fraction = 0.3, theta0 = 0.01, viscosity = 0.01;

// Settings for the shear-mode and cooling boxes: no gravity, no inflow, a negligible gas.
TwoFluidSettings box_settings(WallSlip wall, double specularity, double wall_restitution) {
  TwoFluidSettings s;
  s.gravity = {0.0, 0.0, 0.0};
  s.superficial_velocity = 0.0;
  s.gas_density = 1.0e-6;     // kg/m3: drag beta ~ 1e-4 kg m-3 s-1 against eps_s rho_s / t ~ 3e3
  s.gas_viscosity = 1.0e-10;  // Pa s
  s.frictional_pressure = closures::frictional_pressure("none");
  s.solids.restitution = 1.0;  // no collisional dissipation: Theta (and so k) stays put
  s.max_solids_viscosity = viscosity;
  s.wall = wall;
  s.johnson_jackson = {specularity, wall_restitution};
  s.outer_tolerance = 1.0e-10;
  return s;
}

// The root in (pi/2, pi) of f, which is > 0 at pi/2 and < 0 at pi (bisection).
template <class F>
double root_in_second_quadrant(F&& f) {
  double lo = std::numbers::pi / 2.0, hi = std::numbers::pi;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (f(mid) > 0.0) lo = mid;
    else hi = mid;
  }
  return 0.5 * (lo + hi);
}

// theta = lambda L/2 of the continuous problem: tan(theta) = -theta / Bi.
double robin_theta(double biot) {
  if (biot <= 0.0) return std::numbers::pi / 2.0;
  if (biot > 1e12) return std::numbers::pi;
  return root_in_second_quadrant([&](double t) { return std::sin(t) * biot + t * std::cos(t); });
}

// theta of the discrete problem: sin(lambda xi) is an eigenvector of the cell-centred three-point
// Laplacian for any lambda; the wall fixes lambda through the ghost value half a cell beyond the
// wall, ghost = (2 r - 1) inner: sin(lambda (L/2 + h/2)) = (2 r - 1) sin(lambda (L/2 - h/2)).
double discrete_theta(double ratio, double h_over_l) {
  const double g = 2.0 * ratio - 1.0;
  return root_in_second_quadrant([&](double t) { return std::sin(t * (1.0 + h_over_l)) - g * std::sin(t * (1.0 - h_over_l)); });
}

struct Decay {
  double rate = 0.0;      // s of the mode, with the implicit-Euler factor undone, 1/s
  double discrete = 0.0;  // (4 mu / h^2) sin^2(lambda_h h/2) / (eps_s rho_s) of the discrete eigenvector, 1/s
  double expected = 0.0;  // mu lambda^2 / (eps_s rho_s) of the continuous Robin problem, 1/s
  double biot = 0.0;
};

// The antisymmetric shear mode in a width x 6 width box of nx x 6 nx cells, started as the discrete
// eigenvector.
Decay shear_mode_decay(WallSlip wall, double specularity, int nx) {
  TwoFluidSettings s = box_settings(wall, specularity, 1.0);
  const double dt = 2.5e-4;
  s.time_step = dt;
  s.min_time_step = dt * 1e-3;
  const int nz = 6 * nx;
  const auto grid = fluid::Grid::planar(Box{{0, 0, 0}, {width, 1e-3, 6.0 * width}}, nx, nz);
  TwoFluidSolver solver(grid, s);
  TwoFluidState st = solver.initial_bed(6.0 * width, solids_fraction, 0.0, theta0);

  const double rho_s = s.solids.particle_density;
  const double g0 = s.kinetic_theory.radial_distribution(solids_fraction, s.solids.max_packing);
  const auto kinetic = closures::evaluate(s.kinetic_theory, s.solids, solids_fraction, theta0);
  EXPECT_GT(kinetic.shear_viscosity, 2.0 * viscosity) << "the cap must hold the viscosity constant";
  const double k = wall == WallSlip::johnson_jackson
                       ? johnson_jackson_slip_coefficient(s.johnson_jackson, s.solids, solids_fraction, g0, theta0)
                       : (wall == WallSlip::free_slip ? 0.0 : 1e300);
  Decay d;
  d.biot = k * width / (2.0 * viscosity);
  const double theta = wall == WallSlip::no_slip ? std::numbers::pi : robin_theta(d.biot);
  const double lambda = 2.0 * theta / width;
  d.expected = viscosity * lambda * lambda / (solids_fraction * rho_s);
  const double h = width / nx;
  const double ratio = wall == WallSlip::johnson_jackson ? johnson_jackson_wall_ratio(k, viscosity, h)
                                                         : (wall == WallSlip::free_slip ? 1.0 : 0.0);
  const double lambda_h = 2.0 * discrete_theta(ratio, h / width) / width;
  const double sh = std::sin(0.5 * lambda_h * h);
  d.discrete = 4.0 * viscosity / (h * h) * sh * sh / (solids_fraction * rho_s);

  // v_z = 1e-4 sin(lambda_h xi) m/s on every interior z-face (z-faces sit at the cells' x centres)
  for (int kf = 1; kf < nz; ++kf)
    for (int i = 0; i < nx; ++i)
      st.solids_velocity[2][static_cast<std::size_t>(i + nx * kf)] = 1.0e-4 * std::sin(lambda_h * ((i + 0.5) * h - 0.5 * width));
  // the amplitude: rms of the z-faces in the middle row
  auto amplitude = [&] {
    double sum = 0.0;
    for (int i = 0; i < nx; ++i) {
      const double v = st.solids_velocity[2][static_cast<std::size_t>(i + nx * (nz / 2))];
      sum += v * v;
    }
    return std::sqrt(sum / nx);
  };
  const double t1 = 0.005, t2 = 0.03;
  solver.advance_to(st, t1);
  const double a1 = amplitude();
  solver.advance_to(st, t2);
  const double a2 = amplitude();
  const double per_step = std::pow(a1 / a2, dt / (t2 - t1));  // = 1 + s dt
  d.rate = (per_step - 1.0) / dt;
  for (double e : st.solids_fraction) EXPECT_NEAR(e, solids_fraction, 1e-3);
  return d;
}

TEST(JohnsonJacksonWall, ShearModeDecaysAtTheRobinEigenvalueAndConvergesWithTheGrid) {
  // specularity 0.02: Bi = 0.98, between the two limits (theta = 2.04 against pi/2 and pi)
  std::vector<double> errors;
  for (int nx : {8, 16, 32}) {
    const Decay d = shear_mode_decay(WallSlip::johnson_jackson, 0.02, nx);
    errors.push_back(std::abs(d.rate / d.expected - 1.0));
    std::printf("JJ phi 0.02, Bi %.4f, %2d x %3d cells: decay %.6f 1/s, discrete eigenvalue %.6f (%+.2e), analytic %.6f 1/s, "
                "error %+.3e\n",
                d.biot, nx, 6 * nx, d.rate, d.discrete, d.rate / d.discrete - 1.0, d.expected, d.rate / d.expected - 1.0);
    // the solver reproduces the discrete Robin problem (the wall coefficient and its ghost value)
    EXPECT_NEAR(d.rate / d.discrete, 1.0, 1e-3);
  }
  const double order = std::log2(errors[1] / errors[2]);
  std::printf("observed order on the fine pair %.3f\n", order);
  EXPECT_LT(errors[2], 3e-3);
  EXPECT_LT(errors[2], errors[1]);
  EXPECT_LT(errors[1], errors[0]);
  EXPECT_GT(order, 1.5);
}

TEST(JohnsonJacksonWall, SmallSpecularityIsFreeSlipAndLargeIsNoSlip) {
  const int nx = 16;
  const Decay free = shear_mode_decay(WallSlip::free_slip, 0.0, nx);
  const Decay jj_small = shear_mode_decay(WallSlip::johnson_jackson, 1e-8, nx);
  const Decay none = shear_mode_decay(WallSlip::no_slip, 0.0, nx);
  const Decay jj_large = shear_mode_decay(WallSlip::johnson_jackson, 1e4, nx);
  const Decay jj_one = shear_mode_decay(WallSlip::johnson_jackson, 1.0, nx);
  std::printf("free slip %.6f (analytic %.6f), JJ phi 1e-8 %.6f; no slip %.6f (analytic %.6f), JJ phi 1e4 %.6f; "
              "JJ phi 1 (Bi %.2f) %.6f (analytic %.6f) 1/s\n",
              free.rate, free.expected, jj_small.rate, none.rate, none.expected, jj_large.rate, jj_one.biot, jj_one.rate,
              jj_one.expected);
  EXPECT_NEAR(jj_small.rate / free.rate, 1.0, 1e-5);
  EXPECT_NEAR(jj_large.rate / none.rate, 1.0, 1e-4);
  // the limits themselves against the discrete eigenvalues and the analytic rates (free slip
  // theta = pi/2, no slip pi; 16 cells: (lambda h)^2 / 12 = 1.3 % for no slip)
  for (const Decay* d : {&free, &none, &jj_one}) {
    EXPECT_NEAR(d->rate / d->discrete, 1.0, 1e-3);
    EXPECT_NEAR(d->rate / d->expected, 1.0, 2e-2);
  }
  // no slip decays four times faster than free slip; phi = 1 lies between, near no slip
  EXPECT_GT(jj_one.rate, 3.0 * free.rate);
  EXPECT_LT(jj_one.rate, none.rate);
}

TEST(JohnsonJacksonWall, GranularTemperatureCoolsThroughTheWallsAtTheJohnsonJacksonRate) {
  const double e_w = 0.999, height = width;
  TwoFluidSettings s = box_settings(WallSlip::johnson_jackson, 0.1, e_w);
  s.max_solids_viscosity = 100.0;
  const double dt = 1.0e-3;
  s.time_step = dt;
  s.min_time_step = dt * 1e-3;
  const int n = 8;
  const auto grid = fluid::Grid::planar(Box{{0, 0, 0}, {width, 1e-3, height}}, n, n);
  TwoFluidSolver solver(grid, s);
  TwoFluidState st = solver.initial_bed(height, solids_fraction, 0.0, theta0);
  const double rho_s = s.solids.particle_density;
  const double g0 = s.kinetic_theory.radial_distribution(solids_fraction, s.solids.max_packing);
  const double c = johnson_jackson_dissipation_coefficient(s.johnson_jackson, s.solids, solids_fraction, g0);
  const auto kinetic = closures::evaluate(s.kinetic_theory, s.solids, solids_fraction, theta0);
  const double biot = c * std::sqrt(theta0) * 0.5 * width / kinetic.conductivity;
  // wall area per unit depth: two side walls and the distributor
  const double K = (2.0 * height + width) * c / (1.5 * solids_fraction * rho_s * width * height);
  double worst = 0.0, last_mean = 0.0, last_expected = 0.0;
  for (double t_end : {0.25, 0.5, 1.0}) {
    solver.advance_to(st, t_end);
    double mean = 0.0;
    for (double t : st.granular_temperature) mean += t;
    mean /= static_cast<double>(st.granular_temperature.size());
    const double q = 1.0 + 0.5 * K * std::sqrt(theta0) * st.time;
    const double expected = theta0 / (q * q);
    worst = std::max(worst, std::abs(mean / expected - 1.0));
    last_mean = mean;
    last_expected = expected;
  }
  std::printf("wall cooling: c = %.4g, Biot %.4f, Theta(1 s) mean %.6g vs lumped analytic %.6g (Theta0 %.3g); worst deviation %.3e\n",
              c, biot, last_mean, last_expected, theta0, worst);
  EXPECT_LT(biot, 0.02);
  EXPECT_LT(last_expected, 0.9 * theta0);  // the wall sink is visible
  EXPECT_LT(worst, 5e-3);
}

TEST(JohnsonJacksonWall, CoefficientsByHand) {
  const closures::GranularMaterial m{925.0, 1e-3, 0.9, 0.63};
  const JohnsonJacksonWall w{0.1, 0.2};
  // pi sqrt(3) 0.1 925 0.3 2.5 sqrt(0.01) / (6 0.63) = 9.98669
  const double k = std::numbers::pi * std::sqrt(3.0) * 0.1 * 925.0 * 0.3 * 2.5 * 0.1 / (6.0 * 0.63);
  EXPECT_NEAR(johnson_jackson_slip_coefficient(w, m, 0.3, 2.5, 0.01), k, 1e-12 * k);
  EXPECT_NEAR(k, 9.98669, 1e-4);
  const double c = std::sqrt(3.0) * std::numbers::pi * (1.0 - 0.04) * 925.0 * 0.3 * 2.5 / (4.0 * 0.63);
  EXPECT_NEAR(johnson_jackson_dissipation_coefficient(w, m, 0.3, 2.5), c, 1e-12 * c);
  EXPECT_NEAR(c, 1438.084, 1e-3);
  EXPECT_DOUBLE_EQ(johnson_jackson_wall_ratio(0.0, 0.01, 1e-3), 1.0);
  EXPECT_NEAR(johnson_jackson_wall_ratio(20.0, 0.01, 1e-3), 20.0 / 40.0, 1e-15);
  EXPECT_LT(johnson_jackson_wall_ratio(1e12, 0.01, 1e-3), 1e-10);
}

TEST(JohnsonJacksonWall, CaseKeys) {
  const std::string paper_case = std::string(BEDMIX_SOURCE_DIR) + "/cases/paper/tfm.toml";
  {
    auto file = config::CaseFile::from_file(paper_case);
    file.set("walls.slip=\"johnson_jackson\"");
    file.set("walls.specularity=0.25");
    file.set("walls.restitution=0.9");
    const TfmCase c = read_tfm_case(file.root());
    file.check_unused();
    EXPECT_EQ(c.settings.wall, WallSlip::johnson_jackson);
    EXPECT_DOUBLE_EQ(c.settings.johnson_jackson.specularity, 0.25);
    EXPECT_DOUBLE_EQ(c.settings.johnson_jackson.wall_restitution, 0.9);
  }
  {
    auto file = config::CaseFile::from_file(paper_case);
    file.set("walls.slip=\"johnson_jackson\"");
    const TfmCase c = read_tfm_case(file.root());
    EXPECT_DOUBLE_EQ(c.settings.johnson_jackson.specularity, 0.1);
    EXPECT_DOUBLE_EQ(c.settings.johnson_jackson.wall_restitution, 0.2);
  }
  {
    auto file = config::CaseFile::from_file(paper_case);
    file.set("walls.specularity=0.25");  // with the case's no-slip walls
    EXPECT_THROW(read_tfm_case(file.root()), Error);
  }
  {
    auto file = config::CaseFile::from_file(paper_case);
    file.set("walls.slip=\"johnson_jackson\"");
    file.set("walls.specularity=1.5");
    EXPECT_THROW(read_tfm_case(file.root()), Error);
  }
}

}  // namespace
}  // namespace bedmix::tfm
