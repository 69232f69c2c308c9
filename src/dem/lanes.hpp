#pragma once
// Several contacts at a time: double vectors of 4 or 8 lanes (GCC vector extensions), loads and
// stores of Vec3 records at one address per lane, and the contact law of contact_law.hpp written
// for them.
//
// The force pass gathers each contact's positions and velocities from particle slots that are
// not contiguous. Left to the auto-vectorizer, every component of every lane is a scalar load and
// an insert (20 per contact); here each lane's Vec3 is one masked load of three doubles and four
// of them are transposed into x, y and z vectors in registers (4 loads and 7 shuffles per
// quantity and four contacts). On machines without AVX the same code runs on scalar loads (the
// build's portable presets: debug, sanitize).
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "core/vec3.hpp"
#include "dem/contact_law.hpp"

#if defined(__AVX__)
#include <immintrin.h>
#endif

// The 32- and 64-byte vector types are passed by value between always-inlined functions only;
// without AVX GCC warns (-Wpsabi, at the end of each translation unit that uses them) that such a
// signature would have a different ABI. It never becomes a call, so the components that include
// this header compile with -Wno-psabi (src/dem/CMakeLists.txt, tests/dem/CMakeLists.txt).

namespace bedmix::dem::lanes {

#define BEDMIX_LANE_INLINE inline __attribute__((always_inline))

/// Contacts per vector: 8 with AVX-512 (the force pass's law is one long dependent chain per
/// contact, so twice the contacts per instruction keep twice as many chains in flight), else 4.
#if defined(__AVX512F__) && defined(__AVX512VL__)
inline constexpr int width = 8;
#else
inline constexpr int width = 4;
#endif
using Real = double __attribute__((vector_size(8 * width)));        ///< one double per lane
using Mask = std::int64_t __attribute__((vector_size(8 * width)));  ///< per lane all ones (true) or zero

BEDMIX_LANE_INLINE Real splat(double s) { return Real{} + s; }

BEDMIX_LANE_INLINE Real sqrt(Real a) {
#if defined(__AVX512F__) && defined(__AVX512VL__)
  return _mm512_maskz_sqrt_pd(0xff, a);  // (the unmasked intrinsics trip GCC 12's
                                          // -Wmaybe-uninitialized)
#elif defined(__AVX__)
  return _mm256_sqrt_pd(a);
#else
  for (int k = 0; k < width; ++k) a[k] = std::sqrt(a[k]);
  return a;
#endif
}

/// 1 / sqrt(a), to within about 2 ulp (with AVX-512: the 14-bit estimate and two Newton steps,
/// which keep the divider free; the force pass takes two roots per contact. Otherwise the
/// correctly rounded quotient).
BEDMIX_LANE_INLINE Real rsqrt(Real a) {
#if defined(__AVX512F__) && defined(__AVX512VL__)
  const Real half_a = splat(0.5) * a;
  Real y = _mm512_maskz_rsqrt14_pd(0xff, a);  // relative error < 2^-14
  y = y * (splat(1.5) - half_a * y * y);     // < 2^-27
  return y * (splat(1.5) - half_a * y * y);  // < 2^-52 (rounding)
#else
  return splat(1.0) / lanes::sqrt(a);
#endif
}

BEDMIX_LANE_INLINE Real abs(Real a) {
  return std::bit_cast<Real>(std::bit_cast<Mask>(a) & (Mask{} + INT64_MAX));
}

/// Round to the nearest integer, ties to even (std::nearbyint in the default rounding mode).
BEDMIX_LANE_INLINE Real nearbyint(Real a) {
#if defined(__AVX512F__) && defined(__AVX512VL__)
  return _mm512_maskz_roundscale_pd(0xff, a, _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
#elif defined(__AVX__)
  return _mm256_round_pd(a, _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
#else
  for (int k = 0; k < width; ++k) a[k] = std::nearbyint(a[k]);
  return a;
#endif
}

BEDMIX_LANE_INLINE Real select(Mask m, Real a, Real b) { return m ? a : b; }

/// One Vec3 per lane.
struct V3 {
  Real x, y, z;
};

BEDMIX_LANE_INLINE V3 operator+(const V3& a, const V3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
BEDMIX_LANE_INLINE V3 operator-(const V3& a, const V3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
BEDMIX_LANE_INLINE V3 operator-(const V3& a) { return {-a.x, -a.y, -a.z}; }
BEDMIX_LANE_INLINE V3 operator*(Real s, const V3& a) { return {s * a.x, s * a.y, s * a.z}; }
BEDMIX_LANE_INLINE Real dot(const V3& a, const V3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
BEDMIX_LANE_INLINE V3 cross(const V3& a, const V3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
BEDMIX_LANE_INLINE V3 select(Mask m, const V3& a, const V3& b) { return {m ? a.x : b.x, m ? a.y : b.y, m ? a.z : b.z}; }

/// Lane k's value from p[k].
BEDMIX_LANE_INLINE Real load(const double* const (&p)[width]) {
  Real r;
  for (int k = 0; k < width; ++k) r[k] = *p[k];
  return r;
}

#if defined(__AVX__)
namespace detail {
// Four Vec3 records as x, y, z registers: each record is three doubles of a 32-byte register
// (masked: the fourth double is never read, so the last record of an array is safe), then a
// 4x4 transpose without its fourth row.
BEDMIX_LANE_INLINE void load4(const Vec3* a, const Vec3* b, const Vec3* c, const Vec3* d, __m256d& x, __m256d& y,
                              __m256d& z) {
#if defined(__AVX512VL__)
  const auto part = [](const Vec3* p) __attribute__((always_inline)) { return _mm256_maskz_loadu_pd(0x7, &p->x); };
#else
  const __m256i three = _mm256_set_epi64x(0, -1, -1, -1);
  const auto part = [three](const Vec3* p) __attribute__((always_inline)) { return _mm256_maskload_pd(&p->x, three); };
#endif
  const __m256d ra = part(a), rb = part(b), rc = part(c), rd = part(d);
  const __m256d ab_lo = _mm256_unpacklo_pd(ra, rb);  // a.x b.x a.z b.z
  const __m256d ab_hi = _mm256_unpackhi_pd(ra, rb);  // a.y b.y . .
  const __m256d cd_lo = _mm256_unpacklo_pd(rc, rd);
  const __m256d cd_hi = _mm256_unpackhi_pd(rc, rd);
  x = _mm256_permute2f128_pd(ab_lo, cd_lo, 0x20);
  y = _mm256_permute2f128_pd(ab_hi, cd_hi, 0x20);
  z = _mm256_permute2f128_pd(ab_lo, cd_lo, 0x31);
}

// Lanes of x, y, z back to four records (the first `lanes` of them written).
BEDMIX_LANE_INLINE void store4(__m256d x, __m256d y, __m256d z, Vec3* const* to, int lanes) {
  const __m256d xy_lo = _mm256_unpacklo_pd(x, y);  // x0 y0 x2 y2
  const __m256d xy_hi = _mm256_unpackhi_pd(x, y);  // x1 y1 x3 y3
  const __m256d zz_lo = _mm256_unpacklo_pd(z, z);  // z0 z0 z2 z2
  const __m256d zz_hi = _mm256_unpackhi_pd(z, z);
  const __m256d r[4] = {_mm256_permute2f128_pd(xy_lo, zz_lo, 0x20), _mm256_permute2f128_pd(xy_hi, zz_hi, 0x20),
                        _mm256_permute2f128_pd(xy_lo, zz_lo, 0x31), _mm256_permute2f128_pd(xy_hi, zz_hi, 0x31)};
#if defined(__AVX512VL__)
  for (int k = 0; k < lanes && k < 4; ++k) _mm256_mask_storeu_pd(&to[k]->x, 0x7, r[k]);
#else
  const __m256i three = _mm256_set_epi64x(0, -1, -1, -1);
  for (int k = 0; k < lanes && k < 4; ++k) _mm256_maskstore_pd(&to[k]->x, three, r[k]);
#endif
}
}  // namespace detail
#endif

/// Gathers lane k's Vec3 from p[k].
BEDMIX_LANE_INLINE V3 load(const Vec3* const (&p)[width]) {
#if defined(__AVX512F__) && defined(__AVX512VL__)
  __m256d x0, y0, z0, x1, y1, z1;
  detail::load4(p[0], p[1], p[2], p[3], x0, y0, z0);
  detail::load4(p[4], p[5], p[6], p[7], x1, y1, z1);
  return {__builtin_shufflevector(x0, x1, 0, 1, 2, 3, 4, 5, 6, 7), __builtin_shufflevector(y0, y1, 0, 1, 2, 3, 4, 5, 6, 7),
          __builtin_shufflevector(z0, z1, 0, 1, 2, 3, 4, 5, 6, 7)};
#elif defined(__AVX__)
  V3 r;
  __m256d x, y, z;
  detail::load4(p[0], p[1], p[2], p[3], x, y, z);
  r.x = x;
  r.y = y;
  r.z = z;
  return r;
#else
  V3 r;
  for (int k = 0; k < width; ++k) {
    r.x[k] = p[k]->x;
    r.y[k] = p[k]->y;
    r.z[k] = p[k]->z;
  }
  return r;
#endif
}

/// Stores lane k of `v` to p[k] for the first `lanes` lanes (the others are not written).
BEDMIX_LANE_INLINE void store(const V3& v, Vec3* const (&p)[width], int lanes = width) {
#if defined(__AVX512F__) && defined(__AVX512VL__)
  const auto low = [](Real a) __attribute__((always_inline)) { return __builtin_shufflevector(a, a, 0, 1, 2, 3); };
  const auto high = [](Real a) __attribute__((always_inline)) { return __builtin_shufflevector(a, a, 4, 5, 6, 7); };
  detail::store4(low(v.x), low(v.y), low(v.z), p, lanes);
  if (lanes > 4) detail::store4(high(v.x), high(v.y), high(v.z), p + 4, lanes - 4);
#elif defined(__AVX__)
  detail::store4(v.x, v.y, v.z, p, lanes);
#else
  for (int k = 0; k < lanes; ++k) *p[k] = Vec3{v.x[k], v.y[k], v.z[k]};
#endif
}

/// Stores `width` consecutive doubles.
BEDMIX_LANE_INLINE void store(Real v, double* to) { std::memcpy(to, &v, sizeof v); }

/// One contact per lane, for pair_law: the separation d = x_j - x_i (periodic image taken), the
/// radii, the translational and angular velocities the forces see, the stored spring, and (for
/// velocity Verlet only) the half-step velocities the spring drifts with.
struct PairState {
  V3 d;
  Real ri, rj;
  V3 vi, vj, wi, wj;
  V3 spring;
  V3 vdi, vdj, wdi, wdj;
};

/// The law's constants: contact_law.hpp's coefficients and the spring's drift step.
struct PairConstants {
  double normal_stiffness, tangential_stiffness, friction, drift_dt;
};

struct PairResult {
  Mask touching;  ///< |d| < r_i + r_j
  V3 spring;      ///< the tangential spring advanced to this step (zero when not touching)
  V3 f;           ///< force on i (zero when not touching), N
  V3 arm;         ///< cross(n, f_t): the torque on i is r_i arm, on j r_j arm (zero when not touching)
};

/// The contact law of LinearSpringDashpotNormal, rotate_spring_into_plane and
/// CoulombTangentialSpringDashpot (contact_law.hpp), the same operations in the same order, in
/// every lane, except that the two roots are taken as 1/sqrt and multiplied (rsqrt: within 2 ulp
/// with AVX-512). With `separate_drift` the spring advances with the tangential part of the
/// contact-point velocity of s.vd*, s.wd* (velocity Verlet's half step), otherwise with v_t.
template <bool separate_drift>
BEDMIX_LANE_INLINE PairResult pair_law(const PairState& s, Real eta_n, Real eta_t, const PairConstants& c) {
  const Real dist2 = dot(s.d, s.d);
  const Real reach = s.ri + s.rj;
  PairResult out;
  out.touching = dist2 < reach * reach;
  const Real inv_dist = lanes::rsqrt(dist2);
  const V3 nrm = inv_dist * s.d;
  const Real overlap = reach - dist2 * inv_dist;
  const V3 v_rel = s.vi - s.vj + cross(s.ri * s.wi + s.rj * s.wj, nrm);
  const Real vn = dot(v_rel, nrm);
  const V3 vt = v_rel - vn * nrm;
  const Real fn = splat(c.normal_stiffness) * overlap + eta_n * vn;
  V3 spring = s.spring - dot(s.spring, nrm) * nrm;
  const Real dt = splat(c.drift_dt);
  if constexpr (separate_drift) {
    const V3 vd_rel = s.vdi - s.vdj + cross(s.ri * s.wdi + s.rj * s.wdj, nrm);
    spring = spring + dt * (vd_rel - dot(vd_rel, nrm) * nrm);
  } else {
    spring = spring + dt * vt;
  }
  // Coulomb limit, as CoulombTangentialSpringDashpot
  const Real kt = splat(c.tangential_stiffness);
  V3 f = -kt * spring - eta_t * vt;
  const Real limit = splat(c.friction) * lanes::abs(fn);
  const Real f2 = dot(f, f);
  const Mask sliding = f2 > limit * limit;
  const Mask held = limit > splat(0.0);
  const Real shrink = limit * lanes::rsqrt(f2);
  const Real scale = select(sliding, select(held, shrink, splat(0.0)), splat(1.0));
  f = scale * f;
  const Real back = select(held, splat(-1.0 / c.tangential_stiffness), splat(0.0));
  const V3 slid = back * (f + eta_t * vt);
  spring = select(sliding, slid, spring);

  const V3 zero{};
  out.spring = select(out.touching, spring, zero);
  out.f = select(out.touching, f - fn * nrm, zero);
  out.arm = select(out.touching, cross(nrm, f), zero);
  return out;
}

#undef BEDMIX_LANE_INLINE

}  // namespace bedmix::dem::lanes
