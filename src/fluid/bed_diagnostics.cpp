// The bed diagnostics (fluid/bed_diagnostics.hpp: the definitions).
#include "fluid/bed_diagnostics.hpp"

namespace bedmix::fluid {

double bed_height(std::span<const double> row_mean_solids_fraction, double row_height, double threshold) {
  const std::size_t rows = row_mean_solids_fraction.size();
  for (std::size_t k = 0; k < rows; ++k)
    if (row_mean_solids_fraction[k] < threshold) return static_cast<double>(k) * row_height;
  return static_cast<double>(rows) * row_height;
}

double bed_solids_fraction(double solids_volume, double area, double bed_height) {
  return bed_height > 0.0 ? solids_volume / (area * bed_height) : 0.0;
}

std::optional<double> second_half_mean(std::span<const double> series) {
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t k = series.size() / 2; k < series.size(); ++k)
    if (std::isfinite(series[k])) {
      sum += series[k];
      ++n;
    }
  if (n == 0) return std::nullopt;
  return sum / static_cast<double>(n);
}

}  // namespace bedmix::fluid
