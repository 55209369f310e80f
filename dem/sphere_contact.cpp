#include "dem/sphere_contact.hpp"

#include <type_traits>

namespace demcal::dem {

namespace lanes {

// A 3-vector of one lane: plain doubles, which the compiler keeps in registers and vectorises across
// lanes (Eigen's vectors inside the lane loop would not be).
struct V3 {
  double x, y, z;
};
DEMCAL_ALWAYS_INLINE inline V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
DEMCAL_ALWAYS_INLINE inline V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
DEMCAL_ALWAYS_INLINE inline V3 operator-(V3 a) { return {-a.x, -a.y, -a.z}; }
DEMCAL_ALWAYS_INLINE inline V3 operator*(double s, V3 a) { return {s * a.x, s * a.y, s * a.z}; }
DEMCAL_ALWAYS_INLINE inline V3 operator*(V3 a, double s) { return {a.x * s, a.y * s, a.z * s}; }
// Eigen's order for a 3-vector dot product: the first two terms, then the third.
DEMCAL_ALWAYS_INLINE inline double dot(V3 a, V3 b) { return (a.x * b.x + a.y * b.y) + a.z * b.z; }
DEMCAL_ALWAYS_INLINE inline V3 cross(V3 a, V3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
DEMCAL_ALWAYS_INLINE inline V3 select(bool c, V3 a, V3 b) {
  return {c ? a.x : b.x, c ? a.y : b.y, c ? a.z : b.z};
}
// std::max(0.0, x) and std::max(x, 0.0), whose operand order decides what a NaN gives.
DEMCAL_ALWAYS_INLINE inline double max0_first(double x) { return 0.0 < x ? x : 0.0; }
DEMCAL_ALWAYS_INLINE inline double max0_second(double x) { return x < 0.0 ? 0.0 : x; }

// What the law needs of one contact (ContactInput), its history and what it gives (ContactOutput).
struct LawInput {
  V3 normal;
  double overlap, radius_eff, sqrt_rd, sqrt_rd_mass;
  V3 relative_velocity;
  double arm_a, arm_b;
  V3 axis_a, axis_b, omega_a, omega_b;
};
struct LawHistory {
  V3 shear, rolling_torque;
  double impact_speed;
};
struct LawOutput {
  V3 force_on_a, rolling_torque_a, rolling_torque_b, elastic_rolling_torque_a;
};

// ContactLaw<HertzNormal, MindlinHistoryTangential, Rolling, Cohesion>::compute with a constant
// restitution, between two bodies (no wall), operation for operation.
template <class Rolling, class Cohesion>
DEMCAL_ALWAYS_INLINE inline LawOutput law(const PairCoefficients& c, const LawInput& in, LawHistory& h,
                                          double dt) {
  constexpr bool kConstantTorque = std::is_same_v<Rolling, ConstantDirectionalTorqueRolling>;
  constexpr bool kElasticPlastic = std::is_same_v<Rolling, ElasticPlasticRolling>;
  static_assert(kConstantTorque || kElasticPlastic || std::is_same_v<Rolling, NoRolling>);
  constexpr bool kCohesion = std::is_same_v<Cohesion, LinearCohesion>;
  static_assert(kCohesion || std::is_same_v<Cohesion, NoCohesion>);
  const V3 n = in.normal;
  LawOutput out{};
  // HertzNormal.
  const double vn = dot(in.relative_velocity, n);
  const double elastic_n = (4.0 / 3.0) * c.youngs_eff * in.sqrt_rd * in.overlap;
  h.impact_speed = h.impact_speed < 0 ? max0_first(-vn) : h.impact_speed;
  const double gamma_n = c.normal_damping_factor * c.damping_beta * in.sqrt_rd_mass;
  const double repulsive = max0_first(elastic_n - gamma_n * vn);
  double fn_total;
  if constexpr (kCohesion)
    fn_total = repulsive - c.cohesion_energy_density * kPi * in.radius_eff * in.overlap;
  else
    fn_total = repulsive - 0.0;
  const V3 vt = in.relative_velocity - vn * n;
  // MindlinHistoryTangential; selects rather than branches (the loop vectorises).
  const double kt = 8.0 * c.shear_eff * in.sqrt_rd;
  V3 s = h.shear;
  const double len0_sq = dot(s, s);
  s = s - n * dot(n, s);
  const double len1_sq = dot(s, s);
  s = select(len1_sq > 0, s * std::sqrt(len0_sq / len1_sq), s);
  s = s + vt * dt;
  const double gamma_t = c.tangential_damping_factor * in.sqrt_rd_mass;
  const V3 elastic = -kt * s;
  const double cap = c.static_friction * max0_second(repulsive);
  const double e2 = dot(elastic, elastic);
  const bool sliding = e2 > cap * cap;  // then no damping
  const double ratio = cap / std::sqrt(e2);
  h.shear = select(sliding, s * ratio, s);
  const V3 ft = select(sliding, elastic * ratio, elastic - gamma_t * vt);
  out.force_on_a = fn_total * n + ft;
  // Rolling resistance.
  if constexpr (kConstantTorque) {
    const double mr = c.rolling_friction * repulsive;
    out.rolling_torque_a = -(mr * in.arm_a) * in.axis_a;
    out.rolling_torque_b = -(mr * in.arm_b) * in.axis_b;
  }
  if constexpr (kElasticPlastic) {
    const double kr = kt * in.radius_eff * in.radius_eff;
    V3 dtheta = (in.omega_a - in.omega_b) * dt;
    dtheta = dtheta - n * dot(n, dtheta);
    V3 m = h.rolling_torque;
    m = m - n * dot(n, m);
    m = m - kr * dtheta;
    const double rcap = c.rolling_friction * max0_second(repulsive) * in.radius_eff;
    const double len = std::sqrt(dot(m, m));
    m = select(len > rcap && len > 0, m * (rcap / len), m);
    h.rolling_torque = m;
    out.elastic_rolling_torque_a = m;
  }
  return out;
}

// The rolling lever arm of a body whose contact offset is r (the engine's arm()).
DEMCAL_ALWAYS_INLINE inline double arm(V3 r, V3 axis, double spin, bool arm_across_spin) {
  const V3 across = r - axis * dot(axis, r);
  // Bitwise or: a short-circuit would be a branch, which keeps the loop from vectorising.
  return (!arm_across_spin | (spin == 0)) ? std::sqrt(dot(r, r)) : std::sqrt(dot(across, across));
}

// The elastic-plastic rolling spring's moment turns a one way and b the other; the other laws have none
// (and adding their zero would turn a -0 into +0).
template <class Rolling>
DEMCAL_ALWAYS_INLINE inline void add_spring_moment(V3& torque_a, V3& torque_b, const LawOutput& out) {
  if constexpr (std::is_same_v<Rolling, ElasticPlasticRolling>) {
    torque_a = torque_a + out.elastic_rolling_torque_a;
    torque_b = torque_b - out.elastic_rolling_torque_a;
  }
}

// Lane l's angular velocities and spin axes, which both batch kinds hold alike.
template <class Batch>
DEMCAL_ALWAYS_INLINE inline void load_spins(const Batch& b, int l, LawInput& in) {
  in.omega_a = {b.wax[l], b.way[l], b.waz[l]};
  in.omega_b = {b.wbx[l], b.wby[l], b.wbz[l]};
  in.axis_a = {b.axx[l], b.axy[l], b.axz[l]};
  in.axis_b = {b.bxx[l], b.bxy[l], b.bxz[l]};
}

// Only the elastic-plastic rolling law keeps a rolling spring moment in the history.
template <class Rolling>
constexpr bool kRollingSpring = std::is_same_v<Rolling, ElasticPlasticRolling>;

template <class Rolling, class Batch>
DEMCAL_ALWAYS_INLINE inline LawHistory history(const Batch& b, int l) {
  if constexpr (kRollingSpring<Rolling>)
    return {{b.shx[l], b.shy[l], b.shz[l]}, {b.rtx[l], b.rty[l], b.rtz[l]}, b.impact[l]};
  else
    return {{b.shx[l], b.shy[l], b.shz[l]}, {0.0, 0.0, 0.0}, b.impact[l]};
}
// The history back into lane l, which every batch kind holds alike.
template <class Rolling, class Batch>
DEMCAL_ALWAYS_INLINE inline void write_history(Batch& b, int l, const LawHistory& h) {
  b.shx[l] = h.shear.x, b.shy[l] = h.shear.y, b.shz[l] = h.shear.z;
  if constexpr (kRollingSpring<Rolling>)
    b.rtx[l] = h.rolling_torque.x, b.rty[l] = h.rolling_torque.y, b.rtz[l] = h.rolling_torque.z;
  b.impact[l] = h.impact_speed;
}
template <class Rolling, class Batch>
DEMCAL_ALWAYS_INLINE inline void write(Batch& b, int l, const LawHistory& h, V3 force, V3 torque_a,
                                       V3 torque_b, const LawOutput& out) {
  write_history<Rolling>(b, l, h);
  b.fx[l] = force.x, b.fy[l] = force.y, b.fz[l] = force.z;
  b.tax[l] = torque_a.x, b.tay[l] = torque_a.y, b.taz[l] = torque_a.z;
  b.tbx[l] = torque_b.x, b.tby[l] = torque_b.y, b.tbz[l] = torque_b.z;
  b.rax[l] = out.rolling_torque_a.x, b.ray[l] = out.rolling_torque_a.y, b.raz[l] = out.rolling_torque_a.z;
  b.rbx[l] = out.rolling_torque_b.x, b.rby[l] = out.rolling_torque_b.y, b.rbz[l] = out.rolling_torque_b.z;
}

}  // namespace lanes

template <class Rolling, class Cohesion>
__attribute__((target_clones("avx512f", "avx2", "default"))) void sphere_contact_lanes(
    SphereContactBatch& b, const PairCoefficients* coeffs, double dt, bool arm_across_spin) {
  using namespace lanes;
// The loop vectoriser rather than omp simd, which would keep the lane's small structs in per-lane
// arrays and give up on them.
#pragma GCC ivdep
  for (int l = 0; l < SphereContactBatch::kLanes; ++l) {
    // Geometry (overlap_geometry).
    const double dist = std::sqrt(b.d2[l]);
    const double overlap = b.radius_sum[l] - dist;
    const bool apart = dist > 0;  // coincident centres push along z
    const V3 n{apart ? b.dx[l] / dist : 0.0, apart ? b.dy[l] / dist : 0.0, apart ? b.dz[l] / dist : 1.0};
    LawInput in;
    in.normal = n;
    in.overlap = overlap;
    in.radius_eff = b.radius_a[l] * b.radius_b[l] / b.radius_sum[l];  // System::radius_eff
    in.sqrt_rd = std::sqrt(in.radius_eff * overlap);
    // Lever arms along the normal and the relative velocity of the contact point (sphere_sides).
    const double ra_contact = b.radius_sum[l] - b.radius_b[l] - 0.5 * overlap;
    const double rb_contact = b.radius_b[l] - 0.5 * overlap;
    load_spins(b, l, in);
    in.relative_velocity =
        V3{b.dvx[l], b.dvy[l], b.dvz[l]} - cross(ra_contact * in.omega_a + rb_contact * in.omega_b, n);
    const double ca = dot(in.axis_a, n), cb = dot(in.axis_b, n);
    const double across_a = ra_contact * std::sqrt(max0_first(1.0 - ca * ca));
    const double across_b = rb_contact * std::sqrt(max0_first(1.0 - cb * cb));
    in.arm_a = (!arm_across_spin | (b.spin_a[l] == 0)) ? ra_contact : across_a;
    in.arm_b = (!arm_across_spin | (b.spin_b[l] == 0)) ? rb_contact : across_b;
    const double mass_eff = b.mass_a[l] * b.mass_b[l] / (b.mass_a[l] + b.mass_b[l]);  // System::mass_eff
    in.sqrt_rd_mass = std::sqrt(in.sqrt_rd * mass_eff);
    LawHistory h = history<Rolling>(b, l);
    const LawOutput out = law<Rolling, Cohesion>(coeffs[b.coeff[l]], in, h, dt);
    // Torques of the tangential force: -ra' n x F on a and -rb' n x F on b.
    const V3 turn = cross(n, out.force_on_a);
    V3 torque_a = -ra_contact * turn, torque_b = -rb_contact * turn;
    add_spring_moment<Rolling>(torque_a, torque_b, out);
    write<Rolling>(b, l, h, out.force_on_a, torque_a, torque_b, out);
  }
}

template <class Rolling, class Cohesion>
__attribute__((target_clones("avx512f", "avx2", "default"))) void member_contact_lanes(
    MemberContactBatch& b, const PairCoefficients* coeffs, double dt, bool arm_across_spin) {
  using namespace lanes;
// The loop vectoriser rather than omp simd, which would keep the lane's small structs in per-lane
// arrays and give up on them.
#pragma GCC ivdep
  for (int l = 0; l < MemberContactBatch::kLanes; ++l) {
    LawInput in;
    const V3 n{b.nx[l], b.ny[l], b.nz[l]};
    in.normal = n;
    in.overlap = b.overlap[l];
    in.radius_eff = b.radius_eff[l];
    in.sqrt_rd = b.sqrt_rd[l];
    // Lever arms from each body's centre of mass to the contact point, halfway through the overlap
    // (member_sides).
    const double rb_contact = b.radius_b[l] - 0.5 * in.overlap;
    const V3 point = V3{b.mbx[l], b.mby[l], b.mbz[l]} + n * rb_contact;
    const V3 arm_a = point - V3{b.cax[l], b.cay[l], b.caz[l]};
    const V3 arm_b = point - V3{b.cbx[l], b.cby[l], b.cbz[l]};
    load_spins(b, l, in);
    in.relative_velocity = (V3{b.vax[l], b.vay[l], b.vaz[l]} + cross(in.omega_a, arm_a)) -
                           (V3{b.vbx[l], b.vby[l], b.vbz[l]} + cross(in.omega_b, arm_b));
    in.arm_a = arm(arm_a, in.axis_a, b.spin_a[l], arm_across_spin);
    in.arm_b = arm(arm_b, in.axis_b, b.spin_b[l], arm_across_spin);
    in.sqrt_rd_mass = std::sqrt(in.sqrt_rd * b.mass_eff[l]);
    LawHistory h = history<Rolling>(b, l);
    const LawOutput out = law<Rolling, Cohesion>(coeffs[b.coeff[l]], in, h, dt);
    V3 torque_a = cross(arm_a, out.force_on_a), torque_b = cross(arm_b, -out.force_on_a);
    add_spring_moment<Rolling>(torque_a, torque_b, out);
    write<Rolling>(b, l, h, out.force_on_a, torque_a, torque_b, out);
  }
}

template <class Rolling, class Cohesion>
__attribute__((target_clones("avx512f", "avx2", "default"))) void wall_contact_lanes(
    WallContactBatch& b, const PairCoefficients* coeffs, double dt, bool arm_across_spin) {
  using namespace lanes;
#pragma GCC ivdep
  for (int l = 0; l < WallContactBatch::kLanes; ++l) {
    LawInput in;
    in.normal = {b.nx[l], b.ny[l], b.nz[l]};
    in.overlap = b.overlap[l];
    in.radius_eff = b.radius_eff[l];
    in.sqrt_rd = b.sqrt_rd[l];
    const V3 r{b.rx[l], b.ry[l], b.rz[l]};
    in.omega_a = {b.wax[l], b.way[l], b.waz[l]};
    in.omega_b = {b.wbx[l], b.wby[l], b.wbz[l]};
    in.axis_a = {b.axx[l], b.axy[l], b.axz[l]};
    in.axis_b = {0.0, 0.0, 0.0};
    in.relative_velocity =
        (V3{b.vax[l], b.vay[l], b.vaz[l]} + cross(in.omega_a, r)) - V3{b.vwx[l], b.vwy[l], b.vwz[l]};
    in.arm_a = arm(r, in.axis_a, b.spin_a[l], arm_across_spin);
    in.arm_b = 0.0;
    in.sqrt_rd_mass = std::sqrt(in.sqrt_rd * b.mass_eff[l]);
    LawHistory h = history<Rolling>(b, l);
    const LawOutput out = law<Rolling, Cohesion>(coeffs[b.coeff[l]], in, h, dt);
    write_history<Rolling>(b, l, h);
    if constexpr (kRollingSpring<Rolling>)
      b.erx[l] = out.elastic_rolling_torque_a.x, b.ery[l] = out.elastic_rolling_torque_a.y,
      b.erz[l] = out.elastic_rolling_torque_a.z;
    b.fx[l] = out.force_on_a.x, b.fy[l] = out.force_on_a.y, b.fz[l] = out.force_on_a.z;
    b.rax[l] = out.rolling_torque_a.x, b.ray[l] = out.rolling_torque_a.y, b.raz[l] = out.rolling_torque_a.z;
  }
}

#define DEMCAL_CONTACT_LANES(R, C)                                                                      \
  template void sphere_contact_lanes<R, C>(SphereContactBatch&, const PairCoefficients*, double, bool); \
  template void member_contact_lanes<R, C>(MemberContactBatch&, const PairCoefficients*, double, bool); \
  template void wall_contact_lanes<R, C>(WallContactBatch&, const PairCoefficients*, double, bool);
DEMCAL_CONTACT_LANES(NoRolling, NoCohesion)
DEMCAL_CONTACT_LANES(NoRolling, LinearCohesion)
DEMCAL_CONTACT_LANES(ConstantDirectionalTorqueRolling, NoCohesion)
DEMCAL_CONTACT_LANES(ConstantDirectionalTorqueRolling, LinearCohesion)
DEMCAL_CONTACT_LANES(ElasticPlasticRolling, NoCohesion)
DEMCAL_CONTACT_LANES(ElasticPlasticRolling, LinearCohesion)
#undef DEMCAL_CONTACT_LANES

}  // namespace demcal::dem
