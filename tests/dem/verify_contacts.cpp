// Single contacts against analytic answers (after MFiX DEM01-07 and LAMMPS' granular tests):
// free fall and bounce, head-on collision, oblique wall impacts (Walton's analysis), a resting
// stack, energy conservation, and the measured order of each integrator.
#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "core/constants.hpp"
#include "core/rng.hpp"
#include "dem/solver.hpp"

namespace bedmix::dem {
namespace {

using constants::pi;

constexpr double diameter = 1e-3;
constexpr double density = 925.0;
const double particle_mass = density * pi / 6.0 * diameter * diameter * diameter;

SolverSettings open_settings(Integrator integrator) {
  SolverSettings s;
  s.domain.box = {{-0.05, -0.05, -0.05}, {0.05, 0.05, 0.05}};
  s.domain.periodic = {true, true, true};  // no walls
  s.gravity = {};
  s.integrator = integrator;
  return s;
}

double damped_frequency(double k, double e, double m) {
  const double eta = damping_factor(e) * std::sqrt(m * k);
  return std::sqrt(k / m - eta * eta / (4.0 * m * m));
}

class EachIntegrator : public ::testing::TestWithParam<Integrator> {};

// Free fall is exact for both velocity Verlets and first order for symplectic Euler; the apex after the
// bounce is e_n^2 times the drop height (stiff spring: gravity during the contact is negligible).
TEST_P(EachIntegrator, FreeFallAndBounceHeight) {
  SolverSettings s = open_settings(GetParam());
  s.domain.periodic = {true, true, false};  // floor at z = -0.05
  s.gravity = {0.0, 0.0, -9.81};
  s.wall_contact = {300.0, 0.8, 0.5, 0.0};
  ParticleStore p;
  const double z0 = -0.05 + 0.5 * diameter + 0.002;  // 2 mm above the floor
  p.add_sphere(1, 0, {0.0, 0.0, z0}, {}, diameter, density);
  Solver solver(s, std::move(p));
  const double t_c = contact_time(300.0, 0.8, particle_mass);
  // The dashpot force jumps at the first touch, so every integrator is first order in where the
  // touch falls between two steps; 400 steps per contact keep that below 0.2 %.
  const double dt = t_c / 400.0;
  const double fall_time = std::sqrt(2.0 * 0.002 / 9.81);
  // Free fall until just before the contact.
  const int fall_steps = static_cast<int>(0.9 * fall_time / dt);
  for (int n = 0; n < fall_steps; ++n) solver.step(dt);
  const double t = solver.time();
  const double z = solver.particles().x[0].z;
  const double exact = z0 - 0.5 * 9.81 * t * t;
  if (GetParam() != Integrator::symplectic_euler) {
    EXPECT_NEAR(z, exact, 1e-12);
  } else {
    // z_n = z0 - g dt^2 n (n + 1) / 2: the first-order error g t dt / 2
    EXPECT_NEAR(z - exact, -0.5 * 9.81 * t * dt, 1e-12);
  }
  // Bounce and find the apex.
  double apex = -1.0;
  bool rising = false;
  for (int n = 0; n < 400000; ++n) {
    solver.step(dt);
    const double vz = solver.particles().v[0].z;
    if (vz > 0.0) rising = true;
    if (rising && vz <= 0.0) {
      apex = solver.particles().x[0].z;
      break;
    }
  }
  ASSERT_GT(apex, 0.0 - 0.05);
  const double rebound = (apex - (-0.05 + 0.5 * diameter)) / 0.002;
  std::printf("bounce height ratio %.6f, e_n^2 = %.6f\n", rebound, 0.64);
  EXPECT_NEAR(rebound, 0.64, 0.64 * 0.005);
}

// Two equal spheres head on: measured e_n within 0.5 %, contact time within 1 % of pi / omega.
TEST_P(EachIntegrator, HeadOnCollisionRestitutionAndContactTime) {
  for (double e : {0.97, 0.7, 0.3}) {
    for (double size_ratio : {1.0, 2.0}) {
      SolverSettings s = open_settings(GetParam());
      s.particle_contact = {7.0, e, 0.33, 0.1};
      ParticleStore p;
      const double d2 = diameter * size_ratio;
      const double v0 = 0.1;
      p.add_sphere(1, 0, {-0.5 * diameter - 1e-5, 0.0, 0.0}, {v0, 0.0, 0.0}, diameter, density);
      p.add_sphere(2, 0, {0.5 * d2 + 1e-5, 0.0, 0.0}, {-v0, 0.0, 0.0}, d2, density);
      const double m1 = p.mass[0], m2 = p.mass[1];
      const double m_eff = m1 * m2 / (m1 + m2);
      Solver solver(s, std::move(p));
      const double omega = damped_frequency(7.0, e, m_eff);
      const double t_c = pi / omega;
      EXPECT_NEAR(solver.contact_time(), contact_time(7.0, e, 0.5 * particle_mass), 1e-15);
      const double dt = t_c / 1000.0;  // see FreeFallAndBounceHeight
      double t_start = -1.0, t_end = -1.0;
      for (int n = 0; n < 100000 && t_end < 0.0; ++n) {
        solver.step(dt);
        const auto& q = solver.particles();
        const double gap = std::fabs(q.x[1].x - q.x[0].x) - q.radius[0] - q.radius[1];
        if (gap < 0.0 && t_start < 0.0) t_start = solver.time() - dt * (-gap) / (2 * v0);
        if (gap >= 0.0 && t_start >= 0.0) t_end = solver.time();
      }
      ASSERT_GT(t_end, 0.0);
      // Interpolate the start and end of the contact to within a step.
      const auto& q = solver.particles();
      const double v_rel_after = q.v[1].x - q.v[0].x;
      const double measured_e = v_rel_after / (2.0 * v0);
      std::printf("e_n %.2f size ratio %.0f: measured e_n %.6f, contact %.6g s vs pi/omega %.6g s\n", e, size_ratio,
                  measured_e, t_end - t_start, t_c);
      EXPECT_NEAR(measured_e, e, 0.005 * e);
      EXPECT_NEAR(t_end - t_start, t_c, 0.01 * t_c);
      // Momentum is conserved exactly (to rounding).
      EXPECT_NEAR(m1 * q.v[0].x + m2 * q.v[1].x, (m1 - m2) * v0, 1e-12 * m2 * v0);
    }
  }
}

// Oblique impacts on a flat wall (no gravity), against Walton's hard-sphere analysis as used by
// Foerster et al., Phys. Fluids 6 (1994) 1108: with psi = v_t0 / v_n0 the impact's tangential to
// normal speed of the contact point, a solid sphere slides throughout when
// psi > psi* = (7/2) mu (1 + e_n) / (1 + e_t), leaving with v_t' = v_t0 - (7/2) mu (1 + e_n) v_n0;
// below psi* it sticks and leaves with v_t' = -e_t v_t0 (the tangential spring reverses it).
TEST_P(EachIntegrator, ObliqueWallImpactSlidingAndSticking) {
  const double e_n = 0.9, e_t = 0.5, mu = 0.3;
  const double psi_star = 3.5 * mu * (1.0 + e_n) / (1.0 + e_t);
  std::printf("psi* = %.4f\n   psi    v_t'/v_n0 measured   Walton   v_n'/v_n0\n", psi_star);
  for (double psi : {0.05, 0.1, 0.2, 0.3, 0.5, 0.8, 1.0, 1.33, 1.6, 2.0, 2.7, 3.0, 4.0, 6.0}) {
    SolverSettings s = open_settings(GetParam());
    s.domain.periodic = {true, true, false};
    s.wall_contact = {1000.0, e_n, e_t, mu};
    ParticleStore p;
    const double v_n0 = 0.2;
    const double r = 0.5 * diameter;
    const double z_touch = -0.05 + r;
    p.add_sphere(1, 0, {0.0, 0.0, z_touch + 1e-6}, {psi * v_n0, 0.0, -v_n0}, diameter, density);
    Solver solver(s, std::move(p));
    const double dt = solver.contact_time() / 1000.0;
    for (int n = 0; n < 100000; ++n) {
      solver.step(dt);
      if (solver.particles().x[0].z > z_touch + 1e-6 && solver.particles().v[0].z > 0.0) break;
    }
    const auto& q = solver.particles();
    const double v_t_after = q.v[0].x - r * q.omega[0].y;  // contact point velocity along x
    const double walton = psi <= psi_star ? -e_t * psi : psi - 3.5 * mu * (1.0 + e_n);
    std::printf("%6.2f   %10.5f          %8.5f   %8.5f\n", psi, v_t_after / v_n0, walton, q.v[0].z / v_n0);
    EXPECT_NEAR(q.v[0].z / v_n0, e_n, 0.005 * e_n);
    // The angular impulse is the arm times the linear one: I dw_y = -r m dv_x on a floor.
    EXPECT_NEAR(q.inertia[0] * q.omega[0].y, -r * q.mass[0] * (q.v[0].x - psi * v_n0), 1e-9 * q.mass[0] * r * v_n0);
    if (psi >= 1.5 * psi_star) {
      EXPECT_NEAR(v_t_after / v_n0, walton, 0.01 * psi) << "sliding regime, psi = " << psi;
    } else if (psi <= 0.3 * psi_star) {
      // A soft contact slips a little as the normal force vanishes at the end of the contact.
      EXPECT_NEAR(v_t_after / (psi * v_n0), -e_t, 0.05) << "sticking regime, psi = " << psi;
    }
  }
}

// A column of five spheres at rest on the floor: each overlap carries the weight above it,
// delta = (weight above) / k_n.
TEST_P(EachIntegrator, RestingStackOverlapsCarryTheWeight) {
  SolverSettings s = open_settings(GetParam());
  s.domain.periodic = {true, true, false};
  s.gravity = {0.0, 0.0, -9.81};
  s.particle_contact = {7.0, 0.3, 0.3, 0.1};
  s.wall_contact = {11.0, 0.3, 0.3, 0.1};
  ParticleStore p;
  const int count = 5;
  for (int k = 0; k < count; ++k) p.add_sphere(k, 0, {0.0, 0.0, -0.05 + diameter * (0.5 + k)}, {}, diameter, density);
  Solver solver(s, std::move(p));
  const double dt = solver.contact_time() / 50.0;
  for (int n = 0; n < static_cast<int>(0.5 / dt); ++n) solver.step(dt);
  const auto& q = solver.particles();
  std::vector<double> z(count);
  for (std::size_t i = 0; i < q.size(); ++i) z[static_cast<std::size_t>(q.id[i])] = q.x[i].z;
  const double weight = particle_mass * 9.81;
  const double floor_overlap = 0.5 * diameter - (z[0] + 0.05);
  EXPECT_NEAR(floor_overlap, count * weight / 11.0, 1e-6 * count * weight / 11.0);
  for (int k = 0; k + 1 < count; ++k) {
    const double overlap = diameter - (z[static_cast<std::size_t>(k) + 1] - z[static_cast<std::size_t>(k)]);
    const double expected = (count - 1 - k) * weight / 7.0;
    std::printf("overlap %d-%d: %.6e m, expected %.6e m\n", k, k + 1, overlap, expected);
    EXPECT_NEAR(overlap, expected, 1e-6 * expected);
  }
  EXPECT_EQ(solver.contact_count(), static_cast<std::size_t>(count));
}

// e_n = 1 and no friction: both velocity Verlets (without dashpots they are the same scheme) keep
// the total energy of a colliding gas in a walled box; relative drift below 1e-6 over 1e5 steps.
// The spring's stiffness jumps from 0 to k_n at the first touch, and where the touch falls between
// two steps leaves an energy error of order (omega dt)^2 of the pair's energy, of either sign;
// that random walk (not a secular drift) stays below 1e-6 at dt = t_c / 1000 (at t_c / 50 it
// reaches ~1e-4; see docs/dem.md).
TEST(DemEnergy, ElasticFrictionlessGasConservesEnergyWithVelocityVerlet) {
  for (Integrator integrator : {Integrator::velocity_verlet, Integrator::velocity_verlet_half_step}) {
    SolverSettings s = open_settings(integrator);
    s.domain.box = {{0.0, 0.0, 0.0}, {0.008, 0.008, 0.008}};
    s.domain.periodic = {false, false, false};
    s.particle_contact = {7.0, 1.0, 1.0, 0.0};
    s.wall_contact = {7.0, 1.0, 1.0, 0.0};
    ParticleStore p;
    Rng rng(7);
    int id = 0;
    for (int ix = 0; ix < 4; ++ix)
      for (int iy = 0; iy < 4; ++iy)
        for (int iz = 0; iz < 4; ++iz)
          p.add_sphere(id++, 0, {0.001 + 0.002 * ix, 0.001 + 0.002 * iy, 0.001 + 0.002 * iz},
                       {rng.normal(0.0, 0.05), rng.normal(0.0, 0.05), rng.normal(0.0, 0.05)}, diameter, density);
    Solver solver(s, std::move(p));
    const double dt = solver.contact_time() / 1000.0;
    const double e0 = solver.energies().total();
    double worst = 0.0;
    for (int n = 1; n <= 100000; ++n) {
      solver.step(dt);
      if (n % 1000 == 0) worst = std::max(worst, std::fabs(solver.energies().total() - e0) / e0);
    }
    const double drift = std::fabs(solver.energies().total() - e0) / e0;
    std::printf("%s energy: relative change after 1e5 steps %.3e (largest sampled %.3e), %lld list builds\n",
                std::string(name_of(integrators, integrator)).c_str(), drift, worst, solver.rebuild_count());
    EXPECT_LT(drift, 1e-6);
    EXPECT_LT(worst, 1e-6);
  }
}

// The measured order of each integrator on a harmonic contact: a sphere resting on the floor,
// released from 1.5 times its equilibrium overlap, oscillates without losing contact, damped
// (e_n = 0.5) and undamped (e_n = 1); the analytic solution is a (damped) harmonic oscillator.
// Expected: symplectic Euler first order; velocity Verlet second order with and without the
// dashpot (it evaluates the dashpot at the predicted end-of-step velocity); the half-step velocity
// Verlet (LAMMPS' fix nve/sphere) second order without the dashpot and first order with it, since
// its dashpot force lags by half a step, an O(dt) error in the force.
TEST(DemIntegrators, MeasuredConvergenceOrder) {
  const double k = 7.0, g = 9.81, t_end = 3e-3;
  const double m = particle_mass;
  for (double e : {0.5, 1.0}) {
    const double eta = damping_factor(e) * std::sqrt(m * k);
    const double gamma = eta / (2.0 * m);
    const double omega0 = std::sqrt(k / m);
    const double omega_d = std::sqrt(omega0 * omega0 - gamma * gamma);
    const double overlap_eq = m * g / k;
    const double u0 = 0.5 * overlap_eq;
    const double u_end =
        u0 * std::exp(-gamma * t_end) * (std::cos(omega_d * t_end) + gamma / omega_d * std::sin(omega_d * t_end));
    const double z_exact = 0.5 * diameter - overlap_eq - u_end;
    for (const auto& [integrator, expected_order] :
         {std::pair{Integrator::symplectic_euler, 1.0}, std::pair{Integrator::velocity_verlet, 2.0},
          std::pair{Integrator::velocity_verlet_half_step, e < 1.0 ? 1.0 : 2.0}}) {
      std::vector<double> errors;
      for (int steps : {250, 500, 1000, 2000, 4000}) {
        SolverSettings s = open_settings(integrator);
        s.domain.box = {{-0.01, -0.01, 0.0}, {0.01, 0.01, 0.01}};
        s.domain.periodic = {true, true, false};
        s.gravity = {0.0, 0.0, -g};
        s.wall_contact = {k, e, 0.5, 0.0};
        ParticleStore p;
        p.add_sphere(1, 0, {0.0, 0.0, 0.5 * diameter - 1.5 * overlap_eq}, {}, diameter, density);
        Solver solver(s, std::move(p));
        const double dt = t_end / steps;
        for (int n = 0; n < steps; ++n) solver.step(dt);
        errors.push_back(std::fabs(solver.particles().x[0].z - z_exact));
      }
      double order = 0.0;
      for (std::size_t q = 1; q < errors.size(); ++q) order += std::log2(errors[q - 1] / errors[q]);
      order /= static_cast<double>(errors.size() - 1);
      std::printf("e_n %.1f, %s: errors %.3e .. %.3e m, measured order %.3f\n", e,
                  std::string(name_of(integrators, integrator)).c_str(), errors.front(), errors.back(), order);
      EXPECT_NEAR(order, expected_order, 0.1) << name_of(integrators, integrator) << ", e_n " << e;
    }
  }
}

// Every integrator of the table, each test named after it.
std::vector<Integrator> every_integrator() {
  std::vector<Integrator> out;
  for (const auto& entry : integrators) out.push_back(entry.value);
  return out;
}
INSTANTIATE_TEST_SUITE_P(Dem, EachIntegrator, ::testing::ValuesIn(every_integrator()),
                         [](const ::testing::TestParamInfo<Integrator>& param_info) {
                           return std::string(name_of(integrators, param_info.param));
                         });

}  // namespace
}  // namespace bedmix::dem
