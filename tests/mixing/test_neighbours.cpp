// The k-nearest-neighbour search (mixing/neighbours.hpp): the cell grid and the k-d tree return
// exactly the neighbours of a brute-force search in the order (squared distance, index), on
// random data, on lattices (many exact ties at the k-th distance), with points on the faces and
// corners of the box, coincident points, flat (2D-in-3D) data and clustered data; and the same
// for 1 and 2 OpenMP threads.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "core/error.hpp"
#include "core/rng.hpp"
#include "mixing/neighbours.hpp"

using namespace bedmix;
using namespace bedmix::mixing;

namespace {

using Kind = NeighbourSearch::Kind;

/// The k other points first in the order (squared distance, index), with the searches' squared
/// distance.
std::vector<std::uint32_t> brute_force(const PointSet& p, int k) {
  const std::size_t n = p.size(), dim = static_cast<std::size_t>(p.dimension), kk = static_cast<std::size_t>(k);
  std::vector<std::uint32_t> table(n * kk);
  std::vector<std::pair<double, std::uint32_t>> all;
  for (std::size_t i = 0; i < n; ++i) {
    all.clear();
    for (std::size_t j = 0; j < n; ++j) {
      if (j == i) continue;
      all.emplace_back(squared_distance(&p.coordinates[i * dim], &p.coordinates[j * dim], p.dimension),
                       static_cast<std::uint32_t>(j));
    }
    std::partial_sort(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(kk), all.end());
    for (std::size_t m = 0; m < kk; ++m) table[i * kk + m] = all[m].second;
  }
  return table;
}

/// Number of points whose neighbour list differs from the brute-force one (and the first such).
std::string compare(const std::vector<std::uint32_t>& got, const std::vector<std::uint32_t>& want, int k,
                    std::size_t& differing) {
  const auto kk = static_cast<std::size_t>(k);
  differing = 0;
  std::string first;
  for (std::size_t i = 0; i < want.size() / kk; ++i) {
    if (!std::equal(want.begin() + static_cast<std::ptrdiff_t>(i * kk), want.begin() + static_cast<std::ptrdiff_t>((i + 1) * kk),
                    got.begin() + static_cast<std::ptrdiff_t>(i * kk))) {
      if (differing++ == 0) first = "point " + std::to_string(i);
    }
  }
  return first;
}

/// Both searches and both thread counts agree with brute force on every point.
void expect_exact(const PointSet& p, int k, const std::string& label) {
  const auto want = brute_force(p, k);
  for (Kind kind : {Kind::grid, Kind::kd_tree}) {
    for (int threads : {1, 2}) {
      omp_set_num_threads(threads);
      std::size_t differing = 0;
      const std::string first = compare(k_nearest_neighbours(p, k, kind), want, k, differing);
      EXPECT_EQ(differing, 0u) << label << ", " << (kind == Kind::grid ? "grid" : "k-d tree") << ", " << threads
                               << " thread(s); first: " << first;
    }
  }
  omp_set_num_threads(2);
}

PointSet random_points(std::size_t n, int dim, Rng& rng) {
  PointSet p;
  p.dimension = dim;
  p.coordinates.resize(n * static_cast<std::size_t>(dim));
  for (auto& v : p.coordinates) v = rng.uniform(0.0, 0.05);
  return p;
}

/// A simple cubic (dim 3) or square (dim 2) lattice of m sites per axis, spacing h, in a scrambled
/// point order so that index ties are not in lattice order.
PointSet lattice(int m, int dim, double h) {
  PointSet p;
  p.dimension = dim;
  const std::size_t n = static_cast<std::size_t>(std::pow(m, dim));
  p.coordinates.resize(n * static_cast<std::size_t>(dim));
  for (std::size_t s = 0; s < n; ++s) {
    const std::size_t i = (s * 7919) % n;  // 7919 is prime and does not divide n
    std::size_t rest = s;
    for (int d = 0; d < dim; ++d) {
      p.coordinates[i * static_cast<std::size_t>(dim) + static_cast<std::size_t>(d)] = (static_cast<double>(rest % static_cast<std::size_t>(m)) + 0.5) * h;
      rest /= static_cast<std::size_t>(m);
    }
  }
  return p;
}

}  // namespace

TEST(KNearest, RandomPointsMatchBruteForce) {
  Rng rng(3);
  expect_exact(random_points(2500, 3, rng), 12, "random 3D");
  expect_exact(random_points(2500, 2, rng), 12, "random 2D");
  expect_exact(random_points(400, 3, rng), 1, "random 3D, k = 1");
  expect_exact(random_points(13, 3, rng), 12, "13 points, k = 12 (all others)");
}

TEST(KNearest, LatticeTiesAreBrokenByIndex) {
  // Spacing 1: the lattice distances are exact, so the 12 nearest of a bulk site are 6 at 1
  // and 6 of the 12 at sqrt(2), chosen by index. Spacing 1 mm: near-ties from rounding.
  expect_exact(lattice(13, 3, 1.0), 12, "cubic lattice, spacing 1");
  expect_exact(lattice(13, 3, 1e-3), 12, "cubic lattice, spacing 1 mm");
  expect_exact(lattice(40, 2, 1.0), 12, "square lattice, spacing 1");
  expect_exact(lattice(9, 3, 1.0), 26, "cubic lattice, k = 26");
}

TEST(KNearest, PointsOnTheBoxFacesAndCoincidentPoints) {
  // Gaussian points clamped to a box: many share a face, an edge or a corner exactly.
  Rng rng(5);
  PointSet p;
  p.dimension = 3;
  for (int i = 0; i < 2000; ++i) {
    for (int d = 0; d < 3; ++d) p.coordinates.push_back(std::clamp(rng.normal(0.0, 0.02), -0.02, 0.02));
  }
  for (int i = 0; i < 30; ++i) p.coordinates.insert(p.coordinates.end(), {0.001, 0.002, 0.003});  // 30 coincide
  expect_exact(p, 12, "clamped to a box, with 30 coincident points");
  PointSet same;
  same.coordinates.assign(3 * 20, 0.5);  // 20 identical points: the neighbours are the 12 lowest other indices
  expect_exact(same, 12, "20 identical points");
}

TEST(KNearest, FlatAndClusteredData) {
  Rng rng(7);
  PointSet flat = random_points(2000, 3, rng);
  for (std::size_t i = 0; i < flat.size(); ++i) flat.coordinates[i * 3 + 1] = 0.01;  // a 2D bed written in 3D
  expect_exact(flat, 12, "flat in y");
  PointSet thin = random_points(2000, 3, rng);
  for (std::size_t i = 0; i < thin.size(); ++i) thin.coordinates[i * 3 + 2] *= 1e-3;  // thinner than a cell
  expect_exact(thin, 12, "thin slab");
  // 90 % of the points in a cluster 10^4 times smaller than the box: the grid's cells are badly
  // unequal, and the automatic choice takes the k-d tree. Both stay exact.
  PointSet clustered = random_points(3000, 3, rng);
  for (std::size_t i = 0; i < 2700 * 3; ++i) clustered.coordinates[i] = 0.02 + 1e-4 * clustered.coordinates[i];
  expect_exact(clustered, 12, "clustered");
  EXPECT_EQ(NeighbourSearch(clustered).kind(), Kind::kd_tree);
  EXPECT_EQ(NeighbourSearch(random_points(3000, 3, rng)).kind(), Kind::grid);
}

TEST(KNearest, RejectsTooFewPoints) {
  Rng rng(9);
  const PointSet p = random_points(12, 3, rng);
  EXPECT_THROW(k_nearest_neighbours(p, 12), Error);
  EXPECT_THROW(k_nearest_neighbours(p, 0), Error);
}
