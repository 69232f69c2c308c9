#pragma once
// Row loops over the staggered grid's fields, internal to src/fluid (the gas solver's steps and its
// pressure correction): a row runs along x, contiguous in every field; the linear systems number
// the interior cells as row_of(c) = i + nx (j + ny k).
#include <algorithm>
#include <cstddef>

#include "fluid/boundary.hpp"
#include "fluid/grid.hpp"

namespace bedmix::fluid::detail {

// The rows (x fastest, contiguous in every field) of the index box [first, last] (inclusive),
// numbered 0 .. count - 1 with y faster than z: the unit of work of the solver's loops.
struct Rows {
  Index3 first{0, 0, 0};
  int length = 0, per_plane = 0, count = 0;
  Rows(const Index3& lo, const Index3& hi)
      : first(lo),
        length(std::max(0, hi[0] - lo[0] + 1)),
        per_plane(std::max(0, hi[1] - lo[1] + 1)),
        count(length > 0 ? per_plane * std::max(0, hi[2] - lo[2] + 1) : 0) {}
  Index3 start(int row) const { return {first[0], first[1] + row % per_plane, first[2] + row / per_plane}; }
};

// Interior cells: [0, n - 1] along every axis.
inline Rows cell_rows(const Grid& g) { return Rows({0, 0, 0}, {g.cells[0] - 1, g.cells[1] - 1, g.cells[2] - 1}); }

// The row of interior cell c in the linear systems.
inline std::ptrdiff_t row_of(const Grid& grid, const Index3& c) {
  return c[0] + static_cast<std::ptrdiff_t>(grid.cells[0]) * (c[1] + static_cast<std::ptrdiff_t>(grid.cells[1]) * c[2]);
}

// The interior cell across a periodic axis, or the cell itself.
inline Index3 wrap(const Grid& grid, const Boundaries& bc, Index3 c) {
  for (int a = 0; a < 3; ++a) {
    const auto s = static_cast<std::size_t>(a);
    if (!bc.periodic(a)) continue;
    const int n = grid.cells[s];
    if (c[s] < 0) c[s] += n;
    if (c[s] >= n) c[s] -= n;
  }
  return c;
}

}  // namespace bedmix::fluid::detail
