#pragma once
// TVD flux limiters psi(r) and the limited face values built from them, for the gas solver's
// momentum convection (fluid/momentum_predictor.cpp) and the two-fluid model's volume fractions,
// momentum and granular temperature (tfm/two_fluid.cpp). Face value between the upwind value `up`
// and the downwind value `down`, with `far` one further upwind (Sweby 1984):
//   q_f = up + psi(r) (down - up) / 2,   r = (up - far) / (down - up),
// psi of van Leer (1974), Superbee (Roe 1985) or minmod (Roe 1986). psi(1) = 1 (second order on
// smooth data), psi(r <= 0) = 0 (upwind at extrema).
//
// Two forms of the face value, which differ only in rounding:
//  - limited_face_value(): the textbook form with psi(r), a switch on the scheme, and upwind where
//    |down - up| < 1e-14 (the two-fluid model; its tests check the textbook values of psi);
//  - tvd_face_value<L>(): the scheme a template argument and every choice a select, so that it
//    vectorises inside the gas solver's momentum kernel; van Leer as rise jump / (rise + jump)
//    (one division instead of two), upwind only where |down - up| <= 1e-300.
// Each solver keeps its form: changing one would change its results in the last bits.
#include <algorithm>
#include <cmath>

namespace bedmix::fluid {

enum class Limiter { upwind, van_leer, superbee, minmod };

/// van Leer (1974): psi(r) = (r + |r|) / (1 + |r|).
inline double van_leer_limiter(double r) { return (r + std::abs(r)) / (1.0 + std::abs(r)); }
/// Superbee (Roe 1985): psi(r) = max(0, min(2 r, 1), min(r, 2)).
[[gnu::always_inline]] inline double superbee_limiter(double r) {
  return std::max(std::max(0.0, std::min(2.0 * r, 1.0)), std::min(r, 2.0));
}
/// minmod (Roe 1986): psi(r) = max(0, min(r, 1)).
inline double minmod_limiter(double r) { return std::max(0.0, std::min(r, 1.0)); }

/// psi(r) of `limiter` (0 for upwind).
inline double flux_limiter(Limiter limiter, double r) {
  switch (limiter) {
    case Limiter::upwind: return 0.0;
    case Limiter::van_leer: return van_leer_limiter(r);
    case Limiter::superbee: return superbee_limiter(r);
    case Limiter::minmod: return minmod_limiter(r);
  }
  return 0.0;
}

/// up + psi(r) (down - up) / 2, the textbook form; `up` where |down - up| < 1e-14.
inline double limited_face_value(Limiter limiter, double far, double up, double down) {
  const double local = down - up;
  if (limiter == Limiter::upwind || std::abs(local) < 1.0e-14) return up;
  return up + 0.5 * flux_limiter(limiter, (up - far) / local) * local;
}

/// The same face value with selects only (no branches), for vectorised kernels: for van Leer
/// psi(r) (down - up)/2 = rise jump / (rise + jump) when rise = up - far and jump = down - up
/// have the same sign, else 0. Upwind and Superbee (minmod is not needed here) as above;
/// `up` where |down - up| <= 1e-300.
template <Limiter L>
[[gnu::always_inline]] inline double tvd_face_value(double far, double up, double down) {
  static_assert(L != Limiter::minmod, "tvd_face_value: upwind, van_leer or superbee");
  if constexpr (L == Limiter::upwind) {
    (void)far;
    (void)down;
    return up;
  } else {
    const double jump = down - up;
    const double rise = up - far;
    const bool resolved = std::abs(jump) > 1e-300;
    if constexpr (L == Limiter::van_leer) {
      const bool limited = resolved && rise * jump > 0.0;
      const double denominator = limited ? rise + jump : 1.0;
      return limited ? up + rise * jump / denominator : up;
    } else {
      const double r = rise / (resolved ? jump : 1.0);
      return resolved ? up + 0.5 * superbee_limiter(r) * jump : up;
    }
  }
}

}  // namespace bedmix::fluid
