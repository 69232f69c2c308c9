#pragma once
// Settings the CFD-DEM tests share: the gas solver and the coupling for a given gas.
#include "dpm/coupled_solver.hpp"
#include "fluid/gas.hpp"

namespace bedmix::dpm::test {

/// The gas solver for `gas`, at most `max_outer` outer iterations per step; a step that has not
/// converged by then is accepted (the coupled tests check the physics, not each step's residual).
inline fluid::GasSolverSettings gas_solver_settings(const fluid::GasProperties& gas, int max_outer) {
  fluid::GasSolverSettings gs;
  gs.density = gas.density;
  gs.viscosity = gas.viscosity;
  gs.max_outer_iterations = max_outer;
  gs.fail_if_not_converged = false;
  return gs;
}

/// The coupling (default drag law and porosity floor); the gas properties are the gas solver's.
inline CouplingSettings coupling_settings(const fluid::GasProperties& /*gas*/) { return CouplingSettings{}; }

}  // namespace bedmix::dpm::test
