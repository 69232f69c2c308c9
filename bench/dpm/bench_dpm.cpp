// Wall time per simulated second of the CFD-DEM paper bed, split between the DEM sub-steps, the
// particle-grid mapping (porosity, drag, forces) and the gas solver (bench/results/dpm.md).
//
//   bench_dpm paper [PRESSURE_PA] [SETTLE_S] [WARM_S] [MEASURE_S] [GAS_OUTER_ITERATIONS] [PRESSURE_SOLVER]
//       cases/paper/dpm.toml (18,000 particles, 10 x 10 x 60 cells) at PRESSURE (2e5): settle (DEM
//       alone), run WARM_S with the gas on, then time MEASURE_S. GAS_OUTER_ITERATIONS > 0: at most
//       that many outer iterations per gas step, the last accepted (numerics.require_convergence =
//       false); 0: the case's. PRESSURE_SOLVER: numerics.pressure_solver (default or "case": the case's).
//       Further arguments KEY=VALUE are set in the case as `bedmix run --set` would (e.g. dem.skin=2e-4).
//   bench_dpm scale [PARTICLES] [GAS_STEPS]
//       a lattice bed of PARTICLES 1 mm spheres (1,000,000: 100^3 in 0.1 x 0.1 x 0.1 m of a 0.1 x 0.1 x
//       0.3 m box, 40 x 40 x 120 cells), u_mf + 0.177 m/s at 2 bar, GAS_STEPS (4) steps of the paper's
//       5 x 2e-5 s; times per simulated second extrapolated.
// Both print wall and process-CPU seconds (the machine is shared: CPU / wall shows the share got).
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <ctime>
#include <string>
#include <vector>

#include "config/case_file.hpp"
#include "core/constants.hpp"
#include "dpm/coupled_solver.hpp"
#include "sim/dpm_run.hpp"

namespace {

using namespace bedmix;
using Clock = std::chrono::steady_clock;

double cpu_seconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

struct Split {
  double wall = 0.0, cpu = 0.0, dem = 0.0, mapping = 0.0, gas = 0.0, simulated = 0.0;
  double dem_cpu = 0.0, mapping_cpu = 0.0, gas_cpu = 0.0;
  long steps = 0, outer = 0, pressure = 0;
  long long dem_steps = 0, list_builds = 0;
};

Split time_steps(dpm::CoupledSolver& solver, double dt, long steps) {
  Split s;
  const auto t0 = Clock::now();
  const double c0 = cpu_seconds();
  const long long steps0 = solver.dem().step_count(), builds0 = solver.dem().rebuild_count();
  for (long k = 0; k < steps; ++k) {
    const auto r = solver.step(dt);
    s.dem += r.dem_seconds;
    s.mapping += r.mapping_seconds;
    s.gas += r.gas_seconds;
    s.dem_cpu += r.dem_cpu_seconds;
    s.mapping_cpu += r.mapping_cpu_seconds;
    s.gas_cpu += r.gas_cpu_seconds;
    s.outer += r.gas.outer_iterations;
    s.pressure += r.gas.pressure_iterations;
  }
  s.wall = std::chrono::duration<double>(Clock::now() - t0).count();
  s.cpu = cpu_seconds() - c0;
  s.simulated = dt * static_cast<double>(steps);
  s.steps = steps;
  s.dem_steps = solver.dem().step_count() - steps0;
  s.list_builds = solver.dem().rebuild_count() - builds0;
  return s;
}

void print(const char* what, const Split& s, std::size_t particles) {
  const double per = 1.0 / s.simulated;
  fmt::print("{}: {} particles, {} gas steps ({:.4g} s simulated), {:.2f} outer and {:.2f} pressure iterations per step\n",
             what, particles, s.steps, s.simulated, static_cast<double>(s.outer) / static_cast<double>(s.steps),
             static_cast<double>(s.pressure) / static_cast<double>(s.steps));
  fmt::print("  per simulated second: wall {:.1f} s (DEM {:.1f} s, mapping {:.1f} s, gas {:.1f} s), process CPU {:.1f} s "
             "(DEM {:.1f} s, mapping {:.1f} s, gas {:.1f} s)\n",
             s.wall * per, s.dem * per, s.mapping * per, s.gas * per, s.cpu * per, s.dem_cpu * per, s.mapping_cpu * per,
             s.gas_cpu * per);
  fmt::print("  DEM: {} steps, {} neighbour-list builds (one per {:.1f} steps)\n", s.dem_steps, s.list_builds,
             s.list_builds > 0 ? static_cast<double>(s.dem_steps) / static_cast<double>(s.list_builds) : 0.0);
}

dpm::CoupledSolver make_solver(sim::DpmCase& d) {
  return dpm::CoupledSolver(d.grid, fluid::Boundaries::fluidized_bed(d.inlet_velocity), d.gas_solver, d.coupling,
                            dem::Solver(d.dem.solver, std::move(d.dem.particles)), d.substeps);
}

int paper(double pressure, double settle, double warm, double measure, int outer, const std::string& pressure_solver,
          const std::vector<std::string>& overrides) {
  auto file = config::CaseFile::from_file(std::string(BEDMIX_SOURCE_DIR) + "/cases/paper/dpm.toml");
  file.set(fmt::format("gas.pressure={}", pressure));
  for (const std::string& o : overrides) file.set(o);
  if (outer > 0) {
    file.set(fmt::format("numerics.max_outer_iterations={}", outer));
    file.set("numerics.require_convergence=false");
  }
  if (!pressure_solver.empty()) file.set(fmt::format("numerics.pressure_solver=\"{}\"", pressure_solver));
  sim::DpmCase d = sim::read_dpm_case(file);
  dem::Solver dem_solver(d.dem.solver, std::move(d.dem.particles));
  const auto t0 = Clock::now();
  const double c0 = cpu_seconds();
  const long settle_steps = std::lround(settle / d.dem.dt);
  for (long k = 0; k < settle_steps; ++k) dem_solver.step(d.dem.dt);
  const double settle_wall = std::chrono::duration<double>(Clock::now() - t0).count();
  fmt::print("settling {:.3g} s ({} DEM steps): wall {:.1f} s, CPU {:.1f} s, kinetic energy {:.3g} J\n", settle,
             settle_steps, settle_wall, cpu_seconds() - c0, dem_solver.energies().kinetic());
  const std::size_t n = dem_solver.particles().size();
  dpm::CoupledSolver solver(d.grid, fluid::Boundaries::fluidized_bed(d.inlet_velocity), d.gas_solver, d.coupling,
                            std::move(dem_solver), d.substeps);
  const double dt = d.dem.dt * d.substeps;
  print("warm-up (gas on)", time_steps(solver, dt, std::lround(warm / dt)), n);
  print("measured", time_steps(solver, dt, std::lround(measure / dt)), n);
  double mean_z = 0.0;
  for (const Vec3& x : solver.dem().particles().x) mean_z += x.z;
  // FNV-1a over the bytes of the positions and velocities: equal hashes, the same trajectory bit for bit.
  std::uint64_t hash = 1469598103934665603ull;
  const auto& p = solver.dem().particles();
  for (const auto* a : {&p.x, &p.v})
    for (const Vec3& x : *a)
      for (double c : {x.x, x.y, x.z}) {
        std::uint64_t bits = 0;
        std::memcpy(&bits, &c, sizeof bits);
        for (int b = 0; b < 8; ++b) hash = (hash ^ ((bits >> (8 * b)) & 0xffu)) * 1099511628211ull;
      }
  fmt::print("mean particle height {:.4g} m at t = {:.4g} s, state hash {:016x} (order of the particles included)\n",
             mean_z / static_cast<double>(n), solver.time(), hash);
  return 0;
}

int scale(long particles, long steps) {
  const long side = std::lround(std::cbrt(static_cast<double>(particles)));
  const double l = side * 1e-3;
  const std::string text = fmt::format(R"(model = "dpm"
[domain]
lower = [0.0, 0.0, 0.0]
upper = [{0}, {0}, {1}]
[time]
step = 2e-5
end = 1.0
[particles]
diameter = 1e-3
density = 925.0
[particles.fill]
upper = [{0}, {0}, {0}]
count = {2}
arrangement = "lattice"
[grid]
cells = [{3}, {3}, {4}]
[gas]
pressure = 2e5
excess_velocity = 0.177
[dpm]
substeps = 5
)", l, 3.0 * l, side * side * side, std::lround(l / 2.5e-3), std::lround(3.0 * l / 2.5e-3));
  auto file = config::CaseFile::from_string(text, "scale.toml");
  sim::DpmCase d = sim::read_dpm_case(file);
  const auto t0 = Clock::now();
  const std::size_t n = d.dem.particles.size();
  dpm::CoupledSolver solver = make_solver(d);
  fmt::print("set-up of {} particles, {} cells: {:.1f} s, DEM memory {:.0f} MB\n", n, solver.grid().cell_count(),
             std::chrono::duration<double>(Clock::now() - t0).count(), solver.dem().bytes() / 1e6);
  const double dt = d.dem.dt * d.substeps;
  print("first step", time_steps(solver, dt, 1), n);
  print("measured", time_steps(solver, dt, steps), n);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string mode = argc > 1 ? argv[1] : "paper";
  const auto arg = [&](int k, double fallback) { return argc > k ? std::stod(argv[k]) : fallback; };
  try {
    if (mode == "scale") return scale(std::lround(arg(2, 1e6)), std::lround(arg(3, 4)));
    std::string solver = argc > 7 ? std::string(argv[7]) : std::string();
    if (solver == "case") solver.clear();
    return paper(arg(2, 2e5), arg(3, 0.3), arg(4, 0.02), arg(5, 0.05), static_cast<int>(arg(6, 0)), solver,
                 std::vector<std::string>(argv + std::min(argc, 8), argv + argc));
  } catch (const std::exception& e) {
    fmt::print(stderr, "bench_dpm: {}\n", e.what());
    return 1;
  }
}
