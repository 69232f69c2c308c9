#pragma once
// The case-file keys of the gas phase, read into typed structs with range checks (SI units):
//   [grid]  cells = [20, 120]        (2D, x-z)  or  [10, 10, 60]  (3D)
//   [gas]   pressure = 1e5           Pa, operating (absolute) pressure
//           temperature = 293.15     K
//           viscosity = 1.8e-5       Pa s (viscosity_model = "constant", the default)
//           viscosity_model = "sutherland"  (air, from the temperature; then no viscosity key)
//           molar_mass = 0.0289644   kg/mol (air, ISO 2533)
//           superficial_velocity = 0.44  m/s  | excess_velocity = 0.177  m/s above the Ergun u_mf
//   [drag]  model = "beetstra_2007"  (closures::drag_models)
// The TFM and DPM readers (sim/tfm_case.hpp, sim/dpm_case.hpp) call read_gas_case and add their own
// keys ([domain], [time], [particles]...). The solvers take the typed values, never the file.
#include <optional>

#include "closures/drag.hpp"
#include "config/case_file.hpp"
#include "fluid/gas.hpp"
#include "fluid/grid.hpp"

namespace bedmix::sim {

struct GridSpec {
  int dimension = 2;
  fluid::Index3 cells{20, 1, 120};  ///< cells[1] == 1 in 2D
};

struct GasSpec {
  double pressure = 1e5;        ///< Pa
  double temperature = 293.15;  ///< K
  double molar_mass = constants::molar_mass_air;
  bool sutherland = false;      ///< viscosity from Sutherland's law at `temperature`
  double viscosity = 1.8e-5;    ///< Pa s (the value used, also when from Sutherland)
  std::optional<double> superficial_velocity;  ///< m/s
  std::optional<double> excess_velocity;       ///< m/s above u_mf(Ergun)

  fluid::GasProperties properties() const {
    return {fluid::ideal_gas_density(pressure, temperature, molar_mass), viscosity};
  }
  /// The inflow: superficial_velocity, or u_mf(Ergun, `bed`, the case's gravity of magnitude
  /// `gravity` in m/s2) + excess_velocity. Throws an input Error if the case gives neither.
  double inlet_velocity(const fluid::PackedBed& bed, double gravity) const;
};

struct DragSpec {
  closures::DragModel model = closures::DragModel::beetstra_2007;
  closures::DragLaw law() const { return closures::drag_law(model); }
};

struct GasCase {
  GridSpec grid;
  GasSpec gas;
  DragSpec drag;
};

GridSpec read_grid(const config::Table& grid_table);
GasSpec read_gas(const config::Table& gas_table);
DragSpec read_drag(const config::Table& drag_table);
/// Reads [grid], [gas] and [drag] of a case's root table.
GasCase read_gas_case(const config::Table& root);

}  // namespace bedmix::sim
