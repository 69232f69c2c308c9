#pragma once
// The reader of a CFD-DEM case (model = "dpm"): the DEM keys of a DEM case (sim/dem_case.hpp;
// [time] step is the DEM step, [time] end the time with the gas on), the gas keys of
// sim/gas_case.hpp ([grid], [gas], [drag]) and
//   [settle] time = 0          s of DEM alone (gravity, no gas) before the gas is switched on
//   [dpm] substeps = 10        DEM steps per gas step (gas step = substeps * time.step)
//         porosity_floor = 0.3 lower bound of the mapped gas fraction
//         porosity_mapping = "tent" ("diffused": Gaussian smoothing of diffusion_length = 3 d_p;
//                            "two_grid": kernel D on coarse cells of coarsening = 2 gas cells per axis)
//   [numerics] max_outer_iterations = 20, outer_tolerance = 1e-6   the gas solver's outer iterations
//         require_convergence = true   false: accept the last iterate (a fixed iteration count)
//         pressure_solver = "auto"     one of fluid::pressure_solvers
//         threads = 1                  OpenMP threads of the gas solver's loops (same results)
// (docs/case-files.md, "CFD-DEM cases"; the old names of renamed keys, sim/case_schema.hpp, with a warning).
#include "config/case_file.hpp"
#include "dpm/coupling.hpp"
#include "fluid/gas_solver.hpp"
#include "fluid/grid.hpp"
#include "sim/dem_case.hpp"
#include "sim/gas_case.hpp"

namespace bedmix::sim {

/// A CFD-DEM case read from its file (every key; check_unused() done): the DEM case, the gas keys,
/// the grid over the DEM box, the gas-solver and coupling settings, the inlet velocity.
struct DpmCase {
  DemCase dem;
  GasCase gas;
  fluid::Grid grid;
  fluid::GasSolverSettings gas_solver;
  dpm::CouplingSettings coupling;
  int substeps = 10;
  double settle_time = 0.0;     ///< s
  double inlet_velocity = 0.0;  ///< superficial, m/s
};
DpmCase read_dpm_case(config::CaseFile& file);

}  // namespace bedmix::sim
