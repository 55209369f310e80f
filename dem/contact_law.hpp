#pragma once
// The contact law as a composition of policies, Normal x Tangential x Rolling x Cohesion, in the manner
// of LIGGGHTS and MercuryDPM. The engine instantiates its contact loops once per composition
// (see contact_kernels.hpp), so there is no virtual call per contact; adding an effect means adding a
// policy and listing it there, without touching the time-step loop.
#include <algorithm>
#include <cmath>

#include "dem/math.hpp"

namespace demcal::dem {

// Coefficients of one material pair, precomputed once per system. Every contact of every thread reads
// them, so each set starts a cache line of its own and fills its lines alone: a neighbour on the same
// line written by one thread (a small heap block) would make the other threads miss them again and
// again.
struct alignas(64) PairCoefficients {
  double youngs_eff = 0;    // Y*
  double shear_eff = 0;     // G*
  double damping_beta = 0;  // |beta| for the set restitution
  double restitution = 0;
  double static_friction = 0;
  double rolling_friction = 0;
  double cohesion_energy_density = 0;
  double restitution_velocity_scale = 0;  // v0 of e(v); 0 = constant restitution
  // Damping coefficients are gamma = factor * sqrt(sqrt(R* delta) m*) with the square root shared by the
  // normal and tangential laws: gamma_n = 2 sqrt(5/6) beta sqrt(2 Y*) (.), gamma_t = 2 sqrt(5/6) beta sqrt(8
  // G*) (.).
  double normal_damping_factor = 0;      // without beta, which may depend on the impact speed
  double tangential_damping_factor = 0;  // with beta
};

// Everything a contact needs, in world coordinates. The normal points from body b to body a.
struct ContactInput {
  double overlap;          // > 0
  double sqrt_rd;          // sqrt(radius_eff * overlap), shared by the normal, tangential and rolling laws
  double sqrt_rd_mass;     // sqrt(sqrt_rd * mass_eff), shared by the normal and tangential damping
  Vec3 normal;             // unit, from b to a
  Vec3 relative_velocity;  // of a's contact point relative to b's
  Vec3 omega_a, omega_b;   // body angular velocities (walls: their angular velocity)
  Vec3 axis_a, axis_b;     // omega / |omega|, zero when not spinning (b: unused for a wall)
  double arm_a, arm_b;     // rolling lever arms: body centre of mass to contact point, across omega
  double radius_eff;       // R*
  double mass_eff;         // m*, already scaled by this contact's share of its body-pair group
  double dt;
  const PairCoefficients* coeffs;
  bool b_is_wall;
};

// Per-contact state kept across steps.
struct ContactHistory {
  Vec3 shear{0, 0, 0};           // tangential spring displacement
  Vec3 rolling_torque{0, 0, 0};  // elastic-plastic rolling spring moment
  double impact_speed = -1;      // normal approach speed at first touch (< 0: not yet touched)
};

struct ContactOutput {
  Vec3 force_on_a{0, 0, 0};
  double normal_force = 0;         // |Fn| >= 0, for rolling resistance and reporting
  Vec3 rolling_torque_a{0, 0, 0};  // resistance torques (clamped later by the integrator)
  Vec3 rolling_torque_b{0, 0, 0};
  Vec3 elastic_rolling_torque_a{0, 0, 0};  // spring rolling moments (not clamped)
};

// What a contact adds to one of its bodies.
struct ContactSide {
  Vec3 force, torque, rolling;
};

// Normal contact stiffness used to share the body-pair mass among simultaneous contacts.
inline double hertz_normal_stiffness(double youngs_eff, double radius_eff, double overlap) {
  return 2.0 * youngs_eff * std::sqrt(radius_eff * overlap);
}

// --- Normal ---------------------------------------------------------------------------------------
// Hertz with restitution-based damping; optional velocity-dependent restitution e(v) = e0 (v/v0)^(-1/5)
// capped at e0 for v < v0 (the quasi-static viscoelastic law), evaluated at the first-touch speed.
struct HertzNormal {
  template <class DampingOf>
  DEMCAL_ALWAYS_INLINE static double force(const ContactInput& in, ContactHistory& h, double vn,
                                           double& stiffness, DampingOf damping_of) {
    const PairCoefficients& c = *in.coeffs;
    const double sqrt_rd = in.sqrt_rd;
    stiffness = 2.0 * c.youngs_eff * sqrt_rd;
    const double elastic = (4.0 / 3.0) * c.youngs_eff * sqrt_rd * in.overlap;
    if (h.impact_speed < 0) h.impact_speed = std::max(0.0, -vn);
    double beta = c.damping_beta;
    if (c.restitution_velocity_scale > 0 && h.impact_speed > c.restitution_velocity_scale) {
      const double e = c.restitution * std::pow(h.impact_speed / c.restitution_velocity_scale, -0.2);
      beta = damping_of(e);
    }
    const double gamma = c.normal_damping_factor * beta * in.sqrt_rd_mass;
    return elastic - gamma * vn;
  }
};

// --- Tangential -----------------------------------------------------------------------------------
// Mindlin no-slip spring with history and Coulomb cap (as LIGGGHTS 'tangential history').
struct MindlinHistoryTangential {
  DEMCAL_ALWAYS_INLINE static Vec3 force(const ContactInput& in, ContactHistory& h, const Vec3& vt,
                                         double fn) {
    const PairCoefficients& c = *in.coeffs;
    const double kt = 8.0 * c.shear_eff * in.sqrt_rd;
    // Keep the spring in the current tangent plane without changing its length.
    const double len0_sq = h.shear.squaredNorm();
    h.shear -= in.normal * in.normal.dot(h.shear);
    const double len1_sq = h.shear.squaredNorm();
    if (len1_sq > 0) h.shear *= std::sqrt(len0_sq / len1_sq);
    h.shear += vt * in.dt;
    const double gamma = c.tangential_damping_factor * in.sqrt_rd_mass;
    const Vec3 elastic = -kt * h.shear;
    const double cap = c.static_friction * std::max(fn, 0.0);
    const double e2 = elastic.squaredNorm();
    if (e2 > cap * cap) {
      const double ratio = cap / std::sqrt(e2);
      h.shear *= ratio;
      return elastic * ratio;  // sliding: no damping
    }
    return elastic - gamma * vt;
  }
};

// Lever arm of the constant rolling torque. kAcrossSpin: distance from the centre of mass to the contact
// point measured perpendicular to the body's spin axis, which equals EDEM's R_i for a sphere and is the
// rolling radius of a cylinder whatever member touches; kCentreOfMass: EDEM's literal R_i = |x_c - x_cm|.
enum class RollingArm { kAcrossSpin, kCentreOfMass };

// --- Rolling --------------------------------------------------------------------------------------
struct NoRolling {
  static constexpr bool has_elastic_torque = false;
  DEMCAL_ALWAYS_INLINE static void torque(const ContactInput&, ContactHistory&, double, ContactOutput&) {}
};

// EDEM's constant directional torque: each body feels -mu_r |Fn| R_i omega_i/|omega_i| with its own omega.
struct ConstantDirectionalTorqueRolling {
  static constexpr bool has_elastic_torque = false;
  DEMCAL_ALWAYS_INLINE static void torque(const ContactInput& in, ContactHistory&, double fn,
                                          ContactOutput& out) {
    const double mr = in.coeffs->rolling_friction * fn;
    out.rolling_torque_a = -(mr * in.arm_a) * in.axis_a;
    if (!in.b_is_wall) out.rolling_torque_b = -(mr * in.arm_b) * in.axis_b;
  }
};

// Elastic-plastic spring-dashpot (LIGGGHTS epsd2 type): a rolling spring kr = kt R*^2 on the relative
// rotation, capped at mu_r |Fn| R*.
struct ElasticPlasticRolling {
  static constexpr bool has_elastic_torque = true;  // out.elastic_rolling_torque_a
  DEMCAL_ALWAYS_INLINE static void torque(const ContactInput& in, ContactHistory& h, double fn,
                                          ContactOutput& out) {
    const PairCoefficients& c = *in.coeffs;
    const double kt = 8.0 * c.shear_eff * in.sqrt_rd;
    const double kr = kt * in.radius_eff * in.radius_eff;
    Vec3 dtheta = (in.omega_a - in.omega_b) * in.dt;
    dtheta -= in.normal * in.normal.dot(dtheta);  // twisting is not resisted
    h.rolling_torque -= in.normal * in.normal.dot(h.rolling_torque);
    h.rolling_torque -= kr * dtheta;
    const double cap = c.rolling_friction * std::max(fn, 0.0) * in.radius_eff;
    const double m = h.rolling_torque.norm();
    if (m > cap && m > 0) h.rolling_torque *= cap / m;
    out.elastic_rolling_torque_a = h.rolling_torque;
  }
};

// --- Cohesion -------------------------------------------------------------------------------------
struct NoCohesion {
  DEMCAL_ALWAYS_INLINE static double force(const ContactInput&) { return 0.0; }
};

// EDEM-style linear cohesion: attraction k * A with A the contact area pi * a^2 (a^2 = R* delta).
struct LinearCohesion {
  DEMCAL_ALWAYS_INLINE static double force(const ContactInput& in) {
    return in.coeffs->cohesion_energy_density * kPi * in.radius_eff * in.overlap;
  }
};

// --- Composition ----------------------------------------------------------------------------------
template <class Normal, class Tangential, class Rolling, class Cohesion>
struct ContactLaw {
  using normal = Normal;
  using tangential = Tangential;
  using rolling = Rolling;
  using cohesion = Cohesion;
  // Whether the rolling law writes a spring moment (elastic_rolling_torque_a) the engine must add.
  static constexpr bool has_elastic_rolling = Rolling::has_elastic_torque;
  // `stiffness` returns the normal stiffness Sn (for diagnostics).
  template <class DampingOf>
  DEMCAL_ALWAYS_INLINE static void compute(const ContactInput& in, ContactHistory& h, ContactOutput& out,
                                           DampingOf damping_of) {
    const double vn = in.relative_velocity.dot(in.normal);
    double sn = 0;
    const double repulsive = std::max(0.0, Normal::force(in, h, vn, sn, damping_of));
    const double fn_total = repulsive - Cohesion::force(in);
    const Vec3 vt = in.relative_velocity - vn * in.normal;
    const Vec3 ft = Tangential::force(in, h, vt, repulsive);
    out.force_on_a = fn_total * in.normal + ft;
    out.normal_force = repulsive;
    Rolling::torque(in, h, repulsive, out);
  }
};

}  // namespace demcal::dem
