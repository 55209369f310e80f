#pragma once
// Contacts between plain spheres, a batch at a time. The contact loop gathers the touching sphere pairs
// of its block into one array per quantity, and this kernel computes them lane by lane: the compiler
// then turns the square roots and divisions of a whole batch into one vector instruction each, where a
// contact at a time waits on each of them in turn.
//
// The kernel is the lane form of ContactLaw<HertzNormal, MindlinHistoryTangential, Rolling, Cohesion>
// (contact_law.hpp) for two plain spheres with a constant restitution, plus the sphere geometry of the
// engine's pair loop. Each lane does the same operations in the same order as that scalar path does on
// one contact (branches become selects, which pick one already rounded result), so a contact's forces
// have the same bits in any lane of any batch and on the scalar path; a test holds the two to it.
#include "dem/contact_law.hpp"

namespace demcal::dem {

// The overlap of two touching spheres: unit normal from b to a, depth, R* and sqrt(R* depth).
struct SphereOverlap {
  Vec3 normal;
  double overlap, radius_eff, sqrt_rd;
};

// arm() for a plain sphere, whose contact offset is -r' n (or r' n): across the spin it is
// r' sqrt(1 - (axis . n)^2).
DEMCAL_ALWAYS_INLINE inline double sphere_arm(double r, const Vec3& n, const Vec3& axis, double w,
                                              RollingArm mode) {
  if (mode == RollingArm::kCentreOfMass || w == 0) return r;
  const double c = axis.dot(n);
  return r * std::sqrt(std::max(0.0, 1.0 - c * c));
}

// The geometry of two touching spheres whose centres are d apart (d2 = |d|^2 < radius_sum^2).
DEMCAL_ALWAYS_INLINE inline void overlap_geometry(const Vec3& d, double d2, double radius_sum,
                                                  double radius_eff, SphereOverlap& g) {
  const double dist = std::sqrt(d2);
  g.overlap = radius_sum - dist;
  g.normal = dist > 0 ? Vec3(d / dist) : Vec3(0, 0, 1);
  g.radius_eff = radius_eff;
  g.sqrt_rd = std::sqrt(g.radius_eff * g.overlap);
}

// What a contact between two bodies (SpherePair or MemberPair p, overlap g) gives the law besides its
// relative velocity and lever arms, which depend on the bodies' shapes.
template <class BodyPair>
DEMCAL_ALWAYS_INLINE inline ContactInput body_pair_input(const BodyPair& p, const SphereOverlap& g,
                                                         double dt) {
  ContactInput in;
  in.overlap = g.overlap;
  in.sqrt_rd = g.sqrt_rd;
  in.normal = g.normal;
  in.omega_a = p.omega_a;
  in.omega_b = p.omega_b;
  in.axis_a = p.axis_a;
  in.axis_b = p.axis_b;
  in.radius_eff = g.radius_eff;
  in.mass_eff = p.mass_eff;
  in.sqrt_rd_mass = std::sqrt(g.sqrt_rd * in.mass_eff);
  in.dt = dt;
  in.coeffs = p.coeffs;
  in.b_is_wall = false;
  return in;
}

// The rolling spring's moment (elastic-plastic law only) turns a one way and b the other.
template <class Law>
DEMCAL_ALWAYS_INLINE inline void add_spring_moment(const ContactOutput& out, ContactSide& side_a,
                                                   ContactSide& side_b) {
  if constexpr (Law::has_elastic_rolling) {
    side_a.torque += out.elastic_rolling_torque_a;
    side_b.torque -= out.elastic_rolling_torque_a;
  }
}

// What one touching pair of plain spheres needs besides its geometry.
struct SpherePair {
  Vec3 velocity_difference;  // v_a - v_b
  Vec3 omega_a, omega_b, axis_a, axis_b;
  double spin_a, spin_b;  // |omega_a|, |omega_b|
  double radius_sum, radius_b, mass_eff;
  const PairCoefficients* coeffs;
};

// What a touching pair of plain spheres adds to each of its bodies. Their lever arms lie along the
// normal, arm_a = -ra' n and arm_b = rb' n (ra', rb': centre to the contact point halfway through the
// overlap), which turns the two spin cross products of the relative velocity and of the torques into
// one each.
template <class Law, class DampingOf>
DEMCAL_ALWAYS_INLINE inline void sphere_sides(const SpherePair& sp, const SphereOverlap& g, double dt,
                                              RollingArm arm_mode, ContactHistory& history,
                                              DampingOf damping_of, ContactSide& side_a,
                                              ContactSide& side_b) {
  const double ra_contact = sp.radius_sum - sp.radius_b - 0.5 * g.overlap;
  const double rb_contact = sp.radius_b - 0.5 * g.overlap;
  ContactInput in = body_pair_input(sp, g, dt);
  in.relative_velocity =
      sp.velocity_difference - (ra_contact * sp.omega_a + rb_contact * sp.omega_b).cross(g.normal);
  in.arm_a = sphere_arm(ra_contact, g.normal, in.axis_a, sp.spin_a, arm_mode);
  in.arm_b = sphere_arm(rb_contact, g.normal, in.axis_b, sp.spin_b, arm_mode);
  ContactOutput out;
  Law::compute(in, history, out, damping_of);
  // arm_a x F = -ra' n x F and arm_b x (-F) = -rb' n x F: only the tangential force turns them.
  const Vec3 turn = g.normal.cross(out.force_on_a);
  side_a = ContactSide{out.force_on_a, -ra_contact * turn, out.rolling_torque_a};
  side_b = ContactSide{-out.force_on_a, -rb_contact * turn, out.rolling_torque_b};
  add_spring_moment<Law>(out, side_a, side_b);
}

// Rolling lever arm for contact offset r of a body spinning at |omega| = w about unit `axis`.
DEMCAL_ALWAYS_INLINE inline double arm(const Vec3& r, const Vec3& axis, double w, RollingArm mode) {
  if (mode == RollingArm::kCentreOfMass || w == 0) return r.norm();
  return (r - axis * axis.dot(r)).norm();
}

// What one touching pair of clump members (or of a clump member and a sphere) needs besides its geometry.
struct MemberPair {
  Vec3 member_b;            // position of member b
  Vec3 centre_a, centre_b;  // the bodies' centres of mass
  Vec3 vel_a, vel_b, omega_a, omega_b, axis_a, axis_b;
  double spin_a, spin_b;  // |omega_a|, |omega_b|
  double radius_b;        // of member b
  double mass_eff;        // the body pair's, times this contact's stiffness share
  const PairCoefficients* coeffs;
};

// What a touching pair of clump members adds to each of its bodies.
template <class Law, class DampingOf>
DEMCAL_ALWAYS_INLINE inline void member_sides(const MemberPair& mp, const SphereOverlap& g, double dt,
                                              RollingArm arm_mode, ContactHistory& history,
                                              DampingOf damping_of, ContactSide& side_a,
                                              ContactSide& side_b) {
  const double rb_contact = mp.radius_b - 0.5 * g.overlap;
  ContactInput in = body_pair_input(mp, g, dt);
  // Lever arms from each body's centre of mass to the contact point, halfway through the overlap.
  const Vec3 point = mp.member_b + g.normal * rb_contact;
  const Vec3 arm_a = point - mp.centre_a;
  const Vec3 arm_b = point - mp.centre_b;
  in.relative_velocity = (mp.vel_a + mp.omega_a.cross(arm_a)) - (mp.vel_b + mp.omega_b.cross(arm_b));
  in.arm_a = arm(arm_a, in.axis_a, mp.spin_a, arm_mode);
  in.arm_b = arm(arm_b, in.axis_b, mp.spin_b, arm_mode);
  ContactOutput out;
  Law::compute(in, history, out, damping_of);
  const Vec3 fb = -out.force_on_a;
  side_a = ContactSide{out.force_on_a, arm_a.cross(out.force_on_a), out.rolling_torque_a};
  side_b = ContactSide{fb, arm_b.cross(fb), out.rolling_torque_b};
  add_spring_moment<Law>(out, side_a, side_b);
}

// What a touching contact of a body's member with a wall needs besides its overlap (unit normal from
// the wall to the member, depth, sqrt(R* depth), R* = the member's radius).
struct WallPair {
  Vec3 arm;               // from the body's centre of mass to the contact point
  Vec3 vel, omega, axis;  // the body's velocity, angular velocity and spin axis
  double spin;            // |omega|
  Vec3 wall_velocity;     // the wall's at the contact point
  Vec3 wall_omega;        // the wall's angular velocity
  double mass_eff;        // the body's mass times the contact's stiffness share
  const PairCoefficients* coeffs;
};

// What a member's contact with a wall gives its body: the force, and the rolling-resistance torque and
// the rolling spring's moment in `out`; the torque of the force is wp.arm x F. The wall takes no
// rolling torque.
template <class Law, class DampingOf>
DEMCAL_ALWAYS_INLINE inline void wall_side(const WallPair& wp, const SphereOverlap& g, double dt,
                                           RollingArm arm_mode, ContactHistory& history, DampingOf damping_of,
                                           ContactOutput& out) {
  ContactInput in;
  in.overlap = g.overlap;
  in.sqrt_rd = g.sqrt_rd;
  in.normal = g.normal;
  in.relative_velocity = wp.vel + wp.omega.cross(wp.arm) - wp.wall_velocity;
  in.omega_a = wp.omega;
  in.omega_b = wp.wall_omega;
  in.axis_a = wp.axis;
  in.axis_b = Vec3::Zero();
  in.arm_a = arm(wp.arm, in.axis_a, wp.spin, arm_mode);
  in.arm_b = 0;
  in.radius_eff = g.radius_eff;
  in.mass_eff = wp.mass_eff;
  in.sqrt_rd_mass = std::sqrt(g.sqrt_rd * in.mass_eff);
  in.dt = dt;
  in.coeffs = wp.coeffs;
  in.b_is_wall = true;
  Law::compute(in, history, out, damping_of);
}

// --- Lane form -------------------------------------------------------------------------------------

struct SphereContactBatch {
  static constexpr int kLanes = 8;
  int count = 0;      // lanes in use; the others hold earlier or zero inputs and are ignored
  int pair[kLanes];   // the caller's index of each contact
  int side[kLanes];   // and where the caller keeps what it adds to its bodies, if it keeps it apart
  int coeff[kLanes];  // into the coefficient table
  // Inputs: centre offset a - b and its square, the pair's radii and the bodies' masses, the bodies'
  // motion (velocity difference a - b, angular velocities, spin axes and rates). R* and the reduced mass
  // are formed in the lanes: two scalar divisions per contact were a sixth of the staging's time.
  alignas(64) double dx[kLanes], dy[kLanes], dz[kLanes], d2[kLanes];
  alignas(64) double radius_sum[kLanes], radius_a[kLanes], radius_b[kLanes], mass_a[kLanes], mass_b[kLanes];
  alignas(64) double dvx[kLanes], dvy[kLanes], dvz[kLanes];
  alignas(64) double wax[kLanes], way[kLanes], waz[kLanes], wbx[kLanes], wby[kLanes], wbz[kLanes];
  alignas(64) double axx[kLanes], axy[kLanes], axz[kLanes], bxx[kLanes], bxy[kLanes], bxz[kLanes];
  alignas(64) double spin_a[kLanes], spin_b[kLanes];
  // The contact history, read and written back.
  alignas(64) double shx[kLanes], shy[kLanes], shz[kLanes], rtx[kLanes], rty[kLanes], rtz[kLanes];
  alignas(64) double impact[kLanes];
  // Outputs: on body a the force, torque and rolling-resistance torque; on body b the torque and the
  // rolling-resistance torque (its force is minus a's).
  alignas(64) double fx[kLanes], fy[kLanes], fz[kLanes], tax[kLanes], tay[kLanes], taz[kLanes];
  alignas(64) double rax[kLanes], ray[kLanes], raz[kLanes];
  alignas(64) double tbx[kLanes], tby[kLanes], tbz[kLanes], rbx[kLanes], rby[kLanes], rbz[kLanes];
};

// Touching member pairs of clumps, with their geometry (and stiffness share) already found.
struct MemberContactBatch {
  static constexpr int kLanes = 8;
  int count = 0;
  int pair[kLanes];
  int side[kLanes];
  int coeff[kLanes];
  // Inputs: the overlap (unit normal from b to a, depth, R*, sqrt(R* depth)), member b's position and
  // radius, the reduced mass times the stiffness share, the bodies' centres and motion.
  alignas(64) double nx[kLanes], ny[kLanes], nz[kLanes], overlap[kLanes], radius_eff[kLanes], sqrt_rd[kLanes];
  alignas(64) double mbx[kLanes], mby[kLanes], mbz[kLanes], radius_b[kLanes], mass_eff[kLanes];
  alignas(64) double cax[kLanes], cay[kLanes], caz[kLanes], cbx[kLanes], cby[kLanes], cbz[kLanes];
  alignas(64) double vax[kLanes], vay[kLanes], vaz[kLanes], vbx[kLanes], vby[kLanes], vbz[kLanes];
  alignas(64) double wax[kLanes], way[kLanes], waz[kLanes], wbx[kLanes], wby[kLanes], wbz[kLanes];
  alignas(64) double axx[kLanes], axy[kLanes], axz[kLanes], bxx[kLanes], bxy[kLanes], bxz[kLanes];
  alignas(64) double spin_a[kLanes], spin_b[kLanes];
  alignas(64) double shx[kLanes], shy[kLanes], shz[kLanes], rtx[kLanes], rty[kLanes], rtz[kLanes];
  alignas(64) double impact[kLanes];
  // Outputs, as SphereContactBatch's.
  alignas(64) double fx[kLanes], fy[kLanes], fz[kLanes], tax[kLanes], tay[kLanes], taz[kLanes];
  alignas(64) double rax[kLanes], ray[kLanes], raz[kLanes];
  alignas(64) double tbx[kLanes], tby[kLanes], tbz[kLanes], rbx[kLanes], rby[kLanes], rbz[kLanes];
};

// Touching members of bodies (a) and walls (b), with the touch found: the lane form of the engine's wall
// contact, whose relative velocity is that of the member's contact point less the wall's there and
// whose wall takes no rolling torque. The body's torque of the force, arm x F, is left to the caller.
struct WallContactBatch {
  static constexpr int kLanes = 8;
  int count = 0;
  int coeff[kLanes];
  // Inputs: the overlap (unit normal from the wall to the member, depth, sqrt(R* depth), R* = the
  // member's radius), the body's mass times the contact's stiffness share, the arm from the body's centre
  // of mass to the contact point, the body's motion and the wall's at the contact point.
  alignas(64) double nx[kLanes], ny[kLanes], nz[kLanes], overlap[kLanes], sqrt_rd[kLanes], radius_eff[kLanes];
  alignas(64) double mass_eff[kLanes], rx[kLanes], ry[kLanes], rz[kLanes];
  alignas(64) double vax[kLanes], vay[kLanes], vaz[kLanes], vwx[kLanes], vwy[kLanes], vwz[kLanes];
  alignas(64) double wax[kLanes], way[kLanes], waz[kLanes], wbx[kLanes], wby[kLanes], wbz[kLanes];
  alignas(64) double axx[kLanes], axy[kLanes], axz[kLanes], spin_a[kLanes];
  alignas(64) double shx[kLanes], shy[kLanes], shz[kLanes], rtx[kLanes], rty[kLanes], rtz[kLanes];
  alignas(64) double impact[kLanes];
  // Outputs: on the body the force, the rolling-resistance torque and the rolling spring's moment
  // (elastic-plastic law only).
  alignas(64) double fx[kLanes], fy[kLanes], fz[kLanes], rax[kLanes], ray[kLanes], raz[kLanes];
  alignas(64) double erx[kLanes], ery[kLanes], erz[kLanes];
};

// All kLanes lanes of the batch; arm_across_spin is RollingArm::kAcrossSpin. Defined in
// sphere_contact.cpp for the rolling and cohesion laws of the engine, compiled for each vector width the
// machine may offer and chosen when the program loads.
template <class Rolling, class Cohesion>
void sphere_contact_lanes(SphereContactBatch& b, const PairCoefficients* coeffs, double dt,
                          bool arm_across_spin);

// The member pairs of the batch, the lane form of member_sides.
template <class Rolling, class Cohesion>
void member_contact_lanes(MemberContactBatch& b, const PairCoefficients* coeffs, double dt,
                          bool arm_across_spin);

// The wall contacts of the batch.
template <class Rolling, class Cohesion>
void wall_contact_lanes(WallContactBatch& b, const PairCoefficients* coeffs, double dt, bool arm_across_spin);

}  // namespace demcal::dem
