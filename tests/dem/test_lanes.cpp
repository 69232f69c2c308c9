// The force pass's vector lanes (dem/lanes.hpp) against the scalar contact law of
// contact_law.hpp: the same contacts, lane by lane, and the gathers and scatters of Vec3 records.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/rng.hpp"
#include "dem/contact_law.hpp"
#include "dem/lanes.hpp"

namespace bedmix::dem {
namespace {

constexpr int W = lanes::width;

struct Contact {
  Vec3 xi, xj, vi, vj, wi, wj, vdi, vdj, wdi, wdj, spring;
  double ri, rj, eta_n, eta_t;
};

struct Outcome {
  bool touching;
  Vec3 spring, f, arm;
  bool sliding = false;
};

// The scalar law, composed from contact_law.hpp's functors as the force pass composes it.
Outcome scalar_law(const Contact& c, const ContactCoefficients& cc, double drift_dt, bool separate_drift) {
  const Vec3 d = c.xj - c.xi;
  const double dist2 = norm2(d);
  const double reach = c.ri + c.rj;
  Outcome o{dist2 < reach * reach, {}, {}, {}};
  if (!o.touching) return o;
  const double dist = std::sqrt(dist2);
  const Vec3 nrm = d / dist;
  const double overlap = reach - dist;
  const Vec3 v_rel = c.vi - c.vj + cross(c.ri * c.wi + c.rj * c.wj, nrm);
  const double vn = dot(v_rel, nrm);
  const Vec3 vt = v_rel - vn * nrm;
  const double fn = LinearSpringDashpotNormal{cc.normal_stiffness, c.eta_n}(overlap, vn);
  Vec3 spring = rotate_spring_into_plane(c.spring, nrm);
  if (separate_drift) {
    const Vec3 vd_rel = c.vdi - c.vdj + cross(c.ri * c.wdi + c.rj * c.wdj, nrm);
    spring += drift_dt * (vd_rel - dot(vd_rel, nrm) * nrm);
  } else {
    spring += drift_dt * vt;
  }
  const Vec3 trial = -cc.tangential_stiffness * spring - c.eta_t * vt;
  o.sliding = norm(trial) > cc.friction * std::fabs(fn);
  const Vec3 ft = CoulombTangentialSpringDashpot{cc.tangential_stiffness, c.eta_t, cc.friction}(spring, vt, fn);
  o.spring = spring;
  o.f = ft - fn * nrm;
  o.arm = cross(nrm, ft);
  return o;
}

Vec3 random_vector(Rng& rng, double scale) {
  return {rng.uniform(-scale, scale), rng.uniform(-scale, scale), rng.uniform(-scale, scale)};
}

// Contacts of spheres of radius 0.5-0.6 mm: centres 0.9-1.1 of their reach apart (about half
// touching, none within a relative 1e-6 of the reach), speeds up to 0.1 m/s, springs up to 3e-5 m (so that both sticking and
// sliding contacts occur for mu = 0.1).
std::vector<Contact> random_contacts(std::size_t count, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<Contact> out;
  while (out.size() < count) {
    Contact c;
    c.ri = rng.uniform(5e-4, 6e-4);
    c.rj = rng.uniform(5e-4, 6e-4);
    const double ratio = rng.uniform(0.9, 1.1);
    if (std::fabs(ratio - 1.0) < 1e-6) continue;
    Vec3 dir = random_vector(rng, 1.0);
    if (norm(dir) < 0.1) continue;
    dir = dir / norm(dir);
    c.xi = random_vector(rng, 0.01);
    c.xj = c.xi + ratio * (c.ri + c.rj) * dir;
    c.vi = random_vector(rng, 0.1);
    c.vj = random_vector(rng, 0.1);
    c.wi = random_vector(rng, 200.0);
    c.wj = random_vector(rng, 200.0);
    c.vdi = random_vector(rng, 0.1);
    c.vdj = random_vector(rng, 0.1);
    c.wdi = random_vector(rng, 200.0);
    c.wdj = random_vector(rng, 200.0);
    c.spring = random_vector(rng, 3e-5);
    c.eta_n = rng.uniform(0.0, 2e-3);
    c.eta_t = rng.uniform(0.0, 1e-3);
    out.push_back(c);
  }
  return out;
}

double relative(const Vec3& a, const Vec3& b, double scale) { return norm(a - b) / std::max(norm(b), scale); }

// Every lane of pair_law equals the scalar law to round-off (1e-12 of the force or spring) for
// both spring drifts and for friction on and off; the touching test is the same bit.
TEST(Lanes, PairLawMatchesTheScalarContactLaw) {
  const std::vector<Contact> contacts = random_contacts(64 * W, 2026);
  for (const double friction : {0.1, 0.0, 1e3}) {
    ContactCoefficients cc = ContactCoefficients::from({7.0, 0.97, 0.33, friction});
    for (const bool separate : {false, true}) {
      const double drift_dt = 1e-5;
      const lanes::PairConstants constants{cc.normal_stiffness, cc.tangential_stiffness, cc.friction, drift_dt};
      std::size_t touching = 0, sliding = 0;
      double worst_f = 0.0, worst_spring = 0.0, worst_arm = 0.0;
      for (std::size_t g = 0; g < contacts.size(); g += W) {
        lanes::PairState s;
        lanes::Real eta_n, eta_t;
        for (int k = 0; k < W; ++k) {
          const Contact& c = contacts[g + static_cast<std::size_t>(k)];
          const Vec3 d = c.xj - c.xi;
          const auto put = [k](lanes::V3& to, const Vec3& from) {
            to.x[k] = from.x;
            to.y[k] = from.y;
            to.z[k] = from.z;
          };
          put(s.d, d);
          put(s.vi, c.vi);
          put(s.vj, c.vj);
          put(s.wi, c.wi);
          put(s.wj, c.wj);
          put(s.vdi, c.vdi);
          put(s.vdj, c.vdj);
          put(s.wdi, c.wdi);
          put(s.wdj, c.wdj);
          put(s.spring, c.spring);
          s.ri[k] = c.ri;
          s.rj[k] = c.rj;
          eta_n[k] = c.eta_n;
          eta_t[k] = c.eta_t;
        }
        const lanes::PairResult r = separate ? lanes::pair_law<true>(s, eta_n, eta_t, constants)
                                             : lanes::pair_law<false>(s, eta_n, eta_t, constants);
        for (int k = 0; k < W; ++k) {
          const Contact& c = contacts[g + static_cast<std::size_t>(k)];
          const Outcome want = scalar_law(c, cc, drift_dt, separate);
          ASSERT_EQ(r.touching[k] != 0, want.touching);
          const Vec3 spring{r.spring.x[k], r.spring.y[k], r.spring.z[k]};
          const Vec3 f{r.f.x[k], r.f.y[k], r.f.z[k]};
          const Vec3 arm{r.arm.x[k], r.arm.y[k], r.arm.z[k]};
          if (!want.touching) {
            EXPECT_EQ(spring, Vec3{});
            EXPECT_EQ(f, Vec3{});
            EXPECT_EQ(arm, Vec3{});
            continue;
          }
          ++touching;
          if (want.sliding) ++sliding;
          // (forces below that of a 1 micron overlap compared absolutely: the overlap is a
          // difference of nearly equal lengths, its last bits are round-off)
          const double force_scale = cc.normal_stiffness * 1e-6;
          worst_f = std::max(worst_f, relative(f, want.f, force_scale));
          worst_spring = std::max(worst_spring, relative(spring, want.spring, 1e-12));
          worst_arm = std::max(worst_arm, relative(arm, want.arm, force_scale));
        }
      }
      std::printf("mu %g, %s drift: %zu touching (%zu sliding), worst relative difference f %.1e, spring %.1e, arm %.1e\n",
                  friction, separate ? "separate" : "own", touching, sliding, worst_f, worst_spring, worst_arm);
      EXPECT_GT(touching, contacts.size() / 4);
      if (friction == 0.1) {  // both regimes exercised
        EXPECT_GT(sliding, touching / 10);
        EXPECT_LT(sliding, touching - touching / 10);
      }
      EXPECT_LT(worst_f, 1e-12);
      EXPECT_LT(worst_spring, 1e-12);
      EXPECT_LT(worst_arm, 1e-12);
    }
  }
}

TEST(Lanes, InverseRootIsAccurate) {
  Rng rng(7);
  double worst = 0.0;
  for (int n = 0; n < 1000; ++n) {
    lanes::Real a;
    for (int k = 0; k < W; ++k) a[k] = std::pow(10.0, rng.uniform(-20.0, 20.0));
    const lanes::Real y = lanes::rsqrt(a);
    for (int k = 0; k < W; ++k) worst = std::max(worst, std::fabs(y[k] * std::sqrt(a[k]) - 1.0));
  }
  std::printf("1/sqrt: worst relative error %.2e\n", worst);
  EXPECT_LT(worst, 1e-15);
}

// Loads and stores of Vec3 records at one address per lane: the right record in the right lane,
// the last record of an array readable, and a partial store leaving the other records alone.
TEST(Lanes, GatherAndScatterOfRecords) {
  std::vector<Vec3> records(3 * W);
  for (std::size_t k = 0; k < records.size(); ++k) records[k] = {1.0 * k, 100.0 + k, 1e4 + k};
  const Vec3* from[W];
  for (int k = 0; k < W; ++k) from[k] = &records[records.size() - 1 - static_cast<std::size_t>(3 * k)];
  const lanes::V3 v = lanes::load(from);
  for (int k = 0; k < W; ++k) {
    EXPECT_EQ(v.x[k], from[k]->x);
    EXPECT_EQ(v.y[k], from[k]->y);
    EXPECT_EQ(v.z[k], from[k]->z);
  }
  std::vector<Vec3> out(2 * W, Vec3{-1.0, -1.0, -1.0});
  Vec3* to[W];
  for (int k = 0; k < W; ++k) to[k] = &out[static_cast<std::size_t>(2 * k)];
  const int valid = W - 1;
  lanes::store(v, to, valid);
  for (int k = 0; k < W; ++k) {
    const Vec3 want = k < valid ? *from[k] : Vec3{-1.0, -1.0, -1.0};
    EXPECT_EQ(out[static_cast<std::size_t>(2 * k)], want) << "lane " << k;
    EXPECT_EQ(out[static_cast<std::size_t>(2 * k + 1)], (Vec3{-1.0, -1.0, -1.0})) << "between lanes " << k;
  }
}

}  // namespace
}  // namespace bedmix::dem
