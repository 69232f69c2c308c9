#include "fluid/momentum_predictor.hpp"

#include <algorithm>
#include <cmath>

#include "fluid/limiters.hpp"

namespace bedmix::fluid::detail {
namespace {

// The gas scheme's limiter: its face values are fluid::tvd_face_value (fluid/limiters.hpp), the
// form with selects only, so that the row loop vectorises.
constexpr Limiter limiter_of(ConvectionScheme s) {
  return s == ConvectionScheme::van_leer ? Limiter::van_leer : s == ConvectionScheme::superbee ? Limiter::superbee : Limiter::upwind;
}

// What the row loop reads, as plain pointers, strides and constants (copied into registers:
// nothing the loop stores can alias them, so that it vectorises). Strides: face[d] of component
// a's layout, cell[d] of the cells, other_a[b] / other_b[b] of component b's layout along a / b.
struct Kernel {
  std::array<const double*, 3> u{}, q{};
  const double* eps = nullptr;
  const double* divergence = nullptr;
  std::array<std::ptrdiff_t, 3> face{}, cell{}, other_a{}, other_b{};
  std::array<double, 3> h{}, inv_h{}, half_rho_area{}, mu_area_over_h{};
  double viscosity = 0.0;
  bool convection = true;
};

// The contribution of the momentum-cell face on side `Side` along axis B to a_P, sum a_nb u_nb
// and b, for the face at p (cells c above, cw below) of component A. `pb` is the index of the
// same (i, j, k) in component B's layout; on the row `coordinate == wall_row` along B the
// neighbour is a boundary value (tangential walls, inlet), which is then the convected value.
// a_P, b and sum a_nb u_nb of one face, passed by value (no address taken in the simd loop, so
// that they stay in vector registers).
struct Sums {
  double a_p, b, neighbours;
};

template <int A, int B, int Side, ConvectionScheme S>
[[gnu::always_inline]] inline Sums add_side(const Kernel& k, std::ptrdiff_t p, std::ptrdiff_t c, std::ptrdiff_t cw,
                                            std::ptrdiff_t pb, std::ptrdiff_t coordinate, std::ptrdiff_t wall_row,
                                            double u_p, Sums sums) {
  double a_p = sums.a_p, b = sums.b, neighbours = sums.neighbours;
  constexpr double side = Side;
  const double* ua = k.u[A];
  const double* eps = k.eps;
  const std::ptrdiff_t fs_b = k.face[B];
  const std::ptrdiff_t nb = p + Side * fs_b;
  const double inv_h_a = k.inv_h[A];
  double mass_flux = 0.0;  // outward through this face of the momentum cell, kg/s
  double conductance = 0.0;
  if constexpr (A == B) {
    const double* qa = k.q[A];
    const std::ptrdiff_t cell = Side > 0 ? c : cw;
    mass_flux = side * k.half_rho_area[A] * (qa[p] + qa[nb]);
    conductance = eps[cell] * k.mu_area_over_h[A];
    const double normal_gradient = side * (ua[nb] - ua[p]) * inv_h_a;
    b += side * conductance * k.h[A] * (normal_gradient - (2.0 / 3.0) * k.divergence[cell]);
  } else {
    const double* ub = k.u[B];
    const double* qb = k.q[B];
    const std::ptrdiff_t lbs_a = k.other_a[B];
    const std::ptrdiff_t fb = Side > 0 ? pb + k.other_b[B] : pb;  // b-faces of the cells beside the edge
    mass_flux = side * k.half_rho_area[B] * (qb[fb - lbs_a] + qb[fb]);
    const std::ptrdiff_t cs_b = Side * k.cell[B];
    const double eps_edge = 0.25 * (eps[cw] + eps[c] + eps[cw + cs_b] + eps[c + cs_b]);
    conductance = eps_edge * k.mu_area_over_h[B];
    b += side * conductance * k.h[B] * (ub[fb] - ub[fb - lbs_a]) * inv_h_a;
  }
  mass_flux = k.convection ? mass_flux : 0.0;
  a_p += conductance + std::max(mass_flux, 0.0);
  const double u_n = ua[nb];
  neighbours += (conductance + std::max(-mass_flux, 0.0)) * u_n;
  constexpr bool tvd = S != ConvectionScheme::upwind;
  if constexpr (tvd || A != B) {
    const bool outflow = mass_flux > 0.0;
    const double far_behind = ua[p - Side * fs_b];  // both loaded: no conditional load in the loop
    const double far_ahead = ua[nb + Side * fs_b];
    const double upwind = outflow ? u_p : u_n;
    const double far = outflow ? far_behind : far_ahead;
    const double downwind = outflow ? u_n : u_p;
    // the tangential neighbour is a boundary value (wall, inlet) on the wall row (-1: none); the
    // normal neighbour never is
    const bool boundary_value = A != B && coordinate == wall_row;
    const double high_order = boundary_value ? 0.5 * (u_p + u_n) : tvd_face_value<limiter_of(S)>(far, upwind, downwind);
    const bool corrected = mass_flux != 0.0 && (tvd || boundary_value);
    const double correction = mass_flux * (high_order - upwind);
    b -= corrected ? correction : 0.0;  // deferred correction
  }
  return {a_p, b, neighbours};
}

struct RowRange {
  Index3 lo, hi;  // inclusive face indices of component a
};

RowRange row_range(const MomentumInputs& in) {
  RowRange r{{0, 0, 0}, {in.cells[0] - 1, in.cells[1] - 1, in.cells[2] - 1}};
  r.lo[static_cast<std::size_t>(in.axis)] = in.faces[0];
  r.hi[static_cast<std::size_t>(in.axis)] = in.faces[1];
  return r;
}

template <int Dim, int A, ConvectionScheme S>
bool predict_rows(const MomentumInputs& in, int row_begin, int row_end) {
  Kernel k;
  for (std::size_t d = 0; d < 3; ++d) {
    k.u[d] = in.velocity[d];
    k.q[d] = in.flux[d];
    k.face[d] = in.face_layout[static_cast<std::size_t>(A)].stride[d];
    k.cell[d] = in.cell_layout.stride[d];
    k.other_a[d] = in.face_layout[d].stride[static_cast<std::size_t>(A)];
    k.other_b[d] = in.face_layout[d].stride[d];
    k.h[d] = in.spacing[d];
    k.inv_h[d] = 1.0 / in.spacing[d];
    k.half_rho_area[d] = 0.5 * in.density * in.area[d];
    k.mu_area_over_h[d] = in.viscosity * in.area[d] * k.inv_h[d];
  }
  k.eps = in.porosity;
  k.divergence = in.divergence;
  k.convection = in.convection;
  const RowRange range = row_range(in);
  const int nj = range.hi[1] - range.lo[1] + 1;
  const std::ptrdiff_t length = range.hi[0] - range.lo[0] + 1;
  const Layout& la = in.face_layout[static_cast<std::size_t>(A)];
  const double* ua = in.velocity[A];
  const double* face_eps = in.face_porosity;
  const double* diagonal_base = in.diagonal_base;
  const double* source_base = in.source_base;
  const double* pressure = in.pressure;
  double* predicted = in.predicted;
  double* diagonal = in.diagonal;
  const double area_a = in.area[A];
  const std::ptrdiff_t cs_a = k.cell[A];
  // the rows against the walls (or inlet) of each axis: 0 and n - 1, none (-1) if periodic
  std::array<std::ptrdiff_t, 3> lower_wall{}, upper_wall{};
  for (std::size_t d = 0; d < 3; ++d) {
    lower_wall[d] = in.periodic[d] ? -1 : 0;
    upper_wall[d] = in.periodic[d] ? -1 : in.cells[d] - 1;
  }
  int finite = 1;
  for (int row = row_begin; row < row_end; ++row) {
    const Index3 f0{range.lo[0], range.lo[1] + row % nj, range.lo[2] + row / nj};
    const std::ptrdiff_t p0 = la.index(f0);
    const std::ptrdiff_t x0 = f0[0];
    const std::ptrdiff_t c0 = in.cell_layout.index(f0);
    const std::ptrdiff_t pb0_x = in.face_layout[0].index(f0);
    const std::ptrdiff_t pb0_y = in.face_layout[1].index(f0);
    const std::ptrdiff_t pb0_z = in.face_layout[2].index(f0);
    const std::ptrdiff_t y = f0[1], z = f0[2];
    // ivdep, not omp simd: OpenMP would privatise the per-face sums into per-lane arrays before
    // inlining, which stops the vectoriser; the faces of a row are independent.
#pragma GCC ivdep
    for (std::ptrdiff_t i = 0; i < length; ++i) {
      const std::ptrdiff_t p = p0 + i;
      const std::ptrdiff_t c = c0 + i;  // the cell on the upper side of face p
      const std::ptrdiff_t cw = c - cs_a;  // the cell on its lower side
      const double u_p = ua[p];
      Sums sums{diagonal_base[p], source_base[p], 0.0};
      const std::ptrdiff_t x = x0 + i;
      sums = add_side<A, 0, -1, S>(k, p, c, cw, pb0_x + i, x, lower_wall[0], u_p, sums);
      sums = add_side<A, 0, 1, S>(k, p, c, cw, pb0_x + i, x, upper_wall[0], u_p, sums);
      if constexpr (Dim == 3) {
        sums = add_side<A, 1, -1, S>(k, p, c, cw, pb0_y + i, y, lower_wall[1], u_p, sums);
        sums = add_side<A, 1, 1, S>(k, p, c, cw, pb0_y + i, y, upper_wall[1], u_p, sums);
      }
      sums = add_side<A, 2, -1, S>(k, p, c, cw, pb0_z + i, z, lower_wall[2], u_p, sums);
      sums = add_side<A, 2, 1, S>(k, p, c, cw, pb0_z + i, z, upper_wall[2], u_p, sums);
      const double pressure_force = -face_eps[p] * area_a * (pressure[c] - pressure[cw]);
      const double value = (sums.neighbours + sums.b + pressure_force) / sums.a_p;
      diagonal[p] = sums.a_p;
      predicted[p] = value;
    }
    for (std::ptrdiff_t i = 0; i < length; ++i) finite &= static_cast<int>(std::isfinite(predicted[p0 + i]));
  }
  return finite != 0;
}

template <int Dim, int A>
bool predict_scheme(const MomentumInputs& in, int row_begin, int row_end) {
  switch (in.scheme) {
    case ConvectionScheme::upwind: return predict_rows<Dim, A, ConvectionScheme::upwind>(in, row_begin, row_end);
    case ConvectionScheme::van_leer: return predict_rows<Dim, A, ConvectionScheme::van_leer>(in, row_begin, row_end);
    case ConvectionScheme::superbee: return predict_rows<Dim, A, ConvectionScheme::superbee>(in, row_begin, row_end);
  }
  return false;
}

}  // namespace

int momentum_rows(const MomentumInputs& in) {
  const RowRange r = row_range(in);
  return std::max(0, r.hi[1] - r.lo[1] + 1) * std::max(0, r.hi[2] - r.lo[2] + 1);
}

bool predict_momentum(const MomentumInputs& in, int row_begin, int row_end) {
  if (in.dimension == 2) {
    if (in.axis == 0) return predict_scheme<2, 0>(in, row_begin, row_end);
    return predict_scheme<2, 2>(in, row_begin, row_end);
  }
  if (in.axis == 0) return predict_scheme<3, 0>(in, row_begin, row_end);
  if (in.axis == 1) return predict_scheme<3, 1>(in, row_begin, row_end);
  return predict_scheme<3, 2>(in, row_begin, row_end);
}

}  // namespace bedmix::fluid::detail
