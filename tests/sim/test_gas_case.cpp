#include <gtest/gtest.h>

#include "config/case_file.hpp"
#include "sim/gas_case.hpp"
#include "support/error_message.hpp"

namespace bedmix::sim {
namespace {

using test::message_of;

using fluid::Index3;

TEST(GasCase, ReadsThePapersBed) {
  auto c = config::CaseFile::from_string(R"([grid]
cells = [20, 120]
[gas]
pressure = 64e5
temperature = 293.15
viscosity = 1.8e-5
excess_velocity = 0.177
[drag]
model = "gidaspow_1994"
)", "case.toml");
  const GasCase g = read_gas_case(c.root());
  EXPECT_NO_THROW(c.check_unused());
  EXPECT_EQ(g.grid.dimension, 2);
  EXPECT_EQ(g.grid.cells, (Index3{20, 1, 120}));
  EXPECT_NEAR(g.gas.properties().density, 76.1, 0.1);
  EXPECT_EQ(g.drag.model, closures::DragModel::gidaspow_1994);
  // u_mf(64 bar) = 0.057 m/s (PHYSICS.md) + 0.177
  EXPECT_NEAR(g.gas.inlet_velocity({1e-3, 925.0, 0.4}, constants::standard_gravity), 0.234, 0.002);
}

TEST(GasCase, DefaultsAnd3D) {
  auto c = config::CaseFile::from_string("[grid]\ncells = [10, 10, 60]\n[gas]\nsuperficial_velocity = 0.5\nviscosity_model = \"sutherland\"\n", "case.toml");
  const GasCase g = read_gas_case(c.root());
  EXPECT_EQ(g.grid.dimension, 3);
  EXPECT_EQ(g.grid.cells, (Index3{10, 10, 60}));
  EXPECT_DOUBLE_EQ(g.gas.pressure, 1e5);
  EXPECT_TRUE(g.gas.sutherland);
  EXPECT_NEAR(g.gas.viscosity, 1.81e-5, 0.02e-5);
  EXPECT_EQ(g.drag.model, closures::DragModel::beetstra_2007);
  EXPECT_DOUBLE_EQ(g.gas.inlet_velocity({1e-3, 925.0, 0.4}, constants::standard_gravity), 0.5);
}

TEST(GasCase, BadValuesSayWhereAndWhat) {
  const auto read = [](const std::string& text) {
    return message_of([&] {
      auto c = config::CaseFile::from_string(text, "case.toml");
      read_gas_case(c.root());
    });
  };
  EXPECT_NE(read("[grid]\ncells = [20]\n").find("2 (x, z) or 3"), std::string::npos);
  EXPECT_NE(read("[grid]\ncells = [20, 0]\n").find("case.toml:2"), std::string::npos);
  EXPECT_NE(read("[gas]\npressure = -1\n").find("gas.pressure"), std::string::npos);
  EXPECT_NE(read("[gas]\nsuperficial_velocity = 0.3\nexcess_velocity = 0.1\n").find("not both"), std::string::npos);
  EXPECT_NE(read("[gas]\nviscosity_model = \"sutherland\"\nviscosity = 1e-5\n").find("remove one"), std::string::npos);
  EXPECT_NE(read("[drag]\nmodel = \"beetstra\"\n").find("did you mean 'beetstra_2007'"), std::string::npos);
  auto c = config::CaseFile::from_string("[gas]\npressure = 1e5\n", "case.toml");
  const GasCase g = read_gas_case(c.root());
  EXPECT_NE(message_of([&] { g.gas.inlet_velocity({1e-3, 925.0, 0.4}, constants::standard_gravity); }).find("no gas inflow"), std::string::npos);
}

}  // namespace
}  // namespace bedmix::sim
