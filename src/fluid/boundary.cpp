#include "fluid/boundary.hpp"

#include <string>

#include "core/error.hpp"

namespace bedmix::fluid {
namespace {

constexpr std::string_view side_name(int axis, int side) {
  constexpr std::array<std::string_view, 6> names{"x-", "x+", "y-", "y+", "z-", "z+"};
  return names[static_cast<std::size_t>(2 * axis + side)];
}

bool fixes_normal_velocity(BoundaryKind k) {
  return k == BoundaryKind::no_slip_wall || k == BoundaryKind::free_slip_wall || k == BoundaryKind::velocity_inlet;
}

// Calls f(first, length) for every row (along x, contiguous) of the plane of `layout` whose
// coordinate along `axis` is `at`: first is the row's first index triple.
template <class F>
void for_each_row_in_plane(const Layout& layout, int axis, int at, F&& f) {
  Index3 lo = layout.lo;
  Index3 hi = layout.hi;
  lo[static_cast<std::size_t>(axis)] = at;
  hi[static_cast<std::size_t>(axis)] = at + 1;
  for (int k = lo[2]; k < hi[2]; ++k)
    for (int j = lo[1]; j < hi[1]; ++j) f(Index3{lo[0], j, k}, hi[0] - lo[0]);
}

// Calls f(index) with the linear index of every p of `layout` whose coordinate along `axis` is
// `at`. A value at coordinate `from` along `axis` of the same (other) coordinates lies at
// index + (from - at) * stride[axis].
template <class F>
void for_each_index_in_plane(const Layout& layout, int axis, int at, F&& f) {
  for_each_row_in_plane(layout, axis, at, [&](const Index3& first, int length) {
    const std::ptrdiff_t start = layout.index(first);
    for (std::ptrdiff_t i = 0; i < length; ++i) f(start + i);
  });
}

// value(at) = 2 value(boundary) - value(inner): the ghost of a linear profile through the boundary.
void extrapolate_plane(FieldView field, int axis, int at, int boundary, int inner) {
  const std::ptrdiff_t stride = field.layout.stride[static_cast<std::size_t>(axis)];
  const std::ptrdiff_t db = (boundary - at) * stride, di = (inner - at) * stride;
  double* v = field.data;
  for_each_index_in_plane(field.layout, axis, at, [&](std::ptrdiff_t p) { v[p] = 2.0 * v[p + db] - v[p + di]; });
}

void fill_plane(FieldView field, int axis, int at, double value) {
  double* v = field.data;
  for_each_index_in_plane(field.layout, axis, at, [&](std::ptrdiff_t p) { v[p] = value; });
}

// value(at) = value(from), or 2 w - value(from) (a mirror about the value w).
void copy_plane(FieldView field, int axis, int at, int from) {
  const std::ptrdiff_t d = (from - at) * field.layout.stride[static_cast<std::size_t>(axis)];
  double* v = field.data;
  for_each_index_in_plane(field.layout, axis, at, [&](std::ptrdiff_t p) { v[p] = v[p + d]; });
}
void mirror_plane(FieldView field, int axis, int at, int from, double about) {
  const std::ptrdiff_t d = (from - at) * field.layout.stride[static_cast<std::size_t>(axis)];
  double* v = field.data;
  const double twice = 2.0 * about;
  for_each_index_in_plane(field.layout, axis, at, [&](std::ptrdiff_t p) { v[p] = twice - v[p + d]; });
}

Index3 with(Index3 p, int axis, int value) {
  p[static_cast<std::size_t>(axis)] = value;
  return p;
}

}  // namespace

Boundaries Boundaries::fluidized_bed(double superficial_velocity) {
  Boundaries b;
  b.at(2, 0).kind = BoundaryKind::velocity_inlet;
  b.at(2, 0).velocity = {0.0, 0.0, superficial_velocity};
  b.at(2, 1).kind = BoundaryKind::pressure_outlet;
  return b;
}

void Boundaries::validate(const Grid& grid) const {
  for (int a = 0; a < 3; ++a) {
    if (!grid.is_active(a)) continue;
    const bool lower = kind(a, 0) == BoundaryKind::periodic;
    const bool upper = kind(a, 1) == BoundaryKind::periodic;
    if (lower != upper)
      throw Error("periodic boundary on " + std::string(side_name(a, lower ? 0 : 1)) + " without its partner",
                  "boundary " + std::string(side_name(a, lower ? 1 : 0)), "make both faces of the axis periodic");
  }
}

bool Boundaries::has_outlet(const Grid& grid) const {
  for (int a = 0; a < 3; ++a)
    if (grid.is_active(a))
      for (int s = 0; s < 2; ++s)
        if (kind(a, s) == BoundaryKind::pressure_outlet) return true;
  return false;
}

std::array<int, 2> unknown_face_range(const Grid& grid, const Boundaries& bc, int axis) {
  const int n = grid.count(axis);
  const int first = fixes_normal_velocity(bc.kind(axis, 0)) ? 1 : 0;
  const BoundaryKind upper = bc.kind(axis, 1);
  const int last = (fixes_normal_velocity(upper) || upper == BoundaryKind::periodic) ? n - 1 : n;
  return {first, last};
}

void fill_scalar_ghosts(const Grid& grid, const Boundaries& bc, FieldView field) {
  for (int a = 0; a < 3; ++a) {
    if (!grid.is_active(a)) continue;
    const int n = grid.count(a);
    const bool periodic = bc.periodic(a);
    for (int m = 1; m <= grid.ghosts(a); ++m) {
      copy_plane(field, a, -m, periodic ? n - m : 0);
      copy_plane(field, a, n - 1 + m, periodic ? m - 1 : n - 1);
    }
  }
}

void fill_pressure_ghosts(const Grid& grid, const Boundaries& bc, FieldView pressure, bool homogeneous) {
  for (int a = 0; a < 3; ++a) {
    if (!grid.is_active(a)) continue;
    const int n = grid.count(a);
    for (int side = 0; side < 2; ++side) {
      const BoundaryCondition& c = bc.at(a, side);
      const double outlet = homogeneous ? 0.0 : c.pressure;
      for (int m = 1; m <= grid.ghosts(a); ++m) {
        const int ghost = side == 0 ? -m : n - 1 + m;
        const int mirror = side == 0 ? m - 1 : n - m;
        const int wrapped = side == 0 ? n - m : m - 1;
        switch (c.kind) {
          case BoundaryKind::periodic: copy_plane(pressure, a, ghost, wrapped); break;
          case BoundaryKind::pressure_outlet: mirror_plane(pressure, a, ghost, mirror, outlet); break;
          default: copy_plane(pressure, a, ghost, mirror); break;
        }
      }
    }
  }
}

void fill_velocity_ghosts(const Grid& grid, const Boundaries& bc, ConstFieldView porosity, FaceField& velocity) {
  for (int a = 0; a < 3; ++a) {
    if (!grid.is_active(a)) continue;
    FieldView u = velocity[a].view();
    const int n = grid.count(a);
    // Normal component on the boundary faces of its own axis.
    for (int side = 0; side < 2; ++side) {
      const BoundaryCondition& c = bc.at(a, side);
      const int boundary = side == 0 ? 0 : n;
      const int inner_cell = side == 0 ? 0 : n - 1;
      if (c.kind == BoundaryKind::no_slip_wall || c.kind == BoundaryKind::free_slip_wall) {
        fill_plane(u, a, boundary, 0.0);
      } else if (c.kind == BoundaryKind::velocity_inlet) {
        const double superficial = c.velocity[static_cast<std::size_t>(a)];
        for_each_row_in_plane(u.layout, a, boundary, [&](const Index3& first, int length) {
          double* row = &u(first);
          const double* eps = &porosity.data[porosity.layout.index(with(first, a, inner_cell))];
          for (int i = 0; i < length; ++i) row[i] = superficial / eps[i];
        });
      } else if (c.kind == BoundaryKind::periodic && side == 1) {
        copy_plane(u, a, n, 0);
      }
    }
    for (int side = 0; side < 2; ++side) {
      const BoundaryKind kind = bc.kind(a, side);
      const int boundary = side == 0 ? 0 : n;
      for (int m = 1; m <= grid.ghosts(a); ++m) {
        const int ghost = side == 0 ? -m : n + m;
        const int inner = side == 0 ? m : n - m;
        const int wrapped = side == 0 ? n - m : m;
        if (kind == BoundaryKind::periodic) copy_plane(u, a, ghost, wrapped);
        else if (kind == BoundaryKind::pressure_outlet) copy_plane(u, a, ghost, boundary);
        else extrapolate_plane(u, a, ghost, boundary, inner);
      }
    }
    // Tangential ghosts along every other active axis.
    for (int b = 0; b < 3; ++b) {
      if (b == a || !grid.is_active(b)) continue;
      const int nb = grid.count(b);
      for (int side = 0; side < 2; ++side) {
        const BoundaryCondition& c = bc.at(b, side);
        const double wall_value = c.kind == BoundaryKind::no_slip_wall || c.kind == BoundaryKind::velocity_inlet
                                      ? c.velocity[static_cast<std::size_t>(a)] * (c.kind == BoundaryKind::no_slip_wall ? 1.0 : 0.0)
                                      : 0.0;
        for (int m = 1; m <= grid.ghosts(b); ++m) {
          const int ghost = side == 0 ? -m : nb - 1 + m;
          const int mirror = side == 0 ? m - 1 : nb - m;
          const int wrapped = side == 0 ? nb - m : m - 1;
          switch (c.kind) {
            case BoundaryKind::periodic: copy_plane(u, b, ghost, wrapped); break;
            case BoundaryKind::no_slip_wall:
            case BoundaryKind::velocity_inlet: mirror_plane(u, b, ghost, mirror, wall_value); break;
            default: copy_plane(u, b, ghost, mirror); break;  // free slip, outlet: zero gradient
          }
        }
      }
    }
  }
}

}  // namespace bedmix::fluid
