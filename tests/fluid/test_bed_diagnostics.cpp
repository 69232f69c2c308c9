// fluid/bed_diagnostics.hpp: the bed diagnostics on small fields and series with hand-computed values.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "fluid/bed_diagnostics.hpp"

namespace bedmix::fluid {
namespace {

// 2 x 1 x 4 cells of 0.01 m; cell value by (i, k).
Grid small_grid() {
  Grid g;
  g.dimension = 2;
  g.cells = {2, 1, 4};
  g.spacing = {0.01, 0.02, 0.01};
  return g;
}

// solids fraction per row: (0.6 + 0.5)/2 = 0.55, (0.3 + 0.1)/2 = 0.2, (0.1 + 0.05)/2 = 0.075, (0 + 0)/2 = 0
double solids(const Index3& c) {
  static const double v[4][2] = {{0.6, 0.5}, {0.3, 0.1}, {0.1, 0.05}, {0.0, 0.0}};
  return v[c[2]][c[0]];
}

TEST(BedDiagnostics, RowMeansArePlaneMeans) {
  const std::vector<double> m = row_means(small_grid(), solids);
  ASSERT_EQ(m.size(), 4u);
  EXPECT_DOUBLE_EQ(m[0], 0.55);
  EXPECT_DOUBLE_EQ(m[1], 0.2);
  EXPECT_DOUBLE_EQ(m[2], 0.075);
  EXPECT_EQ(m[3], 0.0);
}

TEST(BedDiagnostics, BedHeightIsTheBottomOfTheFirstRowBelowTheThreshold) {
  const Grid g = small_grid();
  // row 2 (mean 0.075) is the first below 0.1: its bottom is 2 cells = 0.02 m up
  EXPECT_DOUBLE_EQ(bed_height(g, solids), 0.02);
  EXPECT_DOUBLE_EQ(bed_height(g, solids, 0.3), 0.01);   // row 1 (0.2)
  EXPECT_DOUBLE_EQ(bed_height(g, solids, 0.6), 0.0);    // row 0 (0.55)
  EXPECT_DOUBLE_EQ(bed_height(g, solids, 0.0), 0.04);   // none: the height of the grid
  const std::vector<double> rows{0.5, 0.4, 0.09};
  EXPECT_DOUBLE_EQ(bed_height(rows, 0.005), 0.01);
  EXPECT_EQ(bed_surface_solids_fraction, 0.1);
}

TEST(BedDiagnostics, DistributorPressureExtrapolatesTheBottomRow) {
  const Grid g = small_grid();
  // column 0: p0 = 100, p1 = 80 -> 110; column 1: p0 = 60, p1 = 40 -> 70; mean 90
  const auto p = [](const Index3& c) { return c[2] == 0 ? (c[0] == 0 ? 100.0 : 60.0) : (c[0] == 0 ? 80.0 : 40.0); };
  EXPECT_DOUBLE_EQ(distributor_pressure(g, p), 90.0);
  Grid one = g;
  one.cells = {2, 1, 1};  // a single row: its own pressure
  EXPECT_DOUBLE_EQ(distributor_pressure(one, p), 80.0);
}

TEST(BedDiagnostics, BedSolidsFractionIsTheSolidsVolumeBelowTheBedHeight) {
  EXPECT_DOUBLE_EQ(bed_solids_fraction(3e-6, 1e-4, 0.05), 0.6);  // 3e-6 m3 / (1e-4 m2 * 0.05 m)
  EXPECT_EQ(bed_solids_fraction(3e-6, 1e-4, 0.0), 0.0);
}

TEST(BedDiagnostics, SecondHalfMeanOfASeries) {
  // 5 samples: the second half is [2, 5): (3 + 4 + 8) / 3 = 5
  EXPECT_DOUBLE_EQ(*second_half_mean(std::vector<double>{1, 2, 3, 4, 8}), 5.0);
  // 4 samples: [2, 4): (10 + 20) / 2
  EXPECT_DOUBLE_EQ(*second_half_mean(std::vector<double>{100, 200, 10, 20}), 15.0);
  EXPECT_DOUBLE_EQ(*second_half_mean(std::vector<double>{7}), 7.0);
  // non-finite values (a line being written) are left out of the mean
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_DOUBLE_EQ(*second_half_mean(std::vector<double>{1, 2, 4, nan}), 4.0);
  EXPECT_FALSE(second_half_mean(std::vector<double>{1, 2, nan, nan}).has_value());
  EXPECT_FALSE(second_half_mean(std::vector<double>{}).has_value());
}

}  // namespace
}  // namespace bedmix::fluid
