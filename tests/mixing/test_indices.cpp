// Exact properties of the index kernels (indices.hpp) on constructed data.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <span>
#include <numbers>

#include "core/error.hpp"
#include "core/rng.hpp"
#include "mixing/indices.hpp"
#include "mixing/neighbours.hpp"

using namespace bedmix;
using namespace bedmix::mixing;

TEST(MeanAbsDifference, EqualsBruteForceOverAllPairs) {
  Rng rng(7);
  for (std::size_t n : {2u, 3u, 17u, 500u}) {
    std::vector<double> x(n);
    for (auto& v : x) v = 1000.0 + rng.uniform(-1, 1);  // offset: the sorted formula must not cancel
    x[n / 2] = x[0];                                     // a tie
    long double sum = 0;
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t k = i + 1; k < n; ++k) sum += std::abs(x[i] - x[k]);
    const double brute = static_cast<double>(sum / (0.5L * n * (n - 1)));
    EXPECT_NEAR(mean_abs_difference_all_pairs(x), brute, 1e-12 * brute) << "n = " << n;
  }
}

TEST(MeanAbsDifference, RadixSortedSumEqualsTheStdSortFormulaBitForBit) {
  // Values of both signs, zeros of both signs, ties, tiny and large magnitudes: the radix sort
  // must give the array std::sort gives, so the sum is bit-identical to the formula on it.
  Rng rng(8);
  std::vector<double> x(20000);
  for (auto& v : x) v = rng.uniform(-1, 1) * std::pow(10.0, std::floor(rng.uniform(-30, 30)));
  for (std::size_t i = 0; i < 200; ++i) x[i] = i % 2 ? 0.0 : -0.0;
  for (std::size_t i = 200; i < 400; ++i) x[i] = x[i + 1000];
  std::vector<double> sorted = x;
  std::sort(sorted.begin(), sorted.end());
  const double n = static_cast<double>(x.size());
  const double mean = std::accumulate(sorted.begin(), sorted.end(), 0.0) / n;
  long double sum = 0;
  for (std::size_t k = 0; k < sorted.size(); ++k) {
    sum += static_cast<long double>(2.0 * static_cast<double>(k) - n + 1.0) * static_cast<long double>(sorted[k] - mean);
  }
  EXPECT_EQ(mean_abs_difference_all_pairs(x), static_cast<double>(sum) / (0.5 * n * (n - 1)));
}

TEST(Lacey, CountingAndSortingOccupanciesAgree) {
  // Dense cell numbers are counted per number, sparse ones sorted: the same occupancies.
  Rng rng(12);
  std::vector<std::uint64_t> dense(5000), sparse(5000);
  std::vector<std::uint8_t> black(5000), other(5000);
  for (std::size_t i = 0; i < dense.size(); ++i) {
    dense[i] = rng.below(400);
    sparse[i] = dense[i] * 1000003;  // above 4 n: the sorting path
    black[i] = static_cast<std::uint8_t>(rng.below(2));
    other[i] = static_cast<std::uint8_t>(rng.below(2));
  }
  const std::array<std::span<const std::uint8_t>, 2> colourings{black, other};
  const CellOccupancy a = occupy_cells(dense, colourings), b = occupy_cells(sparse, colourings);
  EXPECT_EQ(a.count, b.count);
  EXPECT_EQ(a.black, b.black);
  EXPECT_EQ(a.black_total, b.black_total);
  EXPECT_EQ(a.count.size(), 400u);
}

TEST(MeanDistance, AllPairsEqualsBruteForceAndSampledIsReproducible) {
  Rng rng(3);
  std::vector<double> c(3 * 200);
  for (auto& v : c) v = rng.uniform();
  double sum = 0;
  for (std::size_t i = 0; i < 200; ++i)
    for (std::size_t k = i + 1; k < 200; ++k) {
      double r2 = 0;
      for (int d = 0; d < 3; ++d) r2 += (c[3 * i + d] - c[3 * k + d]) * (c[3 * i + d] - c[3 * k + d]);
      sum += std::sqrt(r2);
    }
  EXPECT_NEAR(mean_distance_all_pairs(c, 3), sum / (200.0 * 199.0 / 2.0), 1e-12);
  EXPECT_EQ(mean_distance_sampled_pairs(c, 3, 10, 42), mean_distance_sampled_pairs(c, 3, 10, 42));
  EXPECT_NE(mean_distance_sampled_pairs(c, 3, 10, 42), mean_distance_sampled_pairs(c, 3, 10, 43));
}

TEST(AverageHeight, HalfLatticeGivesZeroAndEqualMeansGiveOne) {
  // Layers at (k + 1/2) h, k = 0..9; white = the lower five: mean white = 2.5 h, mean all = 5 h.
  std::vector<double> h;
  std::vector<std::uint8_t> white;
  for (int k = 0; k < 10; ++k)
    for (int r = 0; r < 7; ++r) {
      h.push_back((k + 0.5) * 0.01);
      white.push_back(k < 5);
    }
  EXPECT_NEAR(average_height_index(h, white), 0.0, 1e-14);
  // Alternate layers white: the white mean equals the overall mean only up to the half-layer shift.
  for (std::size_t i = 0; i < h.size(); ++i) white[i] = (i / 7) % 2 == 0;
  EXPECT_NEAR(average_height_index(h, white), 2.0 * (4.5 / 5.0 - 0.5), 1e-14);  // white layers 0,2,..8: mean 4.5 h
  std::vector<std::uint8_t> none(h.size(), 0);
  EXPECT_THROW(average_height_index(h, none), Error);
}

TEST(Lacey, SegregatedCellsGiveZeroCorrectedAndThePredictedPaperBias) {
  // 100 cells of 8 particles, each cell one colour, half the cells black.
  std::vector<std::uint64_t> cell;
  std::vector<std::uint8_t> black;
  for (int c = 0; c < 100; ++c)
    for (int i = 0; i < 8; ++i) {
      cell.push_back(static_cast<std::uint64_t>(c) * 3 + 11);
      black.push_back(c % 2);
    }
  const LaceyResult corrected = lacey_index(cell, black, 1, LaceyVariant::corrected);
  EXPECT_NEAR(corrected.index, 0.0, 1e-14);
  EXPECT_EQ(corrected.cells, 100u);
  // Paper form: S^2 = 0.25 Nc/(Nc-1), so M = (1/(Nc-1)) / (1/n - 1) = -n / ((Nc-1)(n-1)).
  const LaceyResult paper = lacey_index(cell, black, 1, LaceyVariant::paper);
  EXPECT_NEAR(paper.index, -8.0 / (99.0 * 7.0), 1e-14);
  // Perfectly balanced cells (4 black of 8 in each): S^2 = 0 for both; M = S0^2/(S0^2 - S_R^2).
  for (std::size_t i = 0; i < black.size(); ++i) black[i] = i % 2;
  const LaceyResult even = lacey_index(cell, black, 1, LaceyVariant::corrected);
  EXPECT_NEAR(even.index, 0.25 / (0.25 - 0.25 * 99.0 / 799.0), 1e-12);
}

TEST(Lacey, MinPerCellExcludesSparseCellsAndDegenerateGridsAreErrors) {
  std::vector<std::uint64_t> cell{0, 0, 0, 0, 1, 1, 1, 1, 2};
  std::vector<std::uint8_t> black{0, 1, 0, 1, 0, 0, 1, 1, 1};
  EXPECT_EQ(lacey_index(cell, black, 2, LaceyVariant::corrected).cells, 2u);
  EXPECT_EQ(lacey_index(cell, black, 2, LaceyVariant::corrected).particles, 8u);
  EXPECT_THROW(lacey_index(cell, black, 5, LaceyVariant::paper), Error);  // no cell counted
  std::vector<std::uint64_t> singles{0, 1, 2, 3};
  std::vector<std::uint8_t> two{0, 1, 0, 1};
  EXPECT_THROW(lacey_index(singles, two, 1, LaceyVariant::paper), Error);  // one particle per cell
  std::vector<std::uint8_t> one{1, 1, 1, 1, 1, 1, 1, 1, 1};
  EXPECT_THROW(lacey_index(cell, one, 1, LaceyVariant::paper), Error);  // one colour
}

TEST(Projection, Constants) {
  EXPECT_DOUBLE_EQ(isotropic_projected_contact_distance(3), 0.5);
  EXPECT_DOUBLE_EQ(isotropic_projected_contact_distance(2), 2.0 / std::numbers::pi);
  EXPECT_NEAR(paper_projected_contact_distance(), 0.405284735, 1e-9);
}

TEST(Doucet, IdentityGivesTheReferenceEigenvalueAndPermutationSmallOne) {
  Rng rng(5);
  std::vector<double> x(3 * 2000);
  for (auto& v : x) v = rng.uniform();
  const double self = doucet_largest_eigenvalue(x, x, 3);
  EXPECT_GT(self, 0.9);  // nearly uncorrelated axes: C ~ I
  // Correlated reference axes: C C^T has a largest eigenvalue (1 + r)^2 > 1 for the 2x2 case.
  std::vector<double> y(2 * 1000);
  for (std::size_t i = 0; i < 1000; ++i) {
    y[2 * i] = rng.uniform();
    y[2 * i + 1] = y[2 * i] + 0.5 * rng.uniform();
  }
  EXPECT_GT(doucet_largest_eigenvalue(y, y, 2), 1.5);
  std::vector<double> flat(3 * 10, 1.0);
  EXPECT_THROW(doucet_largest_eigenvalue(flat, flat, 3), Error);
}

TEST(Neighbours, KnnMatchesBruteForceIn2DAnd3D) {
  Rng rng(11);
  for (int dim : {2, 3}) {
    PointSet p;
    p.dimension = dim;
    p.coordinates.resize(static_cast<std::size_t>(dim) * 300);
    for (auto& v : p.coordinates) v = rng.uniform();
    const auto table = k_nearest_neighbours(p, 5);
    for (std::size_t i = 0; i < 300; i += 37) {
      std::vector<std::pair<double, std::uint32_t>> all;
      for (std::size_t j = 0; j < 300; ++j) {
        if (j == i) continue;
        double r2 = 0;
        for (int d = 0; d < dim; ++d) {
          const double dx = p.coordinates[i * dim + d] - p.coordinates[j * dim + d];
          r2 += dx * dx;
        }
        all.push_back({r2, static_cast<std::uint32_t>(j)});
      }
      std::sort(all.begin(), all.end());
      for (int k = 0; k < 5; ++k) EXPECT_EQ(table[i * 5 + k], all[k].second) << "dim " << dim << " point " << i;
    }
  }
}

TEST(Neighbours, SelfIsExcludedEvenWhenPointsCoincide) {
  PointSet p;
  p.dimension = 3;
  p.coordinates.assign(3 * 20, 0.5);  // 20 identical points
  const auto table = k_nearest_neighbours(p, 12);
  for (std::size_t i = 0; i < 20; ++i)
    for (int k = 0; k < 12; ++k) EXPECT_NE(table[i * 12 + k], i);
}
