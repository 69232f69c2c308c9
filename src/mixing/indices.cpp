#include "mixing/indices.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <numeric>
#include <string>

#include <Eigen/Dense>

#include "core/constants.hpp"
#include "core/error.hpp"
#include "core/rng.hpp"

namespace bedmix::mixing {

double average_height_index(std::span<const double> height, std::span<const std::uint8_t> white) {
  double sum_all = 0, sum_white = 0;
  std::size_t n_white = 0;
  for (std::size_t i = 0; i < height.size(); ++i) {
    sum_all += height[i];
    if (white[i]) {
      sum_white += height[i];
      ++n_white;
    }
  }
  if (n_white == 0 || height.empty()) {
    throw Error("average height: no white particles", {}, "colour at least one particle white");
  }
  const double mean_all = sum_all / static_cast<double>(height.size());
  if (!(mean_all > 0)) {
    throw Error("average height: the mean height of all particles above the lower bound of the box is " +
                    std::to_string(mean_all) + " m, so eq 16 cannot be normalised",
                {}, "give a box whose lower bound lies below the particles");
  }
  const double mean_white = sum_white / static_cast<double>(n_white);
  return 2.0 * (mean_white / mean_all - 0.5);  // eqs 16-17
}

CellOccupancy occupy_cells(std::span<const std::uint64_t> cell,
                           std::span<const std::span<const std::uint8_t>> black_by_colouring) {
  const std::size_t n = cell.size();
  const std::size_t colourings = black_by_colouring.size();
  BEDMIX_ASSERT(colourings <= 8);
  CellOccupancy occ;
  occ.particles = n;
  occ.black.resize(colourings);
  occ.black_total.assign(colourings, 0);
  const std::uint64_t top = n == 0 ? 0 : *std::max_element(cell.begin(), cell.end());
  if (n > 0 && top < 4 * static_cast<std::uint64_t>(n)) {
    // Few enough cell numbers: count per cell number, then list the occupied cells in increasing
    // number, exactly as the sort below does, in O(n + cells).
    const std::size_t cells = static_cast<std::size_t>(top) + 1;
    std::vector<std::uint32_t> count(cells, 0);
    std::vector<std::vector<std::uint32_t>> black(colourings, std::vector<std::uint32_t>(cells, 0));
    for (std::size_t i = 0; i < n; ++i) ++count[cell[i]];
    for (std::size_t c = 0; c < colourings; ++c) {
      const std::span<const std::uint8_t> b = black_by_colouring[c];
      std::vector<std::uint32_t>& bc = black[c];
      for (std::size_t i = 0; i < n; ++i) bc[cell[i]] += b[i] ? 1u : 0u;
    }
    for (std::size_t id = 0; id < cells; ++id) {
      if (count[id] == 0) continue;
      occ.count.push_back(count[id]);
      for (std::size_t c = 0; c < colourings; ++c) {
        occ.black[c].push_back(black[c][id]);
        occ.black_total[c] += black[c][id];
      }
    }
    return occ;
  }
  // Pack (cell, colour bits) into one key and sort: runs of equal cell then give the counts.
  std::vector<std::uint64_t> key(n);
  for (std::size_t i = 0; i < n; ++i) {
    std::uint64_t bits = 0;
    for (std::size_t c = 0; c < colourings; ++c) bits |= static_cast<std::uint64_t>(black_by_colouring[c][i] ? 1 : 0) << c;
    key[i] = (cell[i] << 8) | bits;
  }
  std::sort(key.begin(), key.end());
  for (std::size_t i = 0; i < n;) {
    const std::uint64_t c = key[i] >> 8;
    std::uint32_t m = 0;
    std::array<std::uint32_t, 8> b{};
    for (; i < n && (key[i] >> 8) == c; ++i) {
      ++m;
      for (std::size_t k = 0; k < colourings; ++k) b[k] += static_cast<std::uint32_t>((key[i] >> k) & 1u);
    }
    occ.count.push_back(m);
    for (std::size_t k = 0; k < colourings; ++k) {
      occ.black[k].push_back(b[k]);
      occ.black_total[k] += b[k];
    }
  }
  return occ;
}

LaceyResult lacey_index(std::span<const std::uint64_t> cell, std::span<const std::uint8_t> black, int min_per_cell,
                        LaceyVariant variant) {
  const std::array<std::span<const std::uint8_t>, 1> colourings{black};
  return lacey_from_occupancy(occupy_cells(cell, colourings), 0, min_per_cell, variant);
}

LaceyResult lacey_from_occupancy(const CellOccupancy& occupancy, std::size_t colouring, int min_per_cell,
                                 LaceyVariant variant) {
  const std::size_t n = occupancy.particles;
  const std::size_t black_total = occupancy.black_total[colouring];
  std::vector<std::size_t> count, count_black;
  const auto threshold = static_cast<std::uint32_t>(std::max(min_per_cell, 1));
  for (std::size_t c = 0; c < occupancy.count.size(); ++c) {
    if (occupancy.count[c] >= threshold) {
      count.push_back(occupancy.count[c]);
      count_black.push_back(occupancy.black[colouring][c]);
    }
  }
  LaceyResult r;
  r.cells = count.size();
  r.particles = std::accumulate(count.begin(), count.end(), std::size_t{0});
  const std::size_t counted_black = std::accumulate(count_black.begin(), count_black.end(), std::size_t{0});
  if (r.cells < 2) {
    throw Error("Lacey index: " + std::to_string(r.cells) + " cell(s) hold at least " +
                    std::to_string(min_per_cell) + " particles; eq 18 needs at least 2",
                {}, "use more (smaller) Lacey cells or a smaller min_per_cell");
  }
  const double nc = static_cast<double>(r.cells);
  const double np = static_cast<double>(r.particles);
  if (variant == LaceyVariant::paper) {
    r.black_fraction = static_cast<double>(black_total) / static_cast<double>(n);  // bulk phi_m
    double sum = 0;
    for (std::size_t c = 0; c < count.size(); ++c) {
      const double d = static_cast<double>(count_black[c]) / static_cast<double>(count[c]) - r.black_fraction;
      sum += d * d;
    }
    r.variance = sum / (nc - 1.0);                                           // eq 18
    r.unmixed_variance = r.black_fraction * (1.0 - r.black_fraction);        // eq 19
    r.random_variance = r.unmixed_variance / (np / nc);                      // eq 20
  } else {
    r.black_fraction = static_cast<double>(counted_black) / np;
    double sum = 0;
    for (std::size_t c = 0; c < count.size(); ++c) {
      const double m = static_cast<double>(count[c]);
      const double d = static_cast<double>(count_black[c]) / m - r.black_fraction;
      sum += m * d * d;
    }
    r.variance = sum / np;
    r.unmixed_variance = r.black_fraction * (1.0 - r.black_fraction);
    r.random_variance = r.unmixed_variance * (nc - 1.0) / (np - 1.0);
  }
  if (!(r.unmixed_variance > 0)) {
    throw Error("Lacey index: the counted particles all have one colour", {},
                "check the colouring; both colours must be present");
  }
  const double denominator = r.random_variance - r.unmixed_variance;
  if (!(std::abs(denominator) > 1e-12 * r.unmixed_variance)) {
    throw Error("Lacey index: one particle per counted cell, so the mixed and unmixed variances coincide", {},
                "use larger Lacey cells (about 10 particles each)");
  }
  r.index = (r.variance - r.unmixed_variance) / denominator;  // eq 21
  return r;
}

double lacey_paper_expected_random_variance(std::span<const std::size_t> occupancy, double black_fraction) {
  const double total = static_cast<double>(std::accumulate(occupancy.begin(), occupancy.end(), std::size_t{0}));
  double sum = 0;
  // Var(phi_c) for n_c of N drawn without replacement: phi(1-phi)/n_c (N-n_c)/(N-1).
  for (std::size_t m : occupancy) sum += (total - static_cast<double>(m)) / (static_cast<double>(m) * (total - 1.0));
  return black_fraction * (1.0 - black_fraction) * sum / (static_cast<double>(occupancy.size()) - 1.0);
}

namespace {

// Sorts finite doubles ascending: an LSD radix sort (six passes of 11 bits, the passes whose digit
// is the same for all values skipped) of the bit patterns mapped to unsigned integers of the same
// order. The result is the array std::sort gives (it may order -0 and +0 differently, which are
// equal values): several times faster for 10^6 values.
std::vector<double> sorted_values(std::span<const double> values) {
  const std::size_t n = values.size();
  constexpr int bits = 11, passes = 6;
  constexpr std::uint64_t sign = 1ull << 63, mask = (1u << bits) - 1;
  std::vector<std::uint64_t> a(n), b(n);
  std::vector<std::array<std::uint32_t, 1u << bits>> count(passes);
  for (auto& c : count) c.fill(0);
  for (std::size_t i = 0; i < n; ++i) {
    const auto u = std::bit_cast<std::uint64_t>(values[i]);
    const std::uint64_t key = (u & sign) ? ~u : (u | sign);
    a[i] = key;
    for (int p = 0; p < passes; ++p) ++count[static_cast<std::size_t>(p)][(key >> (bits * p)) & mask];
  }
  for (int p = 0; p < passes; ++p) {
    auto& c = count[static_cast<std::size_t>(p)];
    if (n == 0 || c[(a[0] >> (bits * p)) & mask] == n) continue;  // one digit for all: nothing to do
    std::uint32_t offset = 0;
    for (auto& v : c) {
      const std::uint32_t m = v;
      v = offset;
      offset += m;
    }
    for (std::size_t i = 0; i < n; ++i) b[c[(a[i] >> (bits * p)) & mask]++] = a[i];
    a.swap(b);
  }
  std::vector<double> sorted(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint64_t key = a[i];
    sorted[i] = std::bit_cast<double>((key & sign) ? (key & ~sign) : ~key);
  }
  return sorted;
}

}  // namespace

double mean_abs_difference_all_pairs(std::span<const double> values) {
  const std::size_t n = values.size();
  if (n < 2) return 0.0;
  const std::vector<double> sorted = sorted_values(values);
  // Subtract the mean first so that the signed weights do not cancel large offsets.
  const double mean = std::accumulate(sorted.begin(), sorted.end(), 0.0) / static_cast<double>(n);
  long double sum = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const double weight = 2.0 * static_cast<double>(k) - static_cast<double>(n) + 1.0;
    sum += static_cast<long double>(weight) * static_cast<long double>(sorted[k] - mean);
  }
  const double pairs = 0.5 * static_cast<double>(n) * static_cast<double>(n - 1);
  return static_cast<double>(sum) / pairs;
}

namespace {
double distance(const double* a, const double* b, int dimension) {
  double s = 0;
  for (int d = 0; d < dimension; ++d) s += (a[d] - b[d]) * (a[d] - b[d]);
  return std::sqrt(s);
}
}  // namespace

double mean_distance_all_pairs(std::span<const double> coordinates, int dimension) {
  const std::size_t dim = static_cast<std::size_t>(dimension);
  const std::size_t n = coordinates.size() / dim;
  if (n < 2) return 0.0;
  const auto ni = static_cast<std::ptrdiff_t>(n);
  double sum = 0;
  // Rows summed in parallel; the reduction order may vary with threads, but each row is a
  // serial sum and the rows are combined in index order through per-row storage.
  std::vector<double> row(n, 0.0);
#pragma omp parallel for schedule(dynamic, 64)
  for (std::ptrdiff_t i = 0; i < ni; ++i) {
    double s = 0;
    const double* a = coordinates.data() + static_cast<std::size_t>(i) * dim;
    for (std::size_t k = static_cast<std::size_t>(i) + 1; k < n; ++k) s += distance(a, coordinates.data() + k * dim, dimension);
    row[static_cast<std::size_t>(i)] = s;
  }
  for (double s : row) sum += s;
  return sum / (0.5 * static_cast<double>(n) * static_cast<double>(n - 1));
}

double mean_distance_sampled_pairs(std::span<const double> coordinates, int dimension, int pairs_per_point,
                                   std::uint64_t seed) {
  const std::size_t dim = static_cast<std::size_t>(dimension);
  const std::size_t n = coordinates.size() / dim;
  if (n < 2) return 0.0;
  // Blocks of points each with their own generator (seeded from the block number), summed in
  // block order: the same numbers for any thread count.
  constexpr std::size_t block = 4096;
  const std::size_t blocks = (n + block - 1) / block;
  std::vector<double> block_sum(blocks, 0.0);
  const auto nb = static_cast<std::ptrdiff_t>(blocks);
#pragma omp parallel for schedule(dynamic, 1)
  for (std::ptrdiff_t b = 0; b < nb; ++b) {
    Rng rng(seed ^ (0x9E3779B97F4A7C15ull * (static_cast<std::uint64_t>(b) + 1)));
    const std::size_t begin = static_cast<std::size_t>(b) * block;
    const std::size_t end = std::min(n, begin + block);
    // The partners first (the same draws in the same order), then the distances in that order with
    // the partners' coordinates prefetched ahead: the sum is the same, the cache misses overlap.
    std::vector<std::size_t> other;
    other.reserve((end - begin) * static_cast<std::size_t>(pairs_per_point));
    for (std::size_t i = begin; i < end; ++i) {
      for (int p = 0; p < pairs_per_point; ++p) {
        std::size_t k = rng.below(n - 1);
        if (k >= i) ++k;  // uniform over the others
        other.push_back(k);
      }
    }
    constexpr std::size_t ahead = 16;
    double s = 0;
    std::size_t t = 0;
    for (std::size_t i = begin; i < end; ++i) {
      for (int p = 0; p < pairs_per_point; ++p, ++t) {
        if (t + ahead < other.size()) __builtin_prefetch(coordinates.data() + other[t + ahead] * dim);
        s += distance(coordinates.data() + i * dim, coordinates.data() + other[t] * dim, dimension);
      }
    }
    block_sum[static_cast<std::size_t>(b)] = s;
  }
  double sum = 0;
  for (double s : block_sum) sum += s;
  return sum / (static_cast<double>(n) * static_cast<double>(pairs_per_point));
}

double isotropic_projected_contact_distance(int dimension) {
  // 3D: <|cos theta|> over the sphere = int_0^{pi/2} cos(t) sin(t) dt / int_0^{pi/2} sin(t) dt = 1/2.
  // 2D: <|cos theta|> over the circle = (2/pi) int_0^{pi/2} cos(t) dt = 2/pi.
  return dimension == 2 ? 2.0 / constants::pi : 0.5;
}

double paper_projected_contact_distance() { return 4.0 / (constants::pi * constants::pi); }

double doucet_largest_eigenvalue(std::span<const double> current, std::span<const double> reference, int dimension) {
  const auto dim = static_cast<std::size_t>(dimension);
  const std::size_t n = current.size() / dim;
  // One pass of centred sums: shift by the first point so that the sums do not cancel.
  std::array<double, 3> shift{}, shift0{}, sum{}, sum0{}, sq{}, sq0{};
  std::array<std::array<double, 3>, 3> cross{};
  for (std::size_t a = 0; a < dim; ++a) {
    shift[a] = current[a];
    shift0[a] = reference[a];
  }
  for (std::size_t i = 0; i < n; ++i) {
    std::array<double, 3> x{}, x0{};
    for (std::size_t a = 0; a < dim; ++a) {
      x[a] = current[i * dim + a] - shift[a];
      x0[a] = reference[i * dim + a] - shift0[a];
      sum[a] += x[a];
      sum0[a] += x0[a];
      sq[a] += x[a] * x[a];
      sq0[a] += x0[a] * x0[a];
    }
    for (std::size_t a = 0; a < dim; ++a)
      for (std::size_t b = 0; b < dim; ++b) cross[a][b] += x[a] * x0[b];
  }
  const double dn = static_cast<double>(n);
  Eigen::MatrixXd c(static_cast<Eigen::Index>(dim), static_cast<Eigen::Index>(dim));
  for (std::size_t a = 0; a < dim; ++a) {
    const double var = sq[a] - sum[a] * sum[a] / dn;
    for (std::size_t b = 0; b < dim; ++b) {
      const double var0 = sq0[b] - sum0[b] * sum0[b] / dn;
      if (!(var > 1e-300) || !(var0 > 1e-300)) {
        throw Error("Doucet index: a coordinate has the same value for every particle, so its correlation is undefined",
                    {}, "analyse only the axes along which the particles are spread (option axes / has_axis)");
      }
      // C_ab = corr(x_a(t), x_b(0)) (Pearson).
      c(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b)) =
          (cross[a][b] - sum[a] * sum0[b] / dn) / std::sqrt(var * var0);
    }
  }
  const Eigen::MatrixXd m = c * c.transpose();  // symmetric positive semi-definite
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(m, Eigen::EigenvaluesOnly);
  return solver.eigenvalues().maxCoeff();
}

}  // namespace bedmix::mixing
