#include "dem/member_placement.hpp"

namespace demcal::dem {

__attribute__((target_clones("avx512f", "avx2", "default"))) Displacements place_members(
    const Mat3& r, const Vec3& centre, int n, const Vec3* offset, Vec3* arm, Vec3* member_pos,
    const Vec3* at_build) {
  const double* off = offset->data();
  double* a = arm->data();
  double* p = member_pos->data();
  const double* at = at_build->data();
  const double r00 = r(0, 0), r01 = r(0, 1), r02 = r(0, 2);
  const double r10 = r(1, 0), r11 = r(1, 1), r12 = r(1, 2);
  const double r20 = r(2, 0), r21 = r(2, 1), r22 = r(2, 2);
  const double cx = centre.x(), cy = centre.y(), cz = centre.z();
  constexpr double kInf = std::numeric_limits<double>::infinity();
  double moved = 0, lx = kInf, ly = kInf, lz = kInf, hx = -kInf, hy = -kInf, hz = -kInf;
  // Eigen's 3x3 product with two-double packets: rows 0 and 1 as one packet summed column by column,
  // row 2 as a coefficient sum (first term plus the sum of the other two).
#pragma omp simd reduction(max : moved, hx, hy, hz) reduction(min : lx, ly, lz)
  for (int k = 0; k < n; ++k) {
    const int v = 3 * k;
    const double ox = off[v], oy = off[v + 1], oz = off[v + 2];
    const double ax = (r00 * ox + r01 * oy) + r02 * oz;
    const double ay = (r10 * ox + r11 * oy) + r12 * oz;
    const double az = r20 * ox + (r21 * oy + r22 * oz);
    a[v] = ax, a[v + 1] = ay, a[v + 2] = az;
    const double px = cx + ax, py = cy + ay, pz = cz + az;
    p[v] = px, p[v + 1] = py, p[v + 2] = pz;
    const double dx = px - at[v], dy = py - at[v + 1], dz = pz - at[v + 2];
    const double d2 = (dx * dx + dy * dy) + dz * dz;
    moved = moved < d2 ? d2 : moved;
    lx = lx < dx ? lx : dx, ly = ly < dy ? ly : dy, lz = lz < dz ? lz : dz;
    hx = hx > dx ? hx : dx, hy = hy > dy ? hy : dy, hz = hz > dz ? hz : dz;
  }
  Displacements out;
  out.max_sq = moved;
  out.lo[0] = lx, out.lo[1] = ly, out.lo[2] = lz, out.hi[0] = hx, out.hi[1] = hy, out.hi[2] = hz;
  return out;
}

}  // namespace demcal::dem
