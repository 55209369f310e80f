#include "dem/sphere_advance.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace demcal::dem {

namespace {

// Eigen's orders: a 3-vector dot product adds the first two terms, then the third; a 4-vector one adds
// x^2 + z^2 and y^2 + w^2 (two lanes of two), then the two.
inline double dot3(double ax, double ay, double az, double bx, double by, double bz) {
  return (ax * bx + ay * by) + az * bz;
}

}  // namespace

double advance_sphere(const SphereMotion& m, int i, double kick_h, double h) {
  const double inv_i = m.inv_inertia[i].x();
  m.vel[i] += m.force[i] * (kick_h / m.mass[i]);
  m.angmom[i] += m.torque[i] * kick_h;
  // Rolling resistance may stop a rotation but never reverse it within the step.
  const Vec3 tr = m.rolling_torque[i];
  if (tr.squaredNorm() != 0) {
    const Vec3 w = m.angmom[i] * inv_i;
    if (w.squaredNorm() != 0) m.angmom[i] += tr * (kick_h * rolling_stop_scale(w, tr * (kick_h * inv_i)));
  }
  m.pos[i] += m.vel[i] * h;
  // A sphere's orientation is only output, so it turns by the normalised first-order quaternion of
  // omega h (exact to second order in the angle) instead of an exact sin/cos rotation.
  if (m.quat != nullptr) {
    const Vec3 half = m.angmom[i] * (0.5 * h * inv_i);
    m.quat[i] = (Quat(1.0, half.x(), half.y(), half.z()) * m.quat[i]).normalized();
  }
  const Vec3 omega = m.angmom[i] * inv_i;
  m.omega[i] = omega;
  m.omega_norm[i] = omega.norm();
  m.omega_axis[i] = m.omega_norm[i] > 0 ? Vec3(omega / m.omega_norm[i]) : Vec3::Zero();
  const int k = m.first_member[i];
  m.member_pos[k] = m.pos[i];
  return (m.member_pos[k] - m.member_pos_at_build[k]).squaredNorm();
}

// Branches are selects, which pick one already rounded result, and every product and sum is written in
// the order Eigen evaluates advance_sphere's.
template <bool kOrientation>
DEMCAL_ALWAYS_INLINE inline Displacements advance_spheres_with(const SphereMotion& m, int i0, int i1,
                                                               double kick_h, double h) {
  double* vel = m.vel->data();
  double* angmom = m.angmom->data();
  double* pos = m.pos->data();
  double* quat = kOrientation ? m.quat->coeffs().data() : nullptr;  // x, y, z, w
  double* omega = m.omega->data();
  double* axis = m.omega_axis->data();
  const double* force = m.force->data();
  const double* torque = m.torque->data();
  const double* rolling = m.rolling_torque->data();
  const double* inv_inertia = m.inv_inertia->data();
#pragma omp simd
  for (int i = i0; i < i1; ++i) {
    const int v = 3 * i;
    const double inv_i = inv_inertia[v];
    const double c = kick_h / m.mass[i];
    const double vx = vel[v] + force[v] * c, vy = vel[v + 1] + force[v + 1] * c,
                 vz = vel[v + 2] + force[v + 2] * c;
    double lx = angmom[v] + torque[v] * kick_h, ly = angmom[v + 1] + torque[v + 1] * kick_h,
           lz = angmom[v + 2] + torque[v + 2] * kick_h;
    const double tx = rolling[v], ty = rolling[v + 1], tz = rolling[v + 2];
    const double wx = lx * inv_i, wy = ly * inv_i, wz = lz * inv_i;
    const double w2 = dot3(wx, wy, wz, wx, wy, wz);
    const double dwx = tx * (kick_h * inv_i), dwy = ty * (kick_h * inv_i), dwz = tz * (kick_h * inv_i);
    const double wn = std::sqrt(w2);
    const double along = -dot3(dwx, dwy, dwz, wx, wy, wz) / wn;
    const double share = kick_h * (along > wn ? wn / along : 1.0);
    const bool clamp = (dot3(tx, ty, tz, tx, ty, tz) != 0) & (w2 != 0);
    lx = clamp ? lx + tx * share : lx, ly = clamp ? ly + ty * share : ly, lz = clamp ? lz + tz * share : lz;
    vel[v] = vx, vel[v + 1] = vy, vel[v + 2] = vz;
    angmom[v] = lx, angmom[v + 1] = ly, angmom[v + 2] = lz;
    pos[v] = pos[v] + vx * h, pos[v + 1] = pos[v + 1] + vy * h, pos[v + 2] = pos[v + 2] + vz * h;
    if constexpr (kOrientation) {
      // (1, half) * q as Eigen's SSE2 quaternion product forms it, then normalised.
      const double hx = lx * (0.5 * h * inv_i), hy = ly * (0.5 * h * inv_i), hz = lz * (0.5 * h * inv_i);
      const int q = 4 * i;
      const double bx = quat[q], by = quat[q + 1], bz = quat[q + 2], bw = quat[q + 3];
      const double rx = (1.0 * bx + hy * bz) - (hz * by - hx * bw);
      const double ry = (1.0 * by + hy * bw) + (hz * bx - hx * bz);
      const double rz = (1.0 * bz - hy * bx) + (hz * bw + hx * by);
      const double rw = (1.0 * bw - hy * by) - (hz * bz + hx * bx);
      const double r2 = (rx * rx + rz * rz) + (ry * ry + rw * rw);
      const double rn = std::sqrt(r2);
      const bool unit = r2 > 0;
      quat[q] = unit ? rx / rn : rx, quat[q + 1] = unit ? ry / rn : ry;
      quat[q + 2] = unit ? rz / rn : rz, quat[q + 3] = unit ? rw / rn : rw;
    }
    const double ox = lx * inv_i, oy = ly * inv_i, oz = lz * inv_i;
    const double on = std::sqrt(dot3(ox, oy, oz, ox, oy, oz));
    omega[v] = ox, omega[v + 1] = oy, omega[v + 2] = oz;
    m.omega_norm[i] = on;
    const bool spinning = on > 0;
    axis[v] = spinning ? ox / on : 0.0, axis[v + 1] = spinning ? oy / on : 0.0,
    axis[v + 2] = spinning ? oz / on : 0.0;
  }
  // Sphere i's one member is i + shift (members body by body). The displacements' maxima and minima are
  // taken as partial ones per lane: they are exact, so the lanes combine to what one pass in order gives,
  // and the loop does not wait on one min or max after another (a pass that did was +2-3 % of a bed's
  // step).
  const int shift = m.first_member[i0] - i0;
  assert(m.first_member[i1 - 1] == i1 - 1 + shift);
  double* const member_pos = m.member_pos->data();
  const double* const at_build = m.member_pos_at_build->data();
  const Displacements none;
  double max_sq = none.max_sq, lo_x = none.lo[0], lo_y = none.lo[1], lo_z = none.lo[2], hi_x = none.hi[0],
         hi_y = none.hi[1], hi_z = none.hi[2];
#pragma omp simd reduction(max : max_sq, hi_x, hi_y, hi_z) reduction(min : lo_x, lo_y, lo_z)
  for (int i = i0; i < i1; ++i) {
    const int v = 3 * i, u = 3 * (i + shift);
    const double px = pos[v], py = pos[v + 1], pz = pos[v + 2];
    member_pos[u] = px, member_pos[u + 1] = py, member_pos[u + 2] = pz;
    const double dx = px - at_build[u], dy = py - at_build[u + 1], dz = pz - at_build[u + 2];
    max_sq = std::max(max_sq, dot3(dx, dy, dz, dx, dy, dz));
    lo_x = std::min(lo_x, dx), lo_y = std::min(lo_y, dy), lo_z = std::min(lo_z, dz);
    hi_x = std::max(hi_x, dx), hi_y = std::max(hi_y, dy), hi_z = std::max(hi_z, dz);
  }
  Displacements moved;
  moved.max_sq = max_sq;
  moved.lo[0] = lo_x, moved.lo[1] = lo_y, moved.lo[2] = lo_z;
  moved.hi[0] = hi_x, moved.hi[1] = hi_y, moved.hi[2] = hi_z;
  return moved;
}

__attribute__((target_clones("avx512f", "avx2", "default"))) Displacements advance_spheres(
    const SphereMotion& m, int i0, int i1, double kick_h, double h) {
  return m.quat != nullptr ? advance_spheres_with<true>(m, i0, i1, kick_h, h)
                           : advance_spheres_with<false>(m, i0, i1, kick_h, h);
}

}  // namespace demcal::dem
