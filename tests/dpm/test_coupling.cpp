// The coupling kernels: volume conservation of the porosity mapping, interpolation of linear
// fields, and Newton's third law on the grid (drag on particles = minus the gas sink).
#include <gtest/gtest.h>

#include <omp.h>

#include <cmath>

#include "core/error.hpp"
#include "core/rng.hpp"
#include "dpm/coupling.hpp"

namespace bedmix::dpm {
namespace {

dem::ParticleStore random_particles(const Box& box, int count, std::uint64_t seed) {
  Rng rng(seed);
  dem::ParticleStore p;
  for (int i = 0; i < count; ++i) {
    const Vec3 x{box.lower.x + rng.uniform() * (box.upper.x - box.lower.x),
                 box.lower.y + rng.uniform() * (box.upper.y - box.lower.y),
                 box.lower.z + rng.uniform() * (box.upper.z - box.lower.z)};
    const Vec3 v{rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5};
    p.add_sphere(i, 0, x, v, 5e-4 + 5e-4 * rng.uniform(), 2500.0);
  }
  return p;
}

// Gas velocities in [-0.3, 0.7) m/s and pressures in [0, 100) Pa at random, ghosts included.
fluid::GasState random_gas(const fluid::Grid& grid, Rng& rng) {
  fluid::GasState gas = fluid::make_gas_state(grid);
  for (int a = 0; a < 3; ++a)
    for (double& value : gas.velocity[a].values()) value = rng.uniform() - 0.3;
  for (double& value : gas.pressure.values()) value = 100.0 * rng.uniform();
  return gas;
}

double sphere_volumes(const dem::ParticleStore& p) {
  double total = 0.0;
  for (double r : p.radius) total += 4.0 / 3.0 * 3.141592653589793 * r * r * r;
  return total;
}

TEST(PorosityMapping, ConservesSolidsVolumeIn2DAnd3D) {
  const Box box{{0, 0, 0}, {0.01, 0.005, 0.02}};
  const dem::ParticleStore particles = random_particles(box, 300, 7);
  for (int dim : {2, 3}) {
    const fluid::Grid grid = dim == 2 ? fluid::Grid::planar(box, 5, 10) : fluid::Grid::box(box, 5, 3, 10);
    EXPECT_NEAR(mapped_solids_volume(grid, particles) / sphere_volumes(particles), 1.0, 1e-13) << dim;
    const fluid::Field eps = map_porosity(grid, fluid::Boundaries::fluidized_bed(0.1), particles, 0.3);
    double solids = 0.0;
    fluid::for_each_cell(grid, [&](const fluid::Index3& c) {
      EXPECT_GE(eps(c), 0.3);
      EXPECT_LE(eps(c), 1.0);
      solids += (1.0 - eps(c)) * grid.cell_volume();
    });
    // No cell reaches the floor at this loading, so the field itself holds the particle volume.
    EXPECT_NEAR(solids / sphere_volumes(particles), 1.0, 1e-12) << dim;
  }
}

TEST(DiffusedMapping, ConservesSolidsVolumeWithWallsAndPeriodicFaces) {
  const Box box{{0, 0, 0}, {0.01, 0.005, 0.02}};
  const dem::ParticleStore particles = random_particles(box, 300, 11);
  fluid::Boundaries periodic_x = fluid::Boundaries::fluidized_bed(0.1);
  periodic_x.at(0, 0).kind = periodic_x.at(0, 1).kind = fluid::BoundaryKind::periodic;
  for (int dim : {2, 3})
    for (const fluid::Boundaries& bc : {fluid::Boundaries::fluidized_bed(0.1), periodic_x}) {
      const fluid::Grid grid = dim == 2 ? fluid::Grid::planar(box, 5, 10) : fluid::Grid::box(box, 5, 3, 10);
      const fluid::Field tent = map_solids_volume(grid, bc, particles);
      const fluid::Field smooth = map_solids_volume(grid, bc, particles, 3e-3);
      double total = 0.0;
      fluid::for_each_cell(grid, [&](const fluid::Index3& c) {
        EXPECT_GE(smooth(c), 0.0);
        total += smooth(c);
      });
      EXPECT_NEAR(total / sphere_volumes(particles), 1.0, 1e-13) << dim;
      // Cell-to-cell variation about the mean: the diffused field is smoother.
      const double mean = total / static_cast<double>(grid.cell_count());
      double tent_variation = 0.0, smooth_variation = 0.0;
      fluid::for_each_cell(grid, [&](const fluid::Index3& c) {
        tent_variation += (tent(c) - mean) * (tent(c) - mean);
        smooth_variation += (smooth(c) - mean) * (smooth(c) - mean);
      });
      EXPECT_LT(smooth_variation, 0.5 * tent_variation) << dim;
    }
}

TEST(DiffusedMapping, SpreadsAPointToTheRequestedVariance) {
  // A particle at a cell centre has a tent-kernel field of one cell; diffused, its second moment
  // along each axis is sigma^2 exactly (the explicit heat steps add 2 alpha h^2 each), as long as
  // the spread does not reach a boundary.
  const double sigma = 2.2e-3;  // cells of 1 mm: 5 steps per axis, spread 5 cells
  const fluid::Grid grid = fluid::Grid::box({{0, 0, 0}, {0.021, 0.021, 0.021}}, 21, 21, 21);
  dem::ParticleStore p;
  p.add_sphere(0, 0, {0.0105, 0.0105, 0.0105}, {}, 5e-4, 2500.0);
  const fluid::Field f = map_solids_volume(grid, fluid::Boundaries::closed_box(), p, sigma);
  Vec3 mean{}, second{};
  double total = 0.0;
  fluid::for_each_cell(grid, [&](const fluid::Index3& c) {
    const Vec3 x = grid.cell_centre(c);
    total += f(c);
    mean += f(c) * x;
    second += f(c) * Vec3{x.x * x.x, x.y * x.y, x.z * x.z};
  });
  mean = (1.0 / total) * mean;
  second = (1.0 / total) * second;
  for (int a = 0; a < 3; ++a) {
    const auto sa = static_cast<std::size_t>(a);
    EXPECT_NEAR(mean[sa], 0.0105, 1e-12);
    EXPECT_NEAR((second[sa] - mean[sa] * mean[sa]) / (sigma * sigma), 1.0, 1e-9) << a;
  }
}

TEST(PorosityMapping, FloorBoundsOverfullCells) {
  const fluid::Grid grid = fluid::Grid::box({{0, 0, 0}, {0.004, 0.004, 0.004}}, 2, 2, 2);
  dem::ParticleStore p;
  for (int i = 0; i < 20; ++i) p.add_sphere(i, 0, {0.001, 0.001, 0.001}, {}, 1.5e-3, 2500.0);
  const fluid::Field eps = map_porosity(grid, fluid::Boundaries::closed_box(), p, 0.3);
  EXPECT_DOUBLE_EQ(eps({0, 0, 0}), 0.3);
}

TEST(Interpolation, ReproducesALinearVelocityFieldInside) {
  const fluid::Grid grid = fluid::Grid::box({{0, 0, 0}, {0.01, 0.01, 0.02}}, 5, 5, 10);
  const fluid::Boundaries bc = fluid::Boundaries::closed_box();
  fluid::FaceField u = fluid::make_face_field(grid, 0.0);
  for (int a = 0; a < 3; ++a)
    fluid::for_each_face(grid, a, 0, grid.count(a), [&](const fluid::Index3& f) {
      const Vec3 c = grid.face_centre(a, f);
      u[a](f) = 1.0 + 2.0 * c.x - 3.0 * c.y + 5.0 * c.z + a;
    });
  const Vec3 x{0.0043, 0.0051, 0.0117};  // inside the unknown faces' hull on every axis
  const Vec3 got = interpolate_velocity(grid, bc, u, x);
  for (int a = 0; a < 3; ++a)
    EXPECT_NEAR(got[static_cast<std::size_t>(a)], 1.0 + 2.0 * x.x - 3.0 * x.y + 5.0 * x.z + a, 1e-12);
}

TEST(MomentumExchange, DragOnParticlesIsMinusTheGasSinkToRoundOff) {
  const Box box{{0, 0, 0}, {0.01, 0.01, 0.03}};
  const dem::ParticleStore particles = random_particles(box, 500, 11);
  Rng rng(3);
  for (int dim : {2, 3}) {
    const fluid::Grid grid = dim == 2 ? fluid::Grid::planar(box, 6, 18) : fluid::Grid::box(box, 6, 6, 18);
    const fluid::Boundaries bc = fluid::Boundaries::fluidized_bed(0.3);
    const fluid::GasState gas = random_gas(grid, rng);
    const fluid::Field eps = map_porosity(grid, bc, particles, 0.3);
    CouplingSettings settings;
    const DragFields fields =
        map_drag(grid, bc, particles, eps, gas.velocity, {0, 0, -9.81}, {}, 1e-4, settings, fluid::GasProperties{1.2, 1.8e-5});
    std::vector<Vec3> drag, pressure;
    particle_forces(grid, bc, particles, gas, fields.particles, drag, pressure);
    Vec3 on_particles{};
    double scale = 0.0;
    for (const Vec3& f : drag) {
      on_particles += f;
      scale += norm(f);
    }
    const Vec3 sink = gas_drag_sink(grid, bc, fields.drag, fields.drag_times_solids_velocity, gas.velocity);
    ASSERT_GT(scale, 0.0);
    for (int a = 0; a < 3; ++a) {
      const auto sa = static_cast<std::size_t>(a);
      EXPECT_NEAR(on_particles[sa], sink[sa], 1e-13 * scale) << "dim " << dim << " axis " << a;
    }
  }
}

TEST(TwoGridMapping, ConservesSolidsVolumeWithWallsAndPeriodicFaces) {
  const Box box{{0, 0, 0}, {0.012, 0.008, 0.024}};
  const dem::ParticleStore particles = random_particles(box, 400, 5);
  fluid::Boundaries periodic_x = fluid::Boundaries::fluidized_bed(0.1);
  periodic_x.at(0, 0).kind = periodic_x.at(0, 1).kind = fluid::BoundaryKind::periodic;
  for (int dim : {2, 3})
    for (int r : {2, 3})
      for (const fluid::Boundaries& bc : {fluid::Boundaries::fluidized_bed(0.1), periodic_x}) {
        const fluid::Grid grid = dim == 2 ? fluid::Grid::planar(box, 6, 12) : fluid::Grid::box(box, 6, 6, 12);
        CouplingSettings settings;
        settings.coarsening = r;
        const ParticleStencils stencils(grid, bc, particles);
        fluid::Field tent, coarse;
        map_solids_volume(grid, bc, particles, stencils, CouplingSettings{}, tent);
        map_solids_volume(grid, bc, particles, stencils, settings, coarse);
        double total = 0.0;
        fluid::for_each_cell(grid, [&](const fluid::Index3& c) {
          EXPECT_GE(coarse(c), 0.0);
          total += coarse(c);
        });
        EXPECT_NEAR(total / sphere_volumes(particles), 1.0, 1e-13) << dim << " r " << r;
        const double mean = total / static_cast<double>(grid.cell_count());
        double tent_variation = 0.0, coarse_variation = 0.0;
        fluid::for_each_cell(grid, [&](const fluid::Index3& c) {
          tent_variation += (tent(c) - mean) * (tent(c) - mean);
          coarse_variation += (coarse(c) - mean) * (coarse(c) - mean);
        });
        EXPECT_LT(coarse_variation, 0.5 * tent_variation) << dim << " r " << r;
      }
}

TEST(TwoGridMapping, ReproducesAUniformBedAndRefusesIndivisibleGrids) {
  // A particle at every gas cell centre: the coarse fraction is uniform, so is the mapped field.
  const fluid::Grid grid = fluid::Grid::box({{0, 0, 0}, {0.008, 0.008, 0.016}}, 4, 4, 8);
  dem::ParticleStore p;
  int id = 0;
  fluid::for_each_cell(grid, [&](const fluid::Index3& c) { p.add_sphere(id++, 0, grid.cell_centre(c), {}, 5e-4, 2500.0); });
  CouplingSettings settings;
  settings.coarsening = 2;
  const fluid::Boundaries bc = fluid::Boundaries::fluidized_bed(0.1);
  fluid::Field eps;
  map_porosity(grid, bc, p, ParticleStencils(grid, bc, p), settings, eps);
  const double expected = 1.0 - sphere_volumes(p) / static_cast<double>(grid.cell_count()) / grid.cell_volume();
  fluid::for_each_cell(grid, [&](const fluid::Index3& c) { EXPECT_NEAR(eps(c), expected, 1e-14); });
  settings.coarsening = 3;
  EXPECT_THROW(map_porosity(grid, bc, p, ParticleStencils(grid, bc, p), settings, eps), Error);
  settings.diffusion_length = 1e-3;
  EXPECT_THROW(settings.validate(), Error);
}

TEST(Stencils, GivesTheSameInterpolationAsThePerPointKernels) {
  const Box box{{0, 0, 0}, {0.01, 0.01, 0.03}};
  const dem::ParticleStore particles = random_particles(box, 200, 21);
  Rng rng(9);
  for (int dim : {2, 3}) {
    const fluid::Grid grid = dim == 2 ? fluid::Grid::planar(box, 6, 18) : fluid::Grid::box(box, 6, 6, 18);
    const fluid::Boundaries bc = fluid::Boundaries::fluidized_bed(0.3);
    const fluid::GasState gas = random_gas(grid, rng);
    ParticleCoupling unit;
    unit.coefficient.assign(particles.size(), 1.0);
    unit.predicted_velocity.assign(particles.size(), Vec3{});
    std::vector<Vec3> drag, pressure;
    particle_forces(grid, particles, ParticleStencils(grid, bc, particles), gas, unit, drag, pressure);
    for (std::size_t p = 0; p < particles.size(); ++p) {
      Vec3 u = interpolate_velocity(grid, bc, gas.velocity, particles.x[p]);
      if (dim == 2) u.y = 0.0;
      const double volume = 4.0 / 3.0 * 3.141592653589793 * std::pow(particles.radius[p], 3);
      const Vec3 gradient = interpolate_pressure_gradient(grid, bc, gas.pressure, particles.x[p]);
      for (std::size_t a = 0; a < 3; ++a) {
        EXPECT_EQ(drag[p][a], u[a]) << p;
        EXPECT_NEAR(pressure[p][a], -volume * gradient[a], 1e-15 * volume * (std::abs(gradient[a]) + 1.0)) << p;
      }
    }
  }
}

TEST(Stencils, ThreadedScattersAreReproducibleAndMatchTheSerialSums) {
  // Enough particles for two blocks: the per-thread sums added in block order.
  const Box box{{0, 0, 0}, {0.02, 0.02, 0.04}};
  const dem::ParticleStore particles = random_particles(box, 5000, 17);
  const fluid::Grid grid = fluid::Grid::box(box, 8, 8, 16);
  const fluid::Boundaries bc = fluid::Boundaries::fluidized_bed(0.3);
  Rng rng(4);
  const fluid::GasState gas = random_gas(grid, rng);
  CouplingSettings settings;
  const auto run = [&](int threads) {
    omp_set_num_threads(threads);
    const ParticleStencils stencils(grid, bc, particles);
    fluid::Field eps;
    map_porosity(grid, bc, particles, stencils, settings, eps);
    DragFields fields;
    map_drag(grid, particles, stencils, eps, gas.velocity, {0, 0, -9.81}, {}, 1e-4, settings,
             fluid::GasProperties{1.2, 1.8e-5}, fields);
    return std::pair{eps, fields};
  };
  const int max_threads = omp_get_max_threads();
  const auto serial = run(1);
  const auto first = run(2);
  const auto second = run(2);
  omp_set_num_threads(max_threads);
  EXPECT_TRUE(first.first.values() == second.first.values());
  for (int a = 0; a < 3; ++a) {
    EXPECT_TRUE(first.second.drag[a].values() == second.second.drag[a].values()) << a;
    EXPECT_TRUE(first.second.drag_times_solids_velocity[a].values() == second.second.drag_times_solids_velocity[a].values()) << a;
    for (std::size_t i = 0; i < serial.second.drag[a].values().size(); ++i)
      EXPECT_NEAR(first.second.drag[a].values()[i], serial.second.drag[a].values()[i],
                  1e-14 * std::abs(serial.second.drag[a].values()[i]));
  }
  for (std::size_t i = 0; i < serial.first.values().size(); ++i)
    EXPECT_NEAR(first.first.values()[i], serial.first.values()[i], 1e-14);
}

TEST(CouplingSettings, RejectsAFloorOutsideZeroOne) {
  CouplingSettings s;
  s.porosity_floor = 1.2;
  EXPECT_THROW(s.validate(), Error);
}

}  // namespace
}  // namespace bedmix::dpm
