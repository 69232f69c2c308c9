#include "sim/dpm_case.hpp"

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <string_view>

#include "core/constants.hpp"
#include "core/error.hpp"

namespace bedmix::sim {

DpmCase read_dpm_case(config::CaseFile& file) {
  DpmCase d;
  d.dem = read_dem_case(file);
  const DemCase& c = d.dem;
  if (c.particles.size() == 0) throw Error("the case has no particles", "[particles]", "add particles");
  config::Table root = file.root();
  d.gas = read_gas_case(root);
  const config::Table dpm_table = root.table("dpm");
  const config::Table numerics = root.table("numerics");
  d.substeps = static_cast<int>(dpm_table.integer("substeps", 10, config::Range::closed(1, 1e6)));
  dpm::CouplingSettings& cs = d.coupling;
  cs.porosity_floor = dpm_table.number("porosity_floor", 0.3, config::Range::open(0.0, 1.0));
  static constexpr std::array<std::string_view, 3> mappings{"tent", "diffused", "two_grid"};
  const std::string mapping = dpm_table.choice("porosity_mapping", "tent", mappings);
  if (mapping == "diffused")
    cs.diffusion_length = dpm_table.number("diffusion_length", 3.0 * 2.0 * c.particles.radius.at(0), config::Range::positive());
  if (mapping == "two_grid")
    cs.coarsening = static_cast<int>(dpm_table.integer("coarsening", 2, config::Range::closed(2, 1000)));
  fluid::GasSolverSettings& gs = d.gas_solver;
  gs.max_outer_iterations =
      static_cast<int>(numerics.integer("max_outer_iterations", gs.max_outer_iterations, config::Range::closed(1, 1000)));
  gs.outer_tolerance = numerics.number("outer_tolerance", gs.outer_tolerance, config::Range::open(0.0, 1.0));
  // false: a fixed number of outer iterations, the last iterate accepted (bench/results/dpm.md).
  gs.fail_if_not_converged = numerics.boolean("require_convergence", gs.fail_if_not_converged);
  gs.pressure_solver = lookup(fluid::pressure_solvers, numerics.string("pressure_solver", "auto"),
                              "pressure solver", numerics.where("pressure_solver"));
  if (!fluid::pressure_solver_available(gs.pressure_solver))
    throw Error(fmt::format("pressure solver \"{}\" needs hypre, which this build of bedmix does not have",
                            name_of(fluid::pressure_solvers, gs.pressure_solver)),
                numerics.where("pressure_solver"),
                "choose another (e.g. \"auto\"), or install libhypre-dev and libopenmpi-dev (bash scripts/setup.sh) "
                "and build again");
  // OpenMP threads of the gas solver's loops (the band solves stay serial); the results are the
  // same bits for any count (GasSolver.TwoThreadsGiveTheSameBitsAsOne). Default 1: on busy cores
  // a second thread waits for a descheduled one (docs/fluid.md).
  gs.threads = static_cast<int>(numerics.integer("threads", 1, config::Range::closed(1, 1024)));
  d.settle_time = root.table("settle").number("time", 0.0, config::Range::non_negative());
  file.check_unused();

  const fluid::GasProperties gas = d.gas.gas.properties();
  const double particle_density =
      c.particles.mass[0] / (4.0 / 3.0 * constants::pi * std::pow(c.particles.radius[0], 3));
  d.inlet_velocity = d.gas.gas.inlet_velocity({2.0 * c.particles.radius[0], particle_density, 0.4}, norm(c.solver.gravity));
  const Box box = c.solver.domain.box;
  const fluid::Index3 n = d.gas.grid.cells;
  d.grid = d.gas.grid.dimension == 2 ? fluid::Grid::planar(box, n[0], n[2]) : fluid::Grid::box(box, n[0], n[1], n[2]);
  for (int a = 0; a < 3; ++a)
    if (cs.coarsening > 1 && d.grid.is_active(a) && d.grid.count(a) % cs.coarsening != 0)
      throw Error(fmt::format("the two-grid mapping needs [grid] cells divisible by coarsening = {} (axis {} has {})",
                              cs.coarsening, a, d.grid.count(a)),
                  dpm_table.where("coarsening"), "change [grid] cells or [dpm] coarsening");
  gs.density = gas.density;
  gs.viscosity = gas.viscosity;
  gs.gravity = c.solver.gravity;
  cs.drag = d.gas.drag.model;
  return d;
}

}  // namespace bedmix::sim
