#include "fluid/momentum_predictor.hpp"

#include <algorithm>
#include <cmath>

namespace bedmix::fluid::detail {
namespace {

// Face value of a TVD scheme between the upwind value `up` and the downwind value `down`, with
// `far` one further upwind: up + psi(r) (down - up)/2, r = (up - far)/(down - up) (Sweby 1984),
// psi of van Leer (1974) or Superbee (Roe 1985). For van Leer, psi(r) (down - up)/2 =
// rise jump / (rise + jump) when rise = up - far and jump = down - up have the same sign, else 0
// (one division instead of two). Written with selects only, so that it vectorises.
template <ConvectionScheme S>
[[gnu::always_inline]] inline double tvd_value(double far, double up, double down) {
  if constexpr (S == ConvectionScheme::upwind) {
    (void)far;
    (void)down;
    return up;
  } else {
    const double jump = down - up;
    const double rise = up - far;
    const bool resolved = std::abs(jump) > 1e-300;
    if constexpr (S == ConvectionScheme::van_leer) {
      const bool limited = resolved && rise * jump > 0.0;
      const double denominator = limited ? rise + jump : 1.0;
      return limited ? up + rise * jump / denominator : up;
    } else {
      const double r = rise / (resolved ? jump : 1.0);
      const double psi = std::max(std::max(0.0, std::min(2.0 * r, 1.0)), std::min(r, 2.0));
      return resolved ? up + 0.5 * psi * jump : up;
    }
  }
}

// What one row needs, with the strides of the component's own layout (face), of the cells, and
// of each other component's layout.
struct Strides {
  std::array<std::ptrdiff_t, 3> face{}, cell{};
  std::array<std::array<std::ptrdiff_t, 3>, 3> other{};  // other[b][axis]
};

// The contribution of the momentum-cell face on side `Side` along axis B to a_P, sum a_nb u_nb
// and b, for the face at p (cells c above, cw below) of component A. `pb` is the index of the
// same (i, j, k) in component B's layout; `on_boundary`: the neighbour along B is a boundary
// value (tangential walls, inlet), where the convected value is that boundary value.
template <int A, int B, int Side, ConvectionScheme S>
[[gnu::always_inline]] inline void add_side(const MomentumInputs& in, const Strides& st, std::ptrdiff_t p,
                                            std::ptrdiff_t c, std::ptrdiff_t cw, std::ptrdiff_t pb, bool on_boundary,
                                            double u_p, double& a_p, double& b, double& neighbours) {
  constexpr double side = Side;
  const double* ua = in.velocity[A];
  const double* eps = in.porosity;
  const std::ptrdiff_t fs_b = st.face[B];
  const std::ptrdiff_t nb = p + Side * fs_b;
  const double inv_h_a = 1.0 / in.spacing[A];
  double mass_flux = 0.0;  // outward through this face of the momentum cell, kg/s
  double conductance = 0.0;
  if constexpr (A == B) {
    const double* qa = in.flux[A];
    const std::ptrdiff_t cell = Side > 0 ? c : cw;
    mass_flux = side * (0.5 * in.density * in.area[A]) * (qa[p] + qa[nb]);
    conductance = eps[cell] * (in.viscosity * in.area[A] * inv_h_a);
    const double normal_gradient = side * (ua[nb] - ua[p]) * inv_h_a;
    b += side * conductance * in.spacing[A] * (normal_gradient - (2.0 / 3.0) * in.divergence[cell]);
  } else {
    const double* ub = in.velocity[B];
    const double* qb = in.flux[B];
    const std::ptrdiff_t lbs_a = st.other[B][A];
    const std::ptrdiff_t fb = Side > 0 ? pb + st.other[B][B] : pb;  // b-faces of the cells beside the edge
    mass_flux = side * (0.5 * in.density * in.area[B]) * (qb[fb - lbs_a] + qb[fb]);
    const std::ptrdiff_t cs_b = Side * st.cell[B];
    const double eps_edge = 0.25 * (eps[cw] + eps[c] + eps[cw + cs_b] + eps[c + cs_b]);
    conductance = eps_edge * (in.viscosity * in.area[B] * (1.0 / in.spacing[B]));
    b += side * conductance * in.spacing[B] * (ub[fb] - ub[fb - lbs_a]) * inv_h_a;
  }
  mass_flux = in.convection ? mass_flux : 0.0;
  a_p += conductance + std::max(mass_flux, 0.0);
  const double u_n = ua[nb];
  neighbours += (conductance + std::max(-mass_flux, 0.0)) * u_n;
  constexpr bool tvd = S != ConvectionScheme::upwind;
  if constexpr (tvd || A != B) {
    const bool outflow = mass_flux > 0.0;
    const double upwind = outflow ? u_p : u_n;
    const double far = outflow ? ua[p - Side * fs_b] : ua[nb + Side * fs_b];
    const double downwind = outflow ? u_n : u_p;
    const bool boundary_value = A != B && on_boundary;  // the normal neighbour is never a boundary value
    const double high_order = boundary_value ? 0.5 * (u_p + u_n) : tvd_value<S>(far, upwind, downwind);
    const bool corrected = mass_flux != 0.0 && (tvd || boundary_value);
    const double correction = mass_flux * (high_order - upwind);
    b -= corrected ? correction : 0.0;  // deferred correction
  }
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
  Strides st;
  for (std::size_t d = 0; d < 3; ++d) {
    st.face[d] = in.face_layout[static_cast<std::size_t>(A)].stride[d];
    st.cell[d] = in.cell_layout.stride[d];
    for (std::size_t e = 0; e < 3; ++e) st.other[d][e] = in.face_layout[d].stride[e];
  }
  const RowRange range = row_range(in);
  const int nj = range.hi[1] - range.lo[1] + 1;
  const int length = range.hi[0] - range.lo[0] + 1;
  const Layout& la = in.face_layout[static_cast<std::size_t>(A)];
  const double* ua = in.velocity[A];
  const double* face_eps = in.face_porosity;
  const double* diagonal_base = in.diagonal_base;
  const double* source_base = in.source_base;
  const double* pressure = in.pressure;
  double* predicted = in.predicted;
  double* diagonal = in.diagonal;
  const double area_a = in.area[A];
  const std::ptrdiff_t cs_a = st.cell[A];
  // x walls: the first and last cell of a row (tangential components only, A != 0)
  const bool x_walls = !in.periodic[0];
  const int last_x = in.cells[0] - 1;
  double bad = 0.0;
  for (int row = row_begin; row < row_end; ++row) {
    const Index3 f0{range.lo[0], range.lo[1] + row % nj, range.lo[2] + row / nj};
    const std::ptrdiff_t p0 = la.index(f0);
    const std::ptrdiff_t c0 = in.cell_layout.index(f0);
    const std::ptrdiff_t pb0_x = in.face_layout[0].index(f0);
    const std::ptrdiff_t pb0_y = in.face_layout[1].index(f0);
    const std::ptrdiff_t pb0_z = in.face_layout[2].index(f0);
    // y and z walls: the whole row lies against them (tangential components only)
    const bool y_lower = !in.periodic[1] && f0[1] == 0, y_upper = !in.periodic[1] && f0[1] == in.cells[1] - 1;
    const bool z_lower = !in.periodic[2] && f0[2] == 0, z_upper = !in.periodic[2] && f0[2] == in.cells[2] - 1;
#pragma omp simd reduction(+ : bad)
    for (int i = 0; i < length; ++i) {
      const std::ptrdiff_t p = p0 + i;
      const std::ptrdiff_t c = c0 + i;  // the cell on the upper side of face p
      const std::ptrdiff_t cw = c - cs_a;  // the cell on its lower side
      const double u_p = ua[p];
      double a_p = diagonal_base[p];
      double b = source_base[p];
      double neighbours = 0.0;
      const bool x_lower = x_walls && f0[0] + i == 0, x_upper = x_walls && f0[0] + i == last_x;
      add_side<A, 0, -1, S>(in, st, p, c, cw, pb0_x + i, x_lower, u_p, a_p, b, neighbours);
      add_side<A, 0, 1, S>(in, st, p, c, cw, pb0_x + i, x_upper, u_p, a_p, b, neighbours);
      if constexpr (Dim == 3) {
        add_side<A, 1, -1, S>(in, st, p, c, cw, pb0_y + i, y_lower, u_p, a_p, b, neighbours);
        add_side<A, 1, 1, S>(in, st, p, c, cw, pb0_y + i, y_upper, u_p, a_p, b, neighbours);
      }
      add_side<A, 2, -1, S>(in, st, p, c, cw, pb0_z + i, z_lower, u_p, a_p, b, neighbours);
      add_side<A, 2, 1, S>(in, st, p, c, cw, pb0_z + i, z_upper, u_p, a_p, b, neighbours);
      const double pressure_force = -face_eps[p] * area_a * (pressure[c] - pressure[cw]);
      const double value = (neighbours + b + pressure_force) / a_p;
      diagonal[p] = a_p;
      predicted[p] = value;
      bad += value - value;  // NaN if some value is not finite
    }
  }
  return bad == 0.0;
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
