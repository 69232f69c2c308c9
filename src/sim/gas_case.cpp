#include "sim/gas_case.hpp"

#include <array>
#include <string_view>

#include <fmt/format.h>

#include "core/error.hpp"

namespace bedmix::sim {

using config::Range;

GridSpec read_grid(const config::Table& t) {
  const std::vector<long long> cells = t.integers("cells", {20, 120}, Range::closed(1, 100000));
  GridSpec g;
  if (cells.size() == 2) {
    g.dimension = 2;
    g.cells = {static_cast<int>(cells[0]), 1, static_cast<int>(cells[1])};
  } else if (cells.size() == 3) {
    g.dimension = 3;
    g.cells = {static_cast<int>(cells[0]), static_cast<int>(cells[1]), static_cast<int>(cells[2])};
  } else {
    t.fail("cells", fmt::format("{} needs 2 (x, z) or 3 (x, y, z) cell counts, not {}", t.key_path("cells"), cells.size()),
           "write e.g. cells = [20, 120] or cells = [10, 10, 60]");
  }
  const double total = static_cast<double>(g.cells[0]) * g.cells[1] * g.cells[2];
  if (total > 5e7)
    t.fail("cells", fmt::format("{:.3g} cells is more than this solver handles (5e7)", total), "use a coarser grid");
  return g;
}

GasSpec read_gas(const config::Table& t) {
  GasSpec s;
  s.pressure = t.number("pressure", 1e5, Range::open_closed(0.0, 1e9));
  s.temperature = t.number("temperature", 293.15, Range::open(0.0, 5000.0));
  s.molar_mass = t.number("molar_mass", constants::molar_mass_air, Range::open(0.0, 1.0));
  static constexpr std::array<std::string_view, 2> viscosity_models{"constant", "sutherland"};
  s.sutherland = t.choice("viscosity_model", "constant", viscosity_models) == "sutherland";
  if (s.sutherland) {
    if (t.has("viscosity"))
      t.fail("viscosity", "gas.viscosity is given although gas.viscosity_model = \"sutherland\" computes it",
             "remove one of them");
    s.viscosity = fluid::sutherland_viscosity_air(s.temperature);
  } else {
    s.viscosity = t.number("viscosity", 1.8e-5, Range::open_closed(0.0, 1.0));
  }
  s.superficial_velocity = t.optional_number("superficial_velocity", Range::open_closed(0.0, 1e3));
  s.excess_velocity = t.optional_number("excess_velocity", Range::closed(0.0, 1e3));
  if (s.superficial_velocity && s.excess_velocity)
    t.fail("excess_velocity", "give either gas.superficial_velocity or gas.excess_velocity, not both",
           "remove one of them");
  return s;
}

double GasSpec::inlet_velocity(const fluid::PackedBed& bed, double gravity) const {
  if (superficial_velocity) return *superficial_velocity;
  if (excess_velocity) return fluid::ergun_minimum_fluidization_velocity(properties(), bed, gravity) + *excess_velocity;
  throw Error("the case gives no gas inflow", "[gas]",
              "set gas.superficial_velocity (m/s) or gas.excess_velocity (m/s above the Ergun u_mf)");
}

DragSpec read_drag(const config::Table& t) {
  DragSpec d;
  const std::string name = t.string("model", "beetstra_2007");
  d.model = lookup(closures::drag_models, name, "drag model", t.where("model"));
  return d;
}

GasCase read_gas_case(const config::Table& root) {
  return {read_grid(root.table("grid")), read_gas(root.table("gas")), read_drag(root.table("drag"))};
}

}  // namespace bedmix::sim
