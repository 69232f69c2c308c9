#pragma once
// k nearest neighbours of every point of a 2D or 3D point set: a uniform cell grid (linked
// cells, the standard search for dense granular data) or, for strongly clustered data where
// the grid's cells would be badly unequal, a nanoflann k-d tree. Both are exact and return
// the same neighbours: the k other points that come first in the order (squared distance,
// index), so ties are broken towards the lower index and the result is unique. The result for
// a point does not depend on the number of OpenMP threads (each query is independent and
// written to the point's own slot).
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <vector>

namespace bedmix::mixing {

/// Points packed as [x0, y0, (z0), x1, ...] with `dimension` (2 or 3) coordinates each.
struct PointSet {
  int dimension = 3;
  std::vector<double> coordinates;
  std::size_t size() const { return coordinates.size() / static_cast<std::size_t>(dimension); }
};

using NeighbourVisit = std::function<void(std::size_t, std::span<const std::uint32_t>)>;

/// A search structure over a PointSet (which must outlive it).
class NeighbourSearch {
 public:
  enum class Kind {
    automatic,  ///< the cell grid, unless its occupancy shows strongly clustered data
    grid,       ///< uniform cells of about 3 points each, searched in shells outward
    kd_tree,    ///< nanoflann k-d tree (leaf size 10)
  };
  explicit NeighbourSearch(const PointSet& points, Kind kind = Kind::automatic);
  ~NeighbourSearch();
  NeighbourSearch(const NeighbourSearch&) = delete;
  NeighbourSearch& operator=(const NeighbourSearch&) = delete;

  /// grid or kd_tree: the structure chosen.
  Kind kind() const;

  /// Calls visit(point, neighbours) for every point with its k nearest other points (self
  /// excluded, also when other points coincide with it), nearest first, ties by lower index.
  /// Points are visited in the structure's storage order (cell by cell, or leaf by leaf) for
  /// cache locality, split over OpenMP threads: `visit` runs concurrently for different points
  /// and may only write to per-point storage. Requires size() > k >= 1.
  void for_each_k_nearest(int k, const NeighbourVisit& visit) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The squared distance the searches rank by: (a_0 - b_0)^2 + (a_1 - b_1)^2 (+ (a_2 - b_2)^2),
/// summed in that order without fused multiply-adds (neighbours.cpp is compiled with
/// -ffp-contract=off), so that every search, and a brute-force check calling this, see the
/// same numbers and break the same ties.
double squared_distance(const double* a, const double* b, int dimension);

/// The k nearest other points of every point as a row-major size() x k table of indices.
std::vector<std::uint32_t> k_nearest_neighbours(const PointSet& points, int k,
                                                NeighbourSearch::Kind kind = NeighbourSearch::Kind::automatic);

}  // namespace bedmix::mixing
