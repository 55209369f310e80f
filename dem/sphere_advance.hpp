#pragma once
// The time step of plain spheres (one centred member, isotropic inertia): the closing and opening half
// kicks merged into one, the rolling-resistance clamp, the drift, the first-order quaternion update,
// the spin the next contacts read, and the member position. advance_spheres does it for a run of
// bodies lane by lane, so that the compiler turns the square roots and divisions of several spheres
// into one vector instruction each; each lane does the same operations in the same order as
// advance_sphere on one body, and a test holds the two to the same bits.
#include "dem/displacement.hpp"
#include "dem/math.hpp"

namespace demcal::dem {

// The engine's per-body arrays (indexed by slot) and per-member positions that a sphere's step reads
// and writes.
struct SphereMotion {
  Vec3 *vel, *angmom, *pos, *omega, *omega_axis;
  Quat* quat;  // null: the orientations are not integrated (SystemSettings::sphere_orientation)
  double* omega_norm;
  const Vec3 *force, *torque, *rolling_torque, *inv_inertia;
  const double* mass;
  const int* first_member;
  Vec3* member_pos;
  const Vec3* member_pos_at_build;
};

// The share of a rolling-resistance impulse that changes the angular velocity w (not zero) by dw which
// the kick applies: all of it, unless it would reverse the spin within the step, then just enough to
// stop it along w.
DEMCAL_ALWAYS_INLINE inline double rolling_stop_scale(const Vec3& w, const Vec3& dw) {
  const double wn = w.norm();
  const double along = -dw.dot(w) / wn;  // reduction of |omega| along its direction
  return along > wn ? wn / along : 1.0;
}

// Sphere i by kick_h (the merged kicks) and h (the drift); returns its member's squared displacement
// since the last list build. The scalar form of advance_spheres, which the tests hold the lanes to.
double advance_sphere(const SphereMotion& m, int i, double kick_h, double h);

// Spheres [i0, i1), the same updates; returns their members' displacements. Their members lie in the
// spheres' order, as the engine stores them (body by body): sphere i's is first_member[i0] + (i - i0).
Displacements advance_spheres(const SphereMotion& m, int i0, int i1, double kick_h, double h);

}  // namespace demcal::dem
