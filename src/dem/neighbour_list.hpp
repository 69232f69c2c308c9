#pragma once
// Verlet neighbour lists built by linked-cell binning. A half list: each pair (i, j), j > i, whose
// surfaces are closer than the skin, stored once in row i (compressed rows), with the tangential
// spring of the contact beside it. Springs survive a rebuild (and a reordering of the particles).
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "core/box.hpp"
#include "core/vec3.hpp"

namespace bedmix::dem {

/// Linked cells over a box: particles counting-sorted by cell (cells in x-fastest order).
struct CellGrid {
  std::array<int, 3> count{1, 1, 1};
  Vec3 lower;
  Vec3 inverse_size;                    ///< 1 / cell edge per axis, 1/m
  std::vector<std::uint32_t> start;     ///< first entry of each cell in `particles`, size cells + 1
  std::vector<std::uint32_t> particles; ///< particle slots ordered by cell (stable)
  std::vector<std::uint32_t> cell_index_; ///< cell of each particle at the last bin (scratch)

  /// Bins `x` into cells no smaller than `min_cell_size` (at most about `cells_per_particle` cells
  /// per particle: cells grow by 1.25x until they fit). Periodic axes need at least three cells;
  /// the caller checks the box is large enough.
  void bin(std::span<const Vec3> x, const Box& box, double min_cell_size, int threads = 1,
           double cells_per_particle = 2.0);
  std::size_t cells() const { return static_cast<std::size_t>(count[0]) * count[1] * count[2]; }
  std::array<int, 3> cell_of(const Vec3& p) const;
};

/// Minimum-image separation for the periodic axes of a box.
struct PeriodicImage {
  Vec3 length;          ///< box edge per axis, m
  Vec3 inverse_length;  ///< 1 / edge on periodic axes, 0 on the others
  PeriodicImage() = default;
  PeriodicImage(const Box& box, const std::array<bool, 3>& periodic);
  Vec3 operator()(Vec3 d) const {
    d.x -= length.x * std::nearbyint(d.x * inverse_length.x);
    d.y -= length.y * std::nearbyint(d.y * inverse_length.y);
    d.z -= length.z * std::nearbyint(d.z * inverse_length.z);
    return d;
  }
};

class NeighbourList {
 public:
  /// Rebuilds the pairs closer than r_i + r_j + skin. The springs of pairs that were in the old
  /// list carry over; `old_to_new` maps old slots to new ones when the particles were reordered
  /// since the last build (empty: same order). The list does not depend on `threads`.
  void build(std::span<const Vec3> x, std::span<const double> radius, double skin, const Box& box,
             const std::array<bool, 3>& periodic, std::span<const std::uint32_t> old_to_new = {}, int threads = 1);

  std::size_t particles() const { return offsets_.empty() ? 0 : offsets_.size() - 1; }
  std::size_t pairs() const { return neighbours_.size(); }
  std::span<const std::uint32_t> offsets() const { return offsets_; }
  std::span<const std::uint32_t> neighbours() const { return neighbours_; }
  std::span<Vec3> springs() { return springs_; }
  std::span<const Vec3> springs() const { return springs_; }
  std::size_t bytes() const;

  /// For checkpoints: the raw rows.
  std::vector<std::uint32_t>& raw_offsets() { return offsets_; }
  std::vector<std::uint32_t>& raw_neighbours() { return neighbours_; }
  std::vector<Vec3>& raw_springs() { return springs_; }

 private:
  std::vector<std::uint32_t> offsets_;     // size particles + 1
  std::vector<std::uint32_t> neighbours_;  // j of each entry
  std::vector<Vec3> springs_;              // tangential spring of each entry (0 when not touching)
  CellGrid grid_;
  // Kept between builds so that their memory is not returned and faulted in again each time:
  // the previous rows (for the spring transfer), each thread's new rows, the row lengths.
  std::vector<std::uint32_t> old_offsets_;
  std::vector<std::uint32_t> old_neighbours_;
  std::vector<Vec3> old_springs_;
  std::vector<std::vector<std::uint32_t>> block_neighbours_;
  std::vector<std::uint32_t> row_count_;
};

}  // namespace bedmix::dem
