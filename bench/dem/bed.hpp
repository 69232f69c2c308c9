#pragma once
// The benchmark bed (issue 3): spheres of 1 mm, 925 kg/m3, k_n = 7 N/m, in a 25 x 25 x 150 mm box
// with walls on every face, dt = 1e-5 s. Shared by the Google benchmark and the LAMMPS comparison.
#include <cstdio>
#include <fstream>
#include <string>

#include "core/error.hpp"
#include "core/rng.hpp"
#include "dem/fill.hpp"
#include "dem/solver.hpp"

namespace bedmix::bench {

inline dem::SolverSettings bed_settings() {
  dem::SolverSettings s;
  s.domain.box = {{0.0, 0.0, 0.0}, {0.025, 0.025, 0.15}};
  s.domain.periodic = {false, false, false};
  s.gravity = {0.0, 0.0, -9.81};
  s.particle_contact = {7.0, 0.97, 0.33, 0.1};
  s.wall_contact = {7.0, 0.97, 0.33, 0.1};
  // LAMMPS' fix nve/sphere: the whole contact law at the half-step velocities (the same scheme in
  // both codes; BEDMIX_BENCH_INTEGRATOR=velocity_verlet runs the second-order dashpots instead)
  s.integrator = dem::Integrator::velocity_verlet_half_step;
  s.skin = 1e-4;                                     // as `neighbor 1.0e-4 bin` in in.bed
  return s;
}

/// Pours `count` spheres and lets them settle (strongly damped, to save time); returns the
/// settled packing at rest.
inline dem::ParticleStore settled_bed(std::size_t count, double settle_time = 0.25) {
  dem::ParticleStore p;
  Rng rng(42);
  dem::FillSpec spec;
  spec.region = {{0.0, 0.0, 0.0}, {0.025, 0.025, 0.15}};
  spec.count = count;
  spec.diameter = 1e-3;
  spec.density = 925.0;
  dem::fill_random(p, spec, rng);
  dem::SolverSettings s = bed_settings();
  s.integrator = dem::Integrator::symplectic_euler;
  s.particle_contact.restitution = 0.3;
  s.wall_contact.restitution = 0.3;
  s.particle_contact.friction = 0.3;
  dem::Solver solver(s, std::move(p));
  while (solver.time() < settle_time) solver.step(2e-5);
  dem::ParticleStore out = solver.particles();
  for (auto& v : out.v) v = {};
  for (auto& w : out.omega) w = {};
  return out;
}

inline void write_csv(const std::string& file, const dem::ParticleStore& p) {
  std::FILE* f = std::fopen(file.c_str(), "w");
  if (!f) throw Error("cannot write " + file, file, "check the folder", ErrorKind::runtime);
  std::fprintf(f, "id,x,y,z,vx,vy,vz,diameter,density\n");
  for (std::size_t i = 0; i < p.size(); ++i)
    std::fprintf(f, "%lld,%.17g,%.17g,%.17g,0,0,0,%.17g,925\n", static_cast<long long>(p.id[i]), p.x[i].x, p.x[i].y,
                 p.x[i].z, 2.0 * p.radius[i]);
  std::fclose(f);
}

inline dem::ParticleStore read_csv(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw Error("cannot read " + file, file, "run the prepare step first");
  std::string line;
  std::getline(in, line);
  dem::ParticleStore p;
  long long id = 0;
  double x = 0, y = 0, z = 0, vx = 0, vy = 0, vz = 0, d = 0, rho = 0;
  while (std::getline(in, line)) {
    if (std::sscanf(line.c_str(), "%lld,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf", &id, &x, &y, &z, &vx, &vy, &vz, &d, &rho) == 9)
      p.add_sphere(id, 0, {x, y, z}, {vx, vy, vz}, d, rho);
  }
  return p;
}

}  // namespace bedmix::bench
