// Bulk checks (long): a random pour settles to a random packing, and a periodic granular gas cools
// by Haff's law.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cmath>
#include <cstdio>
#include <vector>

#include "closures/kinetic_theory.hpp"
#include "core/constants.hpp"
#include "core/rng.hpp"
#include "dem/fill.hpp"
#include "dem/solver.hpp"

namespace bedmix::dem {
namespace {

using constants::pi;

/// Volume of a sphere (centre z, radius r) between the planes z = a and z = b.
double sphere_volume_between(double z, double r, double a, double b) {
  const auto below = [&](double plane) {  // volume of the part below `plane`
    const double h = std::clamp(plane - (z - r), 0.0, 2.0 * r);
    return pi * h * h * (3.0 * r - h) / 3.0;
  };
  return below(b) - below(a);
}

// A random pour of frictional spheres (mu = 0.3) onto a floor (periodic sides) settles to a solids
// fraction between random loose and random close packing, 0.55-0.64 (Scott & Kilgour 1969; Onoda &
// Liniger 1990; Silbert, Soft Matter 6 (2010) 2918 finds about 0.60-0.62 at mu = 0.3). With mu = 0.1
// and k_n = 7 N/m this bed reaches 0.644: nearly frictionless spheres pack close, and the soft
// springs compress the bed by overlaps of about 1 % of d. The settled bed also shows the memory
// budget of a dense packing.
TEST(DemBulk, RandomPourSettlesToRandomPackingFraction) {
  const double d = 1e-3;
  const std::size_t count = 2000;
  SolverSettings s;
  s.domain.box = {{0.0, 0.0, 0.0}, {0.01, 0.01, 0.07}};
  s.domain.periodic = {true, true, false};
  s.particle_contact = {7.0, 0.5, 0.33, 0.3};
  s.wall_contact = {7.0, 0.5, 0.33, 0.3};
  s.integrator = Integrator::symplectic_euler;
  ParticleStore p;
  Rng rng(2024);
  FillSpec spec;
  spec.region = {{0.0, 0.0, 0.0}, {0.01, 0.01, 0.07}};
  spec.count = count;
  spec.diameter = d;
  fill_random(p, spec, rng);
  Solver solver(s, std::move(p));
  const double dt = 2e-5;
  for (int n = 0; n < 25000; ++n) solver.step(dt);
  const auto& q = solver.particles();
  double top = 0.0;
  std::vector<double> z;
  for (const auto& x : q.x) z.push_back(x.z);
  std::sort(z.begin(), z.end());
  top = z[static_cast<std::size_t>(0.98 * static_cast<double>(count))];
  const double a = 3.0 * d, b = top - 3.0 * d;
  ASSERT_GT(b - a, 5.0 * d);
  double solid = 0.0;
  for (std::size_t i = 0; i < q.size(); ++i) solid += sphere_volume_between(q.x[i].z, q.radius[i], a, b);
  const double fraction = solid / (0.01 * 0.01 * (b - a));
  const Energies e = solver.energies();
  const double per_particle = static_cast<double>(solver.bytes()) / static_cast<double>(count);
  std::printf("pour: bed top %.4f m, solids fraction %.4f in [%.4f, %.4f] m, kinetic energy %.3e J, "
              "%zu contacts, %.0f bytes per particle\n",
              top, fraction, a, b, e.kinetic(), solver.contact_count(), per_particle);
  EXPECT_GT(fraction, 0.55);
  EXPECT_LT(fraction, 0.64);
  EXPECT_LT(e.kinetic(), 1e-3 * count * q.mass[0] * 9.81 * d);  // at rest
  EXPECT_LT(per_particle, 1024.0);
}

// A granular gas for homogeneous cooling: `count` spheres of 1 mm and 925 kg/m3 at random in a
// periodic cube of the given solids fraction, no gravity, Gaussian velocities of v_rms per
// component with the mean removed.
struct CoolingGas {
  double length = 0.0;         ///< edge of the cube, m
  double number_density = 0.0; ///< n, 1/m3
  Solver solver;
};

CoolingGas cooling_gas(const ContactParameters& contact, double fraction, std::size_t count, std::uint64_t seed,
                       double v_rms) {
  const double d = 1e-3, rho = 925.0;
  const double length = std::cbrt(static_cast<double>(count) * pi / 6.0 * d * d * d / fraction);
  SolverSettings s;
  s.domain.box = {{0.0, 0.0, 0.0}, {length, length, length}};
  s.domain.periodic = {true, true, true};
  s.gravity = {};
  s.particle_contact = contact;
  s.integrator = Integrator::velocity_verlet;
  ParticleStore p;
  Rng rng(seed);
  FillSpec spec;
  spec.region = s.domain.box;
  spec.count = count;
  spec.diameter = d;
  spec.density = rho;
  fill_random(p, spec, rng);
  Vec3 mean{};
  for (auto& v : p.v) {
    v = {rng.normal(0.0, v_rms), rng.normal(0.0, v_rms), rng.normal(0.0, v_rms)};
    mean += v;
  }
  mean /= static_cast<double>(count);
  for (auto& v : p.v) v -= mean;
  return {length, static_cast<double>(count) / (length * length * length), Solver(s, std::move(p))};
}

// Homogeneous cooling of a frictionless granular gas (periodic box, no gravity): Haff's law
// T(t) = T0 / (1 + t/tau)^2 with T the velocity variance per component and, from Enskog's
// collision rate, 1/tau = (2/3) sqrt(pi) n d^2 g0 (1 - e^2) sqrt(T0) (Haff, J. Fluid Mech. 134
// (1983) 401; Brilliantov & Poeschel, Kinetic Theory of Granular Gases, 2004), g0 of
// Carnahan-Starling.
TEST(DemBulk, HomogeneousCoolingFollowsHaffsLaw) {
  const double d = 1e-3, e = 0.9, fraction = 0.15;
  CoolingGas gas = cooling_gas({2000.0, e, 1.0, 0.0}, fraction, 1000, 77, 0.3);
  Solver& solver = gas.solver;
  const auto temperature = [](const ParticleStore& q) {
    double sum = 0.0;
    for (const auto& v : q.v) sum += norm2(v);
    return sum / (3.0 * static_cast<double>(q.size()));
  };
  const double n = gas.number_density;
  const double g0 = (1.0 - 0.5 * fraction) / std::pow(1.0 - fraction, 3);
  // Let the random start relax for a few collisions, then compare from there.
  const double dt = solver.contact_time() / 40.0;
  while (solver.time() < 2e-3) solver.step(dt);
  const double t0 = solver.time();
  const double T0 = temperature(solver.particles());
  const double tau = 1.0 / ((2.0 / 3.0) * std::sqrt(pi) * n * d * d * g0 * (1.0 - e * e) * std::sqrt(T0));
  std::printf("Haff: tau = %.4g s, %.0f steps per tau\n", tau, tau / dt);
  double worst = 0.0;
  for (double stop : {0.5, 1.0, 1.5, 2.0}) {
    while (solver.time() - t0 < stop * tau) solver.step(dt);
    const double measured = temperature(solver.particles()) / T0;
    const double haff = 1.0 / std::pow(1.0 + (solver.time() - t0) / tau, 2);
    std::printf("  t/tau %.2f: T/T0 measured %.4f, Haff %.4f\n", (solver.time() - t0) / tau, measured, haff);
    worst = std::max(worst, std::fabs(measured / haff - 1.0));
  }
  EXPECT_LT(worst, 0.08);
}


// The effective restitution of frictional spheres. A smooth-sphere kinetic theory (the two-fluid
// model's) has one dissipative parameter, e; the DEM's particles also lose energy by sliding
// friction (Coulomb mu) and tangential damping (e_t). Jenkins & Zhang (Phys. Fluids 14 (2002) 1228)
// show that for nearly elastic spheres with small mu the friction enters the smooth-sphere theory
// through an effective coefficient of restitution, e_eff = e - (pi/2) mu + (9/2) mu^2
// (closures::jenkins_zhang_effective_restitution). Measured here in homogeneous cooling: once the
// rotational temperature has reached its share, the translational temperature of a frictional gas
// decays by Haff's law as a smooth gas's does, at a rate proportional to (1 - e^2) sqrt(T); the
// rate K = -dE/dt / (E sqrt(T_tr)), E all kinetic energy, of the frictional gas against the same gas
// without friction gives (1 - e_eff^2) = (1 - e^2) K_frictional / K_smooth at the same solids
// fraction (Enskog's collision rate and g0 cancel).
struct CoolingRate {
  double rate = 0.0;        ///< K = -dE/dt / (E sqrt(T_tr)), 1/m
  double rotational = 0.0;  ///< E_rot / E_tr over the window
};

CoolingRate cooling_rate(double e, double e_t, double mu, double fraction, std::uint64_t seed) {
  const double d = 1e-3, rho = 925.0, v_rms = 0.3;
  const std::size_t count = 2000;
  // stiff springs: the kinetic theory's hard spheres
  CoolingGas gas = cooling_gas({2000.0, e, e_t, mu}, fraction, count, seed, v_rms);
  Solver& solver = gas.solver;
  const double mass = rho * pi / 6.0 * d * d * d;
  const double dt = solver.contact_time() / 40.0;
  // Collision time at the start (Enskog): 1/(4 sqrt(pi) n d^2 g0 sqrt(T)).
  const double n = gas.number_density;
  const double g0 = (1.0 - 0.5 * fraction) / std::pow(1.0 - fraction, 3);
  const double collision_time = 1.0 / (4.0 * std::sqrt(pi) * n * d * d * g0 * v_rms);
  // Twenty collisions per particle for the rotational temperature to reach its share, then sixty
  // measured (the gas stays homogeneous: e_eff >= 0.8 at this fraction clusters far later).
  while (solver.time() < 20.0 * collision_time) solver.step(dt);
  struct Sample {
    double energy, kinetic, root_t;
  };
  const auto sample = [&] {
    const Energies en = solver.energies();
    return Sample{en.total(), en.kinetic(), std::sqrt(en.translational / (1.5 * mass * static_cast<double>(count)))};
  };
  Sample previous = sample();
  const double e0 = previous.energy;
  double integral = 0.0, rot = 0.0, tr = 0.0;
  const double t_end = solver.time() + 60.0 * collision_time;
  constexpr int stride = 20;
  while (solver.time() < t_end) {
    for (int k = 0; k < stride; ++k) solver.step(dt);
    const Sample now = sample();
    integral += 0.5 * (now.kinetic * now.root_t + previous.kinetic * previous.root_t) * stride * dt;
    const Energies en = solver.energies();
    rot += en.rotational;
    tr += en.translational;
    previous = now;
  }
  return {(e0 - previous.energy) / integral, rot / tr};
}

TEST(DemBulk, FrictionalSpheresCoolAtJenkinsZhangsEffectiveRestitution) {
  const double e = 0.97, e_t = 0.33, fraction = 0.15;  // the paper's DEM particles (cases/paper/dpm.toml)
  const CoolingRate smooth = cooling_rate(e, e_t, 0.0, fraction, 11);
  for (double mu : {0.05, 0.1}) {
    const CoolingRate rough = cooling_rate(e, e_t, mu, fraction, 11);
    const double measured = std::sqrt(1.0 - (1.0 - e * e) * rough.rate / smooth.rate);
    const double jz = closures::jenkins_zhang_effective_restitution(e, mu);
    std::printf("mu %.2f: K %.4g vs smooth %.4g 1/m, E_rot/E_tr %.3f, e_eff measured %.4f, Jenkins-Zhang %.4f\n",
                mu, rough.rate, smooth.rate, rough.rotational, measured, jz);
    // Measured 2026-12-22: 0.9039 / 0.8592 against 0.9027 / 0.8579 (docs/tfm.md section 9).
    EXPECT_NEAR(measured, jz, 0.005) << "mu " << mu;
  }
}

}  // namespace
}  // namespace bedmix::dem
