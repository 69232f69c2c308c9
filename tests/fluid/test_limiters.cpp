// fluid/limiters.hpp: the textbook limiter values, and the vectorisable face values of the gas
// solver (tvd_face_value) against the textbook form of the two-fluid model (limited_face_value).
#include <gtest/gtest.h>

#include <cmath>

#include "core/rng.hpp"
#include "fluid/limiters.hpp"

namespace bedmix::fluid {
namespace {

TEST(Limiters, HaveTheirTextbookValues) {
  for (double r : {-1.0, 0.0}) {
    EXPECT_EQ(van_leer_limiter(r), 0.0);
    EXPECT_EQ(superbee_limiter(r), 0.0);
    EXPECT_EQ(minmod_limiter(r), 0.0);
  }
  EXPECT_DOUBLE_EQ(van_leer_limiter(1.0), 1.0);
  EXPECT_DOUBLE_EQ(superbee_limiter(1.0), 1.0);
  EXPECT_DOUBLE_EQ(minmod_limiter(1.0), 1.0);
  EXPECT_DOUBLE_EQ(superbee_limiter(0.25), 0.5);  // min(2r, 1)
  EXPECT_DOUBLE_EQ(superbee_limiter(1.5), 1.5);   // min(r, 2)
  EXPECT_DOUBLE_EQ(superbee_limiter(3.0), 2.0);
  EXPECT_DOUBLE_EQ(flux_limiter(Limiter::upwind, 2.0), 0.0);
}

// The two forms of the face value differ in rounding only (van Leer: one division instead of two).
TEST(Limiters, VectorisableFaceValuesMatchTheTextbookForm) {
  Rng rng(7);
  for (int k = 0; k < 10000; ++k) {
    const double far = rng.uniform(-1.0, 1.0), up = rng.uniform(-1.0, 1.0), down = rng.uniform(-1.0, 1.0);
    EXPECT_EQ(tvd_face_value<Limiter::upwind>(far, up, down), up);
    EXPECT_NEAR(tvd_face_value<Limiter::van_leer>(far, up, down), limited_face_value(Limiter::van_leer, far, up, down), 1e-14);
    EXPECT_NEAR(tvd_face_value<Limiter::superbee>(far, up, down), limited_face_value(Limiter::superbee, far, up, down), 1e-14);
  }
  // smooth (linear) data: the midpoint
  EXPECT_DOUBLE_EQ(tvd_face_value<Limiter::van_leer>(0.1, 0.2, 0.3), 0.25);
  EXPECT_DOUBLE_EQ(limited_face_value(Limiter::minmod, 0.1, 0.2, 0.3), 0.25);
  // an extremum: upwind
  EXPECT_EQ(tvd_face_value<Limiter::superbee>(0.3, 0.2, 0.3), 0.2);
}

}  // namespace
}  // namespace bedmix::fluid
