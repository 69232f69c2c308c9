#pragma once
// Bed diagnostics, defined once for every model and every reader of their outputs: the two-fluid
// model (tfm::TwoFluidSolver, its timeseries.csv), the CFD-DEM runs (sim/dpm_run.cpp, its
// timeseries.csv) and the post-processing that averages those files (bedmix study's study.csv,
// bedmix report's bed.csv).
//
//  - row mean: the plane (horizontal) mean of a cell quantity over the cells (i, j, k) of row k,
//    summed with i outer and j inner, then divided by the number of cells of the row;
//  - bed height: the bottom of the first cell row (going up from the bottom of the grid) whose
//    row-mean solids fraction is below `bed_surface_solids_fraction` (0.1), m above the bottom of
//    the grid; the height of the grid if no row is; a cell-size resolution;
//  - distributor pressure: the row mean of the pressure of the bottom cells extrapolated to the
//    bottom face with the local gradient, 1.5 p(i, j, 0) - 0.5 p(i, j, 1) (p(i, j, 0) with one row);
//    each model's pressure drop subtracts its outlet pressure from it (tfm: 0; dpm: the row mean of
//    the top row and the gas hydrostatic head between them);
//  - bed solids fraction: the solids volume over the volume below the bed height (0 without a bed);
//  - time-series mean: the mean over the second half of a series, samples [n/2, n) (a run's
//    reported mean pressure drop, study.csv's and bed.csv's mean_* columns), of its finite values.
//
// Header and source only take plain data (a grid and a cell accessor, spans), so that the solvers
// (tfm below sim) and the CLI use the same definitions.
#include <cmath>
#include <cstddef>
#include <optional>
#include <span>
#include <vector>

#include "fluid/grid.hpp"

namespace bedmix::fluid {

/// The row-mean solids fraction below which a row is above the bed (bed_height()).
inline constexpr double bed_surface_solids_fraction = 0.1;

/// The row means of value(Index3) over the grid's cell rows (one per k, bottom first): the sum over
/// i (outer) and j (inner) divided by the number of cells of a row.
template <class F>
std::vector<double> row_means(const Grid& grid, F&& value) {
  const double per_row = static_cast<double>(grid.cells[0] * grid.cells[1]);
  std::vector<double> means(static_cast<std::size_t>(grid.cells[2]), 0.0);
  for (int k = 0; k < grid.cells[2]; ++k) {
    double sum = 0.0;
    for (int i = 0; i < grid.cells[0]; ++i)
      for (int j = 0; j < grid.cells[1]; ++j) sum += value(Index3{i, j, k});
    means[static_cast<std::size_t>(k)] = sum / per_row;
  }
  return means;
}

/// The bed height from the row-mean solids fractions (bottom row first) of rows `row_height` high:
/// k * row_height for the first row k whose mean is below `threshold`, rows * row_height if none.
double bed_height(std::span<const double> row_mean_solids_fraction, double row_height,
                  double threshold = bed_surface_solids_fraction);

/// The bed height of a solids fraction field on `grid` (row_means, then bed_height above).
template <class F>
double bed_height(const Grid& grid, F&& solids_fraction, double threshold = bed_surface_solids_fraction) {
  return bed_height(row_means(grid, solids_fraction), grid.h(2), threshold);
}

/// The pressure p(Index3) of the bottom cells extrapolated to the bottom face, row mean (see top).
template <class F>
double distributor_pressure(const Grid& grid, F&& pressure) {
  double sum = 0.0;
  int count = 0;
  for (int i = 0; i < grid.cells[0]; ++i)
    for (int j = 0; j < grid.cells[1]; ++j) {
      const double p0 = pressure(Index3{i, j, 0});
      const double p1 = grid.cells[2] > 1 ? pressure(Index3{i, j, 1}) : p0;
      sum += 1.5 * p0 - 0.5 * p1;
      ++count;
    }
  return sum / count;
}

/// The mean solids fraction of the bed: `solids_volume` over `area` * `bed_height`; 0 if the bed
/// height is not positive.
double bed_solids_fraction(double solids_volume, double area, double bed_height);

/// The mean of the finite values among the second half of `series`, its samples [n/2, n) in order;
/// none if there is no finite value there.
std::optional<double> second_half_mean(std::span<const double> series);

}  // namespace bedmix::fluid
