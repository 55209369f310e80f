#include "dem/sphere_contact.hpp"

#include <type_traits>

namespace demcal::dem {

namespace lanes {
// Eigen's order for a 3-vector dot product: the first two terms, then the third.
DEMCAL_ALWAYS_INLINE inline double dot(double ax, double ay, double az, double bx, double by, double bz) {
  return (ax * bx + ay * by) + az * bz;
}
// std::max(0.0, x) and std::max(x, 0.0), whose operand order decides what a NaN gives.
DEMCAL_ALWAYS_INLINE inline double max0_first(double x) { return 0.0 < x ? x : 0.0; }
DEMCAL_ALWAYS_INLINE inline double max0_second(double x) { return x < 0.0 ? 0.0 : x; }
}  // namespace lanes

template <class Rolling, class Cohesion>
__attribute__((target_clones("avx512f", "avx2", "default"))) void sphere_contact_lanes(
    SphereContactBatch& b, const PairCoefficients* coeffs, double dt, bool arm_across_spin) {
  using lanes::dot;
  using lanes::max0_first;
  using lanes::max0_second;
  constexpr bool kConstantTorque = std::is_same_v<Rolling, ConstantDirectionalTorqueRolling>;
  constexpr bool kElasticPlastic = std::is_same_v<Rolling, ElasticPlasticRolling>;
  static_assert(kConstantTorque || kElasticPlastic || std::is_same_v<Rolling, NoRolling>);
  constexpr bool kCohesion = std::is_same_v<Cohesion, LinearCohesion>;
  static_assert(kCohesion || std::is_same_v<Cohesion, NoCohesion>);
#pragma omp simd
  for (int l = 0; l < SphereContactBatch::kLanes; ++l) {
    const PairCoefficients& c = coeffs[b.coeff[l]];
    // Geometry (the pair loop's overlap_geometry).
    const double dist = std::sqrt(b.d2[l]);
    const double overlap = b.radius_sum[l] - dist;
    const bool apart = dist > 0;  // coincident centres push along z
    const double nx = apart ? b.dx[l] / dist : 0.0, ny = apart ? b.dy[l] / dist : 0.0,
                 nz = apart ? b.dz[l] / dist : 1.0;
    const double reff = b.radius_eff[l];
    const double sqrt_rd = std::sqrt(reff * overlap);
    // Lever arms along the normal and the relative velocity of the contact point (sphere_sides).
    const double ra_contact = b.radius_sum[l] - b.radius_b[l] - 0.5 * overlap;
    const double rb_contact = b.radius_b[l] - 0.5 * overlap;
    const double wx = ra_contact * b.wax[l] + rb_contact * b.wbx[l];
    const double wy = ra_contact * b.way[l] + rb_contact * b.wby[l];
    const double wz = ra_contact * b.waz[l] + rb_contact * b.wbz[l];
    const double rvx = b.dvx[l] - (wy * nz - wz * ny);
    const double rvy = b.dvy[l] - (wz * nx - wx * nz);
    const double rvz = b.dvz[l] - (wx * ny - wy * nx);
    const double ca = dot(b.axx[l], b.axy[l], b.axz[l], nx, ny, nz);
    const double cb = dot(b.bxx[l], b.bxy[l], b.bxz[l], nx, ny, nz);
    const double across_a = ra_contact * std::sqrt(max0_first(1.0 - ca * ca));
    const double across_b = rb_contact * std::sqrt(max0_first(1.0 - cb * cb));
    // Bitwise or: a short-circuit would be a branch, which keeps the loop from vectorising.
    const double arm_a = (!arm_across_spin | (b.spin_a[l] == 0)) ? ra_contact : across_a;
    const double arm_b = (!arm_across_spin | (b.spin_b[l] == 0)) ? rb_contact : across_b;
    const double sqrt_rd_mass = std::sqrt(sqrt_rd * b.mass_eff[l]);
    // HertzNormal with a constant restitution.
    const double vn = dot(rvx, rvy, rvz, nx, ny, nz);
    const double elastic_n = (4.0 / 3.0) * c.youngs_eff * sqrt_rd * overlap;
    b.impact[l] = b.impact[l] < 0 ? max0_first(-vn) : b.impact[l];
    const double gamma_n = c.normal_damping_factor * c.damping_beta * sqrt_rd_mass;
    const double repulsive = max0_first(elastic_n - gamma_n * vn);
    double fn_total = repulsive;
    if constexpr (kCohesion)
      fn_total = repulsive - c.cohesion_energy_density * kPi * reff * overlap;
    else
      fn_total = repulsive - 0.0;
    const double vtx = rvx - vn * nx, vty = rvy - vn * ny, vtz = rvz - vn * nz;
    // MindlinHistoryTangential.
    const double kt = 8.0 * c.shear_eff * sqrt_rd;
    double sx = b.shx[l], sy = b.shy[l], sz = b.shz[l];
    const double len0_sq = dot(sx, sy, sz, sx, sy, sz);
    const double ns = dot(nx, ny, nz, sx, sy, sz);
    sx = sx - nx * ns, sy = sy - ny * ns, sz = sz - nz * ns;
    const double len1_sq = dot(sx, sy, sz, sx, sy, sz);
    const double keep = std::sqrt(len0_sq / len1_sq);
    sx = len1_sq > 0 ? sx * keep : sx, sy = len1_sq > 0 ? sy * keep : sy, sz = len1_sq > 0 ? sz * keep : sz;
    sx = sx + vtx * dt, sy = sy + vty * dt, sz = sz + vtz * dt;
    const double gamma_t = c.tangential_damping_factor * sqrt_rd_mass;
    const double ex = -kt * sx, ey = -kt * sy, ez = -kt * sz;
    const double cap = c.static_friction * max0_second(repulsive);
    const double e2 = dot(ex, ey, ez, ex, ey, ez);
    const bool sliding = e2 > cap * cap;  // then no damping
    const double ratio = cap / std::sqrt(e2);
    b.shx[l] = sliding ? sx * ratio : sx, b.shy[l] = sliding ? sy * ratio : sy;
    b.shz[l] = sliding ? sz * ratio : sz;
    const double ftx = sliding ? ex * ratio : ex - gamma_t * vtx;
    const double fty = sliding ? ey * ratio : ey - gamma_t * vty;
    const double ftz = sliding ? ez * ratio : ez - gamma_t * vtz;
    const double fx = fn_total * nx + ftx, fy = fn_total * ny + fty, fz = fn_total * nz + ftz;
    b.fx[l] = fx, b.fy[l] = fy, b.fz[l] = fz;
    // Torques of the tangential force: -ra' n x F on a and -rb' n x F on b.
    const double turn_x = ny * fz - nz * fy, turn_y = nz * fx - nx * fz, turn_z = nx * fy - ny * fx;
    double tax = -ra_contact * turn_x, tay = -ra_contact * turn_y, taz = -ra_contact * turn_z;
    double tbx = -rb_contact * turn_x, tby = -rb_contact * turn_y, tbz = -rb_contact * turn_z;
    // Rolling resistance.
    if constexpr (kConstantTorque) {
      const double mr = c.rolling_friction * repulsive;
      const double ma = -(mr * arm_a), mb = -(mr * arm_b);
      b.rax[l] = ma * b.axx[l], b.ray[l] = ma * b.axy[l], b.raz[l] = ma * b.axz[l];
      b.rbx[l] = mb * b.bxx[l], b.rby[l] = mb * b.bxy[l], b.rbz[l] = mb * b.bxz[l];
    } else {
      b.rax[l] = 0.0, b.ray[l] = 0.0, b.raz[l] = 0.0;
      b.rbx[l] = 0.0, b.rby[l] = 0.0, b.rbz[l] = 0.0;
    }
    if constexpr (kElasticPlastic) {
      const double kr = kt * reff * reff;
      double thx = (b.wax[l] - b.wbx[l]) * dt, thy = (b.way[l] - b.wby[l]) * dt,
             thz = (b.waz[l] - b.wbz[l]) * dt;
      const double nth = dot(nx, ny, nz, thx, thy, thz);
      thx = thx - nx * nth, thy = thy - ny * nth, thz = thz - nz * nth;
      double mx = b.rtx[l], my = b.rty[l], mz = b.rtz[l];
      const double nm = dot(nx, ny, nz, mx, my, mz);
      mx = mx - nx * nm, my = my - ny * nm, mz = mz - nz * nm;
      mx = mx - kr * thx, my = my - kr * thy, mz = mz - kr * thz;
      const double rcap = c.rolling_friction * max0_second(repulsive) * reff;
      const double m = std::sqrt(dot(mx, my, mz, mx, my, mz));
      const bool capped = m > rcap && m > 0;
      const double scale = rcap / m;
      mx = capped ? mx * scale : mx, my = capped ? my * scale : my, mz = capped ? mz * scale : mz;
      b.rtx[l] = mx, b.rty[l] = my, b.rtz[l] = mz;
      tax = tax + mx, tay = tay + my, taz = taz + mz;
      tbx = tbx - mx, tby = tby - my, tbz = tbz - mz;
    }
    b.tax[l] = tax, b.tay[l] = tay, b.taz[l] = taz;
    b.tbx[l] = tbx, b.tby[l] = tby, b.tbz[l] = tbz;
  }
}

template void sphere_contact_lanes<NoRolling, NoCohesion>(SphereContactBatch&, const PairCoefficients*,
                                                          double, bool);
template void sphere_contact_lanes<NoRolling, LinearCohesion>(SphereContactBatch&, const PairCoefficients*,
                                                              double, bool);
template void sphere_contact_lanes<ConstantDirectionalTorqueRolling, NoCohesion>(SphereContactBatch&,
                                                                                 const PairCoefficients*,
                                                                                 double, bool);
template void sphere_contact_lanes<ConstantDirectionalTorqueRolling, LinearCohesion>(SphereContactBatch&,
                                                                                     const PairCoefficients*,
                                                                                     double, bool);
template void sphere_contact_lanes<ElasticPlasticRolling, NoCohesion>(SphereContactBatch&,
                                                                      const PairCoefficients*, double, bool);
template void sphere_contact_lanes<ElasticPlasticRolling, LinearCohesion>(SphereContactBatch&,
                                                                          const PairCoefficients*, double,
                                                                          bool);

}  // namespace demcal::dem
