#pragma once
// The soft-sphere contact law of the discrete particle model, as small functors that take plain
// numbers and know nothing of the particle storage (STYLE.md: normal, tangential and damping parts).
//
// Linear spring-dashpot in the normal direction, tangential spring-dashpot limited by Coulomb
// friction, after van der Hoef et al. (2006) and Deen et al., Chem. Eng. Sci. 62 (2007) 28.
// Sign convention: n points from particle i to particle j (or from a particle to a wall); the
// overlap is positive in contact; v_t is the tangential velocity of i's contact point relative to
// j's; every force returned acts on i.
#include <cmath>

#include "core/constants.hpp"
#include "core/vec3.hpp"

namespace bedmix::dem {

/// What a case gives for one kind of contact (particle-particle or particle-wall).
struct ContactParameters {
  double stiffness = 7.0;                 ///< normal spring constant k_n, N/m
  double restitution = 0.97;              ///< normal restitution e_n, (0, 1]
  double tangential_restitution = 0.33;   ///< tangential restitution e_t (sticking contacts), (0, 1]
  double friction = 0.1;                  ///< Coulomb friction coefficient mu, >= 0
};

/// Damping factor alpha with eta = alpha sqrt(m k), from a restitution coefficient e:
/// alpha = -2 ln e / sqrt(pi^2 + ln^2 e) (the damped linear oscillator; Deen et al. 2007).
inline double damping_factor(double restitution) {
  const double l = std::log(restitution);
  return -2.0 * l / std::sqrt(constants::pi * constants::pi + l * l);
}

/// Ratio of the tangential to the normal effective mass of a contact between solid spheres: an
/// impulse J at the contact point changes the tangential contact-point velocity by
/// J (1/m_i + 1/m_j)(1 + 5/2), so m_t = (2/7) m_eff.
inline constexpr double tangential_mass_ratio = 2.0 / 7.0;

/// k_t = (2/7) k_n (pi^2 + ln^2 e_t) / (pi^2 + ln^2 e_n): the tangential oscillation of a sticking
/// contact lasts as long as the normal one and reverses the tangential velocity by -e_t (Deen et al.
/// 2007; derived again in docs/dem.md).
inline double tangential_stiffness(const ContactParameters& p) {
  const double ln = std::log(p.restitution);
  const double lt = std::log(p.tangential_restitution);
  constexpr double pi2 = constants::pi * constants::pi;
  return tangential_mass_ratio * p.stiffness * (pi2 + lt * lt) / (pi2 + ln * ln);
}

/// Duration of a linear spring-dashpot contact, t_c = pi / sqrt(k/m - (eta/2m)^2)
/// = sqrt(m/k) sqrt(pi^2 + ln^2 e), s.
inline double contact_time(double stiffness, double restitution, double effective_mass) {
  const double l = std::log(restitution);
  return std::sqrt(effective_mass / stiffness) * std::sqrt(constants::pi * constants::pi + l * l);
}

/// The mass-independent coefficients of one kind of contact; the dampings follow from them and a
/// pair's effective mass.
struct ContactCoefficients {
  double normal_stiffness = 0.0;         ///< k_n, N/m
  double tangential_stiffness = 0.0;     ///< k_t, N/m
  double normal_damping_factor = 0.0;    ///< alpha_n: eta_n = alpha_n sqrt(m_eff k_n)
  double tangential_damping_factor = 0.0;///< alpha_t: eta_t = alpha_t sqrt((2/7) m_eff k_t)
  double friction = 0.0;                 ///< mu

  static ContactCoefficients from(const ContactParameters& p) {
    ContactCoefficients c;
    c.normal_stiffness = p.stiffness;
    c.tangential_stiffness = dem::tangential_stiffness(p);
    c.normal_damping_factor = damping_factor(p.restitution);
    c.tangential_damping_factor = damping_factor(p.tangential_restitution);
    c.friction = p.friction;
    return c;
  }
  double normal_damping(double effective_mass) const {
    return normal_damping_factor * std::sqrt(effective_mass * normal_stiffness);
  }
  double tangential_damping(double effective_mass) const {
    return tangential_damping_factor * std::sqrt(tangential_mass_ratio * effective_mass * tangential_stiffness);
  }
};

/// Normal part: F_n = k_n delta + eta_n v_n (repulsive when positive), delta the overlap (m) and
/// v_n the approach speed (m/s, positive when closing). Not clipped at zero, so that the
/// restitution is exactly e_n (the force turns slightly attractive at the end of a damped contact).
struct LinearSpringDashpotNormal {
  double stiffness;  ///< k_n, N/m
  double damping;    ///< eta_n, kg/s
  double operator()(double overlap, double approach_speed) const {
    return stiffness * overlap + damping * approach_speed;
  }
};

/// Tangential part: F_t = -k_t xi - eta_t v_t, limited to mu |F_n| (Coulomb). `spring` is the
/// tangential spring displacement xi (m), already advanced to this step; when the contact slides
/// it is reset so that the spring and dashpot together give the friction limit (Luding 2008,
/// Granular Matter 10, 235; as LAMMPS gran/hooke/history).
struct CoulombTangentialSpringDashpot {
  double stiffness;  ///< k_t, N/m
  double damping;    ///< eta_t, kg/s
  double friction;   ///< mu
  /// Branch-free (selects only). The solver's pair loop runs the same law in vector lanes
  /// (lanes::pair_law, held to this functor by tests/dem/test_lanes.cpp); the wall contacts and
  /// the tests call this one.
  Vec3 operator()(Vec3& spring, const Vec3& tangential_velocity, double normal_force) const {
    Vec3 f = -stiffness * spring - damping * tangential_velocity;
    const double limit = friction * std::fabs(normal_force);
    const double f2 = norm2(f);
    const bool sliding = f2 > limit * limit;
    const bool held = limit > 0.0;  // no friction at all: neither force nor spring
    const double shrink = limit / std::sqrt(f2);  // computed in every case: selects, no branch
    const double scale = sliding ? (held ? shrink : 0.0) : 1.0;
    f *= scale;
    const Vec3 slid = (held ? -1.0 / stiffness : 0.0) * (f + damping * tangential_velocity);
    spring = select(sliding, slid, spring);
    return f;
  }
};

/// Brings a stored tangential spring into the current tangent plane (normal n) by projection, so
/// that the history follows the rotation of the contact (as LAMMPS gran/hooke/history; the length
/// changes only at second order in the rotation per step).
inline Vec3 rotate_spring_into_plane(const Vec3& spring, const Vec3& normal) {
  return spring - dot(spring, normal) * normal;
}

}  // namespace bedmix::dem
