#include "dem/system.hpp"

#include <omp.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>

#include "dem/member_placement.hpp"
#include "dem/parallel.hpp"
#include "dem/search_runs.hpp"
#include "dem/sphere_contact.hpp"
#include "dem/timestep.hpp"

namespace demcal::dem {

namespace {

std::string fmt_vec(const Vec3& v) {
  std::ostringstream s;
  s.precision(6);
  s << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return s.str();
}

// Two principal moments equal to within rounding.
bool moments_equal(double a, double b) { return std::abs(a - b) <= 1e-12 * std::max(a, b); }

bool isotropic(const Vec3& inertia) {
  return moments_equal(inertia.x(), inertia.y()) && moments_equal(inertia.x(), inertia.z());
}

// The principal axis k whose two companions have equal moments (a symmetric top), or -1. An isotropic
// body counts as none: its rotation needs no splitting at all.
int symmetry_axis(const Vec3& inertia) {
  const bool xy = moments_equal(inertia.x(), inertia.y()), yz = moments_equal(inertia.y(), inertia.z()),
             xz = moments_equal(inertia.x(), inertia.z());
  if (xy && yz) return -1;
  if (xy) return 2;
  if (yz) return 0;
  if (xz) return 1;
  return -1;
}

// Free rigid rotation over h by the symmetric splitting of Dullweber, Leimkuhler and McLachlan:
// rotations about the principal axes in the order 1, 2, 3, 2, 1. Each sub-rotation by phi = L_k/I_k tau
// uses the Cayley quaternion (1, phi/2 e_k)/|.|, a rotation by 2 atan(phi/2) = phi (1 - phi^2/12 ...):
// still an exact rotation (so |q| = 1 and time reversibility hold), one square root instead of a sine
// and a cosine, and for the angles of a DEM step (phi ~ 1e-3) within 1e-7 of phi.
void free_rotation(Quat& q, const Vec3& angmom_world, const Vec3& inv_inertia, double h) {
  Vec3 lb = q.conjugate() * angmom_world;
  auto sub = [&](int k, double tau) {
    const double half = 0.5 * lb[k] * inv_inertia[k] * tau;
    const double c = 1.0 / std::sqrt(1.0 + half * half);  // cos of half the angle
    const double sn = half * c;                           // sin of half the angle
    // lb in the rotated frame: a plane rotation by minus the full angle about axis k.
    const double cos_full = c * c - sn * sn, sin_full = 2.0 * c * sn;
    const int i = (k + 1) % 3, j = (k + 2) % 3;
    const double li = lb[i], lj = lb[j];
    lb[i] = cos_full * li + sin_full * lj;
    lb[j] = -sin_full * li + cos_full * lj;
    Quat r(c, 0, 0, 0);
    r.vec()[k] = sn;
    q = q * r;
  };
  sub(0, 0.5 * h);
  sub(1, 0.5 * h);
  sub(2, h);
  sub(1, 0.5 * h);
  sub(0, 0.5 * h);
  q.normalize();
}

// The unit quaternion of a rotation by `angle` about the unit vector `axis`. For the small angles of a
// DEM step the half-angle sine and cosine come from their Taylor series (to within rounding below
// 0.05 rad, where the next terms are under 1e-17), which is cheaper than std::sin and std::cos.
Quat rotation_quaternion(double angle, const Vec3& axis) {
  const double t = 0.5 * angle;
  double c, sn;
  if (std::abs(t) < 0.05) {
    const double t2 = t * t;
    c = 1.0 - t2 * (0.5 - t2 * (1.0 / 24.0 - t2 * (1.0 / 720.0)));
    sn = t * (1.0 - t2 * (1.0 / 6.0 - t2 * (1.0 / 120.0 - t2 * (1.0 / 5040.0))));
  } else {
    c = std::cos(t);
    sn = std::sin(t);
  }
  return Quat(c, sn * axis.x(), sn * axis.y(), sn * axis.z());
}

// Exact free rotation over h of a symmetric top (principal moments I1 = I2 about the two axes other
// than k, I3 about k): the body precesses about its constant angular momentum L at |L| / I1 and spins
// about its own axis k at (1/I3 - 1/I1) L.e_k, and the two motions compose as
// q(h) = exp(precession) q exp(spin), the first a world rotation, the second a body one. A stem piece
// is such a top; this takes two small rotations instead of the five of the general splitting.
void symmetric_top_rotation(Quat& q, const Vec3& angmom_world, const Vec3& inv_inertia, int k,
                            const Vec3& axis_world, double h) {
  const double l = angmom_world.norm();
  if (l == 0) return;
  const double inv_1 = inv_inertia[(k + 1) % 3], inv_3 = inv_inertia[k];
  const Quat precession = rotation_quaternion(l * inv_1 * h, angmom_world / l);
  const Quat spin = rotation_quaternion((inv_3 - inv_1) * axis_world.dot(angmom_world) * h, Vec3::Unit(k));
  q = precession * q * spin;
  q.normalize();
}

// v[k] = old v[from[k]]. A vector not of from's size is left alone: per-body arrays not sized yet
// (kinematics before the first step), per-pair arrays a law does not keep (pair rolling moments).
template <class V>
void permute(V& v, const std::vector<int>& from) {
  if (v.size() != from.size()) return;
  const V old = v;
  for (size_t k = 0; k < from.size(); ++k) v[k] = old[from[k]];
}

// I^-1 v in the world frame for a body with rotation matrix r and inverse principal inertia `inv_inertia`.
DEMCAL_ALWAYS_INLINE inline Vec3 world_inverse_inertia_times(const Mat3& r, const Vec3& inv_inertia,
                                                             const Vec3& v) {
  return r * (r.transpose() * v).cwiseProduct(inv_inertia);
}

// A spinning thread's hint to the core that it waits (x86's pause): the loop then neither crowds a
// sibling hardware thread nor ends in a pipeline flush.
inline void spin_pause() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}

}  // namespace

// The contact loops, instantiated per contact-law composition.
struct System::Impl {
  using PairGeometry = System::PairGeometry;
  using PairSide = System::PairSide;
  using BodySums = System::BodySums;
  using PassPhases = System::PassPhases;
  using Kernel = Displacements (*)(System&, double);
  Kernel force_kernel = nullptr;
  // The evaluation whose cross groups of block k are done, one cache line per block: the thread of
  // block k sets it once it has computed them, and a thread whose block holds body a of one of them
  // waits for it before it adds that group's side (see forces).
  struct alignas(64) CrossDone {
    std::atomic<std::int64_t> evaluation{-1};
  };
  std::vector<CrossDone> cross_done;
  std::int64_t evaluation = 0;
  // When each thread of the last force pass finished its part (System::force_pass_wait_seconds).
  std::vector<std::chrono::steady_clock::time_point> pass_end;
  std::vector<double> beta_table_e, beta_table_b;  // for velocity-dependent restitution

  double damping_of(double e) const {
    // Linear interpolation in the tabulated map e -> |beta| (ascending e).
    if (e >= 1) return 0;
    auto it = std::lower_bound(beta_table_e.begin(), beta_table_e.end(), e);
    if (it == beta_table_e.begin()) return beta_table_b.front();
    if (it == beta_table_e.end()) return beta_table_b.back();
    const size_t i = static_cast<size_t>(it - beta_table_e.begin());
    const double t = (e - beta_table_e[i - 1]) / (beta_table_e[i] - beta_table_e[i - 1]);
    return beta_table_b[i - 1] + t * (beta_table_b[i] - beta_table_b[i - 1]);
  }

  // Clears the history of a pair that no longer touches; most listed pairs never touched, and their
  // history is left unwritten.
  DEMCAL_ALWAYS_INLINE static void forget(System& s, int p) {
    PairHistory& h = s.pairs_[p].history;
    if (h.impact_speed >= 0) {
      h = PairHistory{};
      if (s.rolling_history_) s.pair_rolling_[p].setZero();
    }
  }

  // Overlap geometry of one listed member pair; false when the spheres do not touch.
  DEMCAL_ALWAYS_INLINE static bool pair_geometry(const System& s, const Pair& pr, PairGeometry& g) {
    const Vec3 d = s.m_pos_[pr.a] - s.m_pos_[pr.b];
    const double d2 = d.squaredNorm();
    if (d2 >= pr.radius_sum * pr.radius_sum) return false;
    overlap_geometry(d, d2, pr.radius_sum, s.radius_eff(pr), g);
    return true;
  }

  // Settings the pair loop reads for every contact.
  struct PairContext {
    const System* s;
    int nm;
    double dt;
    RollingArm arm_mode;
  };

  DEMCAL_ALWAYS_INLINE static void add_side(BodySums& sums, const PairSide& side) {
    sums.force += side.force;
    sums.torque += side.torque;
    sums.rolling += side.rolling;
    ++sums.contacts;
  }

  // Force of one touching pair; `share` is its stiffness share of the body-pair mass. Writes what the
  // pair adds to each of its two bodies.
  // Accumulate: add into the bodies' sums (a group inside one block); else a cross group (see put_sides).
  template <class Law, bool Accumulate>
  DEMCAL_ALWAYS_INLINE static void pair_contact(const PairContext& cx, int p, Pair& pr, const PairGeometry& g,
                                                double share, int side) {
    const System& s = *cx.s;
    const Impl& impl = *s.impl_;
    const auto damping_of = [&impl](double e) { return impl.damping_of(e); };
    PairSide side_a, side_b;
    ContactHistory history;
    history.shear = pr.history.shear;
    history.impact_speed = pr.history.impact_speed;
    if (s.rolling_history_) history.rolling_torque = s.pair_rolling_[p];
    const double mass_eff = s.mass_eff(pr);
    if (pr.spheres) {
      const int ba = pr.body_a, bb = pr.body_b;
      const SpherePair sp{s.vel_[ba] - s.vel_[bb], s.omega_[ba],      s.omega_[bb],        s.omega_axis_[ba],
                          s.omega_axis_[bb],       s.omega_norm_[ba], s.omega_norm_[bb],   pr.radius_sum,
                          s.m_radius_[pr.b],       mass_eff * share,  &s.coeffs_[pr.coeff]};
      sphere_sides<Law>(sp, g, cx.dt, cx.arm_mode, history, damping_of, side_a, side_b);
    } else {
      const int ba = pr.body_a, bb = pr.body_b;
      const MemberPair mp{s.m_pos_[pr.b],    s.pos_[ba],          s.pos_[bb],        s.vel_[ba],
                          s.vel_[bb],        s.omega_[ba],        s.omega_[bb],      s.omega_axis_[ba],
                          s.omega_axis_[bb], s.omega_norm_[ba],   s.omega_norm_[bb], s.m_radius_[pr.b],
                          mass_eff * share,  &s.coeffs_[pr.coeff]};
      member_sides<Law>(mp, g, cx.dt, cx.arm_mode, history, damping_of, side_a, side_b);
    }
    System& ms = const_cast<System&>(s);
    pr.history.shear = history.shear;
    pr.history.impact_speed = history.impact_speed;
    if (s.rolling_history_) ms.pair_rolling_[p] = history.rolling_torque;
    put_sides<Accumulate>(ms, p, side, side_a, side_b);
  }

  // The geometry of the pairs [p0, p1) of one body pair (pair_geometry_, pair_touch_) and the normal
  // stiffness of each touching one (pair_stiffness_); returns the group's summed stiffness.
  static double group_geometry(System& s, int p0, int p1) {
    double sum = 0;
    for (int p = p0; p < p1; ++p) {
      PairGeometry& g = s.pair_geometry_[p];
      const Pair& pr = s.pairs_[p];
      const bool touching = pair_geometry(s, pr, g);
      s.pair_touch_[p] = touching;
      if (!touching) continue;
      s.pair_stiffness_[p] = 2.0 * s.coeffs_[pr.coeff].youngs_eff * g.sqrt_rd;  // hertz_normal_stiffness
      sum += s.pair_stiffness_[p];
    }
    return sum;
  }

  // The pairs [p0, p1) between one pair of bodies. A lone pair takes the whole body-pair mass; several
  // simultaneous contacts between two rigid bodies each damp with their stiffness share of it, so that
  // together they damp like one contact of the summed stiffness.
  template <class Law, bool Accumulate>
  DEMCAL_ALWAYS_INLINE static void lone_pair(const PairContext& cx, System& s, int p, int side) {
    PairGeometry g;
    const bool touching = pair_geometry(s, s.pairs_[p], g);
    s.pair_touch_[p] = touching;
    if (touching)
      pair_contact<Law, Accumulate>(cx, p, s.pairs_[p], g, 1.0, side);
    else
      forget(s, p);
  }

  // side0: the side slot of pair p0 (a cross group's pairs have consecutive slots).
  template <class Law, bool Accumulate>
  static void pair_group(const PairContext& cx, System& s, int p0, int p1, int side0) {
    if (p1 - p0 == 1) {
      lone_pair<Law, Accumulate>(cx, s, p0, side0);
      return;
    }
    const double sum = group_geometry(s, p0, p1);
    for (int p = p0; p < p1; ++p) {
      if (!s.pair_touch_[p]) {
        forget(s, p);
        continue;
      }
      pair_contact<Law, Accumulate>(cx, p, s.pairs_[p], s.pair_geometry_[p], s.pair_stiffness_[p] / sum,
                                    side0 + (p - p0));
    }
  }

  // The sphere lanes of a block's walk, with the sides of cross groups reached while lanes were waiting:
  // each goes into its body's sum when the batch is computed, after the lanes before it and before
  // those after it, so that every sum keeps the pair order without computing a part-filled batch at
  // each cross group (one per body a near the next block, each with a few lanes).
  struct SphereBatch : SphereContactBatch {
    struct DeferredSide {
      int lane;  // the lanes before it go first
      int body, side;
    };
    static constexpr int kDeferred = 16;
    DeferredSide deferred[kDeferred];
    int deferred_count = 0;
  };
  using MemberBatch = MemberContactBatch;
  // A thread's two batches. At most one holds contacts at a time: each is computed and added before a
  // contact goes into the other, so every body's sum keeps the pair order.
  struct Batches {
    SphereBatch spheres;
    MemberBatch members;
  };
  // Whether the group starting at pair p0 goes through the lanes: they are written for this normal and
  // tangential law with a constant restitution (e(v) needs the damping map, which they do not hold).
  template <class Law>
  static constexpr bool kLaneLaw =
      std::conjunction_v<std::is_same<typename Law::normal, HertzNormal>,
                         std::is_same<typename Law::tangential, MindlinHistoryTangential>>;
  template <class Law>
  DEMCAL_ALWAYS_INLINE static bool in_lanes(const System& s, int p0) {
    return kLaneLaw<Law> && !(s.coeffs_[s.pairs_[p0].coeff].restitution_velocity_scale > 0);
  }

  // What pair p adds to its bodies: into their sums (Accumulate: a group inside one block), or for a
  // cross group body b's side into its sum and body a's into pair_side_ at the pair's slot `side`, read
  // back in pair order by body a's block. A body b's sum starts with its cross pairs, all of whose bodies
  // a lie in earlier blocks, and its thread computes them first and in pair order: their sides go in
  // where the pair order puts them.
  template <bool Accumulate>
  DEMCAL_ALWAYS_INLINE static void put_sides(System& s, int p, int side, const PairSide& side_a,
                                             const PairSide& side_b) {
    const Pair& pr = s.pairs_[p];
    if constexpr (Accumulate)
      add_side(s.body_sums_[pr.body_a], side_a);
    else
      s.pair_side_[static_cast<size_t>(side)] = side_a;
    add_side(s.body_sums_[pr.body_b], side_b);
  }

  // Lane l's spins and history, which both batch kinds read alike. Only the elastic-plastic rolling
  // law has a rolling spring moment; the lanes of the other laws neither read nor write it.
  template <class Rolling, class Batch>
  DEMCAL_ALWAYS_INLINE static void stage_spins_and_history(const System& s, int p, Batch& b, int l) {
    const Pair& pr = s.pairs_[p];
    const int ba = pr.body_a, bb = pr.body_b;
    const Vec3 &wa = s.omega_[ba], &wb = s.omega_[bb], &xa = s.omega_axis_[ba], &xb = s.omega_axis_[bb];
    b.coeff[l] = pr.coeff;
    b.wax[l] = wa.x(), b.way[l] = wa.y(), b.waz[l] = wa.z();
    b.wbx[l] = wb.x(), b.wby[l] = wb.y(), b.wbz[l] = wb.z();
    b.axx[l] = xa.x(), b.axy[l] = xa.y(), b.axz[l] = xa.z();
    b.bxx[l] = xb.x(), b.bxy[l] = xb.y(), b.bxz[l] = xb.z();
    b.spin_a[l] = s.omega_norm_[ba], b.spin_b[l] = s.omega_norm_[bb];
    const PairHistory& h = pr.history;
    b.shx[l] = h.shear.x(), b.shy[l] = h.shear.y(), b.shz[l] = h.shear.z();
    if constexpr (std::is_same_v<Rolling, ElasticPlasticRolling>) {
      const Vec3& rt = s.pair_rolling_[p];
      b.rtx[l] = rt.x(), b.rty[l] = rt.y(), b.rtz[l] = rt.z();
    }
    b.impact[l] = h.impact_speed;
  }

  // Lane l's history back into its pair, which it returns.
  template <class Rolling, class Batch>
  DEMCAL_ALWAYS_INLINE static Pair& store_history(System& s, const Batch& b, int l) {
    Pair& pr = s.pairs_[b.pair[l]];
    pr.history.shear = Vec3(b.shx[l], b.shy[l], b.shz[l]);
    if constexpr (std::is_same_v<Rolling, ElasticPlasticRolling>)
      s.pair_rolling_[b.pair[l]] = Vec3(b.rtx[l], b.rty[l], b.rtz[l]);
    pr.history.impact_speed = b.impact[l];
    return pr;
  }
  // What lane l adds to body a and to body b.
  template <class Batch>
  DEMCAL_ALWAYS_INLINE static PairSide side_a(const Batch& b, int l) {
    return PairSide{Vec3(b.fx[l], b.fy[l], b.fz[l]), Vec3(b.tax[l], b.tay[l], b.taz[l]),
                    Vec3(b.rax[l], b.ray[l], b.raz[l])};
  }
  template <class Batch>
  DEMCAL_ALWAYS_INLINE static PairSide side_b(const Batch& b, int l) {
    return PairSide{-Vec3(b.fx[l], b.fy[l], b.fz[l]), Vec3(b.tbx[l], b.tby[l], b.tbz[l]),
                    Vec3(b.rbx[l], b.rby[l], b.rbz[l])};
  }

  // The computed lanes back into the pairs' histories and their sides, in lane order (pair order).
  template <class Rolling, bool Accumulate, class Batch>
  static void unstage(System& s, Batch& b) {
    if constexpr (Accumulate) {
      unstage_into_sums<Rolling>(s, b);
      return;
    }
    for (int l = 0; l < b.count; ++l) {
      store_history<Rolling>(s, b, l);
      put_sides<false>(s, b.pair[l], b.side[l], side_a(b, l), side_b(b, l));
    }
    b.count = 0;
  }

  // unstage into the bodies' sums. The lanes come in pair order, so body a runs in streaks (a body's
  // pairs as body a lie together): its sum stays in registers for the streak instead of being loaded and
  // stored once per contact, each add waiting on the store before it. Body b is never the streak's body
  // (b > a, and a only grows), so the adds are the same as one by one, in the same order.
  // A deferred cross side is added as a lane's side of body a would be: its body comes after the bodies
  // a of the lanes before it and before those of the lanes after it.
  template <class Rolling, class Batch>
  DEMCAL_ALWAYS_INLINE static void unstage_into_sums(System& s, Batch& b) {
    int streak = -1;
    BodySums sums_a;
    const auto into_streak = [&](int body) {
      if (body == streak) return;
      if (streak >= 0) s.body_sums_[streak] = sums_a;
      streak = body;
      sums_a = s.body_sums_[streak];
    };
    constexpr bool kDeferring = std::is_same_v<Batch, SphereBatch>;
    int next = 0;  // the next deferred side
    const auto deferred_before = [&](int l) {
      if constexpr (kDeferring)
        for (; next < b.deferred_count && b.deferred[next].lane == l; ++next) {
          into_streak(b.deferred[next].body);
          add_side(sums_a, s.pair_side_[static_cast<size_t>(b.deferred[next].side)]);
        }
    };
    for (int l = 0; l < b.count; ++l) {
      deferred_before(l);
      const Pair& pr = store_history<Rolling>(s, b, l);
      into_streak(pr.body_a);
      add_side(sums_a, side_a(b, l));
      add_side(s.body_sums_[pr.body_b], side_b(b, l));
    }
    deferred_before(b.count);
    if (streak >= 0) s.body_sums_[streak] = sums_a;
    b.count = 0;
    if constexpr (kDeferring) b.deferred_count = 0;
  }

  // Computes the batch and adds each contact to its bodies' sums, in lane order (pair index order).
  // Kept out of line: inlined into a pair loop it crowds that loop's registers (-7 % on the bed).
  template <class Law, bool Accumulate>
  [[gnu::noinline]] static void flush_spheres(const PairContext& cx, System& s, SphereBatch& b) {
    if (b.count == 0) return;
    for (int l = 0; l < b.count; ++l) {
      const Pair& pr = s.pairs_[b.pair[l]];
      const Vec3 dv = s.vel_[pr.body_a] - s.vel_[pr.body_b];
      b.radius_sum[l] = pr.radius_sum, b.radius_a[l] = s.m_radius_[pr.a], b.radius_b[l] = s.m_radius_[pr.b];
      b.mass_a[l] = s.mass_[pr.body_a], b.mass_b[l] = s.mass_[pr.body_b];
      b.dvx[l] = dv.x(), b.dvy[l] = dv.y(), b.dvz[l] = dv.z();
      stage_spins_and_history<typename Law::rolling>(s, b.pair[l], b, l);
    }
    sphere_contact_lanes<typename Law::rolling, typename Law::cohesion>(
        b, s.coeffs_.data(), cx.dt, cx.arm_mode == RollingArm::kAcrossSpin);
    unstage<typename Law::rolling, Accumulate>(s, b);
  }

  // A listed pair of plain spheres inside one block: forgotten if apart, else put in the batch.
  template <class Law, bool Accumulate>
  DEMCAL_ALWAYS_INLINE static void batch_sphere_pair(const PairContext& cx, System& s, int p, SphereBatch& b,
                                                     int side = -1) {
    Pair& pr = s.pairs_[p];
    const Vec3 d = s.m_pos_[pr.a] - s.m_pos_[pr.b];
    const double d2 = d.squaredNorm();
    const bool touching = d2 < pr.radius_sum * pr.radius_sum;
    s.pair_touch_[p] = touching;
    // About half the listed pairs touch, in no order a branch predictor could learn: the pair goes
    // into the next lane either way and only a touching one keeps it, and the rest of its inputs are
    // gathered when the batch is full.
    const int l = b.count;
    b.pair[l] = p;
    if constexpr (!Accumulate) b.side[l] = side;
    b.dx[l] = d.x(), b.dy[l] = d.y(), b.dz[l] = d.z(), b.d2[l] = d2;
    b.count = l + touching;
    if (!touching & (pr.history.impact_speed >= 0)) forget(s, p);
    if (b.count == SphereBatch::kLanes) flush_spheres<Law, Accumulate>(cx, s, b);
  }

  // The run of lone sphere pairs [p0, p1) inside one block: batch_sphere_pair's work with the lane count
  // and the arrays in registers (a store to pair_touch_, a char, could otherwise change any of them),
  // and a pair's history looked at only if it touched in the last evaluation (rebuild() sets
  // pair_touch_ from the carried histories), so that the probe of a pair reads its first bytes only.
  template <class Law>
  static void sphere_run(const PairContext& cx, System& s, int p0, int p1, SphereBatch& b) {
    Pair* const pairs = s.pairs_.data();
    const Vec3* const pos = s.m_pos_.data();
    char* const touch = s.pair_touch_.data();
    int count = b.count;
    for (int p = p0; p < p1; ++p) {
      Pair& pr = pairs[p];
      const Vec3 d = pos[pr.a] - pos[pr.b];
      const double d2 = d.squaredNorm();
      const bool touching = d2 < pr.radius_sum * pr.radius_sum;
      // Separated since the last evaluation, as one integer test: tested as two bools, the compiler
      // branches on `touching`, which about a third of the pairs fail in no predictable order.
      const int separated = touch[p] & (static_cast<int>(touching) ^ 1);
      touch[p] = touching;
      b.pair[count] = p;
      b.dx[count] = d.x(), b.dy[count] = d.y(), b.dz[count] = d.z(), b.d2[count] = d2;
      count += touching;
      if (separated != 0) forget(s, p);
      if (count == SphereBatch::kLanes) {
        b.count = count;
        flush_spheres<Law, true>(cx, s, b);
        count = 0;
      }
    }
    b.count = count;
  }

  // Computes the member batch and adds each contact to its bodies' sums, in lane order (pair order).
  template <class Law, bool Accumulate>
  static void flush_members(const PairContext& cx, System& s, MemberBatch& b) {
    if (b.count == 0) return;
    for (int l = 0; l < b.count; ++l) {
      const Pair& pr = s.pairs_[b.pair[l]];
      const int ba = pr.body_a, bb = pr.body_b;
      const Vec3 &mb = s.m_pos_[pr.b], &ca = s.pos_[ba], &cb = s.pos_[bb], &va = s.vel_[ba], &vb = s.vel_[bb];
      b.mbx[l] = mb.x(), b.mby[l] = mb.y(), b.mbz[l] = mb.z(), b.radius_b[l] = s.m_radius_[pr.b];
      b.cax[l] = ca.x(), b.cay[l] = ca.y(), b.caz[l] = ca.z(), b.cbx[l] = cb.x(), b.cby[l] = cb.y(),
      b.cbz[l] = cb.z();
      b.vax[l] = va.x(), b.vay[l] = va.y(), b.vaz[l] = va.z(), b.vbx[l] = vb.x(), b.vby[l] = vb.y(),
      b.vbz[l] = vb.z();
      stage_spins_and_history<typename Law::rolling>(s, b.pair[l], b, l);
    }
    member_contact_lanes<typename Law::rolling, typename Law::cohesion>(
        b, s.coeffs_.data(), cx.dt, cx.arm_mode == RollingArm::kAcrossSpin);
    unstage<typename Law::rolling, Accumulate>(s, b);
  }

  // Touching member pair p with overlap g and its stiffness share into the member batch.
  template <class Law, bool Accumulate>
  DEMCAL_ALWAYS_INLINE static void batch_member_pair(const PairContext& cx, System& s, int p,
                                                     const PairGeometry& g, double share, MemberBatch& b,
                                                     int side) {
    const int l = b.count++;
    b.pair[l] = p;
    b.side[l] = side;
    b.nx[l] = g.normal.x(), b.ny[l] = g.normal.y(), b.nz[l] = g.normal.z();
    b.overlap[l] = g.overlap, b.radius_eff[l] = g.radius_eff, b.sqrt_rd[l] = g.sqrt_rd;
    b.mass_eff[l] = s.mass_eff(s.pairs_[p]) * share;
    if (b.count == MemberBatch::kLanes) flush_members<Law, Accumulate>(cx, s, b);
  }

  // pair_group for a group inside one block whose contacts go through the member batch: the
  // geometry (and, for several pairs, the stiffness shares) first, then the touching pairs in order.
  template <class Law, bool Accumulate>
  static void batch_member_group(const PairContext& cx, System& s, int p0, int p1, MemberBatch& b,
                                 int side0 = -1) {
    if (p1 - p0 == 1) {
      PairGeometry g;
      const bool touching = pair_geometry(s, s.pairs_[p0], g);
      s.pair_touch_[p0] = touching;
      if (touching)
        batch_member_pair<Law, Accumulate>(cx, s, p0, g, 1.0, b, side0);
      else
        forget(s, p0);
      return;
    }
    const double sum = group_geometry(s, p0, p1);
    for (int p = p0; p < p1; ++p) {
      if (!s.pair_touch_[p]) {
        forget(s, p);
        continue;
      }
      batch_member_pair<Law, Accumulate>(cx, s, p, s.pair_geometry_[p], s.pair_stiffness_[p] / sum, b,
                                         side0 + (p - p0));
    }
  }

  // The force block that holds body i.
  static int block_of(const System& s, int i) {
    return static_cast<int>(std::upper_bound(s.block_body_.begin(), s.block_body_.end(), i) -
                            s.block_body_.begin()) -
           1;
  }

  // Waits until the cross groups of the block that holds body b are done in this evaluation; `ready` is
  // the block last waited for.
  static void await_cross(const System& s, int body_b, std::int64_t evaluation, int& ready) {
    const int k = block_of(s, body_b);
    if (k == ready) return;
    // A few tens of microseconds of spinning, then yielding: with more threads than cores, the thread
    // waited for may need this one's core.
    for (int spins = 0; s.impl_->cross_done[k].evaluation.load(std::memory_order_acquire) != evaluation;
         ++spins) {
      if (spins < 1000)
        spin_pause();
      else
        std::this_thread::yield();
    }
    ready = k;
  }

  // The pair sums of block k's bodies, in pair index order (their cross pairs as body b are already
  // in): the block's own groups (a cross group adds its stored side of body a). Groups in_lanes go
  // through the sphere or the member batch; a batch is computed and added before a contact goes
  // anywhere else, so the order of every sum stays the pair order.
  template <class Law>
  static void block_pairs(const PairContext& cx, System& s, int k, Batches& batches,
                          std::int64_t evaluation) {
    SphereBatch& batch = batches.spheres;
    MemberBatch& members = batches.members;
    int ready = -1;
    for (int g = s.block_group_[k]; g < s.block_group_[k + 1]; ++g) {
      if constexpr (kLaneLaw<Law>) {
        if (const int end = s.sphere_run_end_[g]; end > g) {
          flush_members<Law, true>(cx, s, members);
          sphere_run<Law>(cx, s, s.group_start_[g], s.group_start_[end], batch);
          g = end - 1;
          continue;
        }
      }
      const int p0 = s.group_start_[g], p1 = s.group_start_[g + 1];
      if (!s.group_cross_[g] && in_lanes<Law>(s, p0)) {
        if (p1 - p0 == 1 && s.pairs_[p0].spheres) {
          flush_members<Law, true>(cx, s, members);
          batch_sphere_pair<Law, true>(cx, s, p0, batch);
        } else {
          flush_spheres<Law, true>(cx, s, batch);
          batch_member_group<Law, true>(cx, s, p0, p1, members);
        }
        continue;
      }
      flush_members<Law, true>(cx, s, members);
      if (!s.group_cross_[g]) {
        flush_spheres<Law, true>(cx, s, batch);
        if (p1 - p0 == 1)
          lone_pair<Law, true>(cx, s, p0, -1);
        else
          pair_group<Law, true>(cx, s, p0, p1, -1);
        continue;
      }
      // The group's bodies from its record: its first pair's line was last written by the other thread.
      await_cross(s, s.group_bodies_[g][1], evaluation, ready);
      const int body = s.group_bodies_[g][0];
      const int side0 = s.group_side_[g];
      for (int p = p0; p < p1; ++p) {
        if (!s.pair_touch_[p]) continue;
        const int side = side0 + (p - p0);
        if (batch.count > 0 && batch.deferred_count == SphereBatch::kDeferred)
          flush_spheres<Law, true>(cx, s, batch);
        if (batch.count > 0)
          batch.deferred[batch.deferred_count++] = {batch.count, body, side};
        else
          add_side(s.body_sums_[body], s.pair_side_[static_cast<size_t>(side)]);
      }
    }
    flush_spheres<Law, true>(cx, s, batch);
    flush_members<Law, true>(cx, s, members);
  }

  // Gravity, force fields and the member-pair contributions of the bodies [i0, i1). A body's force and
  // torques are formed in locals and stored once: formed in the arrays, every store could alias what
  // the next line reads (the fields get the system), and each went to memory and back. Without fields
  // the loop has no call at all (a field loop left in it, even empty, cost about 1 % of a bed's step).
  static void gather_bodies(System& s, int i0, int i1) {
    if (s.fields_.empty())
      gather_bodies_with<false>(s, i0, i1);
    else
      gather_bodies_with<true>(s, i0, i1);
  }
  template <bool kFields>
  static void gather_bodies_with(System& s, int i0, int i1) {
    const Vec3 g = s.settings_.gravity;
    const double* const mass = s.mass_.data();
    Vec3* const force = s.force_.data();
    Vec3* const torque = s.torque_.data();
    Vec3* const rolling = s.rolling_torque_.data();
    int* const contacts = s.b_contacts_.data();
    BodySums* const all_sums = s.body_sums_.data();
    for (int i = i0; i < i1; ++i) {
      Vec3 f = mass[i] * g;
      Vec3 t = Vec3::Zero();
      if constexpr (kFields)
        for (const auto& field : s.fields_) field->apply(s.id_[i], s, f, t);
      BodySums& sums = all_sums[i];
      force[i] = f + sums.force;
      torque[i] = t + sums.torque;
      rolling[i] = Vec3::Zero() + sums.rolling;
      contacts[i] = sums.contacts;
      // Emptied for the next evaluation here, where they were just read, and only if a contact added to
      // them: most bodies of a falling or sparse packing have none, and a pass that emptied every
      // body's sums before the pairs cost about a sixth of such a step.
      if (sums.contacts != 0) sums = BodySums{};
    }
  }

  // Thread-written scratch of the wall search, a cache line (or two) per element (see ThreadScratch).
  struct alignas(64) WallTouch {
    int member, wall, feature;
    Vec3 normal, point;
    double overlap, sqrt_rd, stiffness;
  };
  // A thread's wall contacts waiting for the lanes, with where each one's results go, and the sums of the
  // body whose contacts are being added: a body's contacts are consecutive lanes, perhaps of two batches,
  // and they go into its force, torque and rolling torque when its last one is computed.
  struct WallBatch {
    static constexpr int kLanes = WallContactBatch::kLanes;
    WallContactBatch lanes;
    int body[kLanes];
    int slot[kLanes];   // into wall_slots_
    bool last[kLanes];  // the body's last wall contact
    int streak = -1;    // the body being summed
    Vec3 force, torque, rolling;
  };
  // Per-thread scratch of the wall contact search.
  struct WallScratch {
    std::vector<WallHit> hits;
    std::vector<WallTouch> touches;
    std::array<double, kMaxWalls> stiffness_sum;  // of the walls a body touches (see wall_contacts)
    std::array<WallSlot, kWallSlots> old_slots;
    WallBatch batch;
  };
  // What one thread writes over and over in a force pass besides the bodies of its blocks. Made once
  // per thread and kept, so the pass allocates nothing, and aligned so that none of it shares a cache
  // line with data the other threads read (short-lived blocks that a thread allocated in the heap next
  // to the coefficient table made every thread's contacts slower).
  struct alignas(64) ThreadScratch {
    WallScratch walls;
    Batches batches{};
  };
  std::vector<std::unique_ptr<ThreadScratch>> thread_scratch;

  // Computes the batch's wall contacts and puts them into their slots and bodies, in lane order: a body's
  // sums start from zero at its first contact and go into its force and torque after its last, as on the
  // scalar path.
  template <class Law>
  static void flush_walls(System& s, WallBatch& w) {
    WallContactBatch& b = w.lanes;
    if (b.count == 0) return;
    wall_contact_lanes<typename Law::rolling, typename Law::cohesion>(
        b, s.coeffs_.data(), s.spring_dt_, s.settings_.rolling_arm == RollingArm::kAcrossSpin);
    for (int l = 0; l < b.count; ++l) {
      WallSlot& slot = s.wall_slots_[static_cast<size_t>(w.slot[l])];
      slot.history.shear = Vec3(b.shx[l], b.shy[l], b.shz[l]);
      if constexpr (Law::has_elastic_rolling)
        slot.history.rolling_torque = Vec3(b.rtx[l], b.rty[l], b.rtz[l]);
      slot.history.impact_speed = b.impact[l];
      const Vec3 force(b.fx[l], b.fy[l], b.fz[l]);
      slot.force = force;
      // ContactOutput's spring moment, zero for the other rolling laws (and added all the same: a -0 of
      // the torque becomes +0 on the scalar path too).
      const Vec3 spring = Law::has_elastic_rolling ? Vec3(b.erx[l], b.ery[l], b.erz[l]) : Vec3::Zero();
      if (w.body[l] != w.streak) {
        w.streak = w.body[l];
        w.force = w.torque = w.rolling = Vec3::Zero();
      }
      w.force += force;
      w.torque += Vec3(b.rx[l], b.ry[l], b.rz[l]).cross(force) + spring;
      w.rolling += Vec3(b.rax[l], b.ray[l], b.raz[l]);
      if (w.last[l]) {
        const int i = w.body[l];
        s.force_[i] += w.force;
        s.torque_[i] += w.torque;
        s.rolling_torque_[i] += w.rolling;
        w.streak = -1;
      }
    }
    b.count = 0;
  }

  // Wall contact t of body i into the lanes, its history from `slot`, the lane's results to go there.
  static void batch_wall_contact(System& s, int i, const WallTouch& t, int coeff, const Vec3& arm_i,
                                 double mass_eff, int slot, WallBatch& w) {
    WallContactBatch& b = w.lanes;
    const int l = b.count++;
    const Wall& wall = s.walls_[t.wall];
    const WallSlot& held = s.wall_slots_[static_cast<size_t>(slot)];
    b.coeff[l] = coeff, w.body[l] = i, w.slot[l] = slot, w.last[l] = false;
    b.nx[l] = t.normal.x(), b.ny[l] = t.normal.y(), b.nz[l] = t.normal.z();
    b.overlap[l] = t.overlap, b.sqrt_rd[l] = t.sqrt_rd, b.radius_eff[l] = s.m_radius_[t.member];
    b.mass_eff[l] = mass_eff;
    b.rx[l] = arm_i.x(), b.ry[l] = arm_i.y(), b.rz[l] = arm_i.z();
    const Vec3 &v = s.vel_[i], vw = wall.velocity_at(t.point);
    b.vax[l] = v.x(), b.vay[l] = v.y(), b.vaz[l] = v.z(), b.vwx[l] = vw.x(), b.vwy[l] = vw.y(),
    b.vwz[l] = vw.z();
    const Vec3 &wa = s.omega_[i], &ww = wall.motion().angular_velocity, &axis = s.omega_axis_[i];
    b.wax[l] = wa.x(), b.way[l] = wa.y(), b.waz[l] = wa.z(), b.wbx[l] = ww.x(), b.wby[l] = ww.y(),
    b.wbz[l] = ww.z();
    b.axx[l] = axis.x(), b.axy[l] = axis.y(), b.axz[l] = axis.z(), b.spin_a[l] = s.omega_norm_[i];
    const ContactHistory& h = held.history;
    b.shx[l] = h.shear.x(), b.shy[l] = h.shear.y(), b.shz[l] = h.shear.z();
    b.rtx[l] = h.rolling_torque.x(), b.rty[l] = h.rolling_torque.y(), b.rtz[l] = h.rolling_torque.z();
    b.impact[l] = h.impact_speed;
  }

  // Wall contacts of body i, added to its force and torque after the member pairs. Through the lanes
  // where the law has a lane form (then they reach the body when the thread's wall batch is computed,
  // before the block's bodies advance), else one at a time.
  template <class Law>
  [[gnu::noinline]] static void wall_contacts(System& s, int i, WallScratch& scratch) {
    const int nw = s.num_walls();
    const int nm = s.materials_.size();
    const Impl& impl = *s.impl_;
    auto damping = [&impl](double e) { return impl.damping_of(e); };
    const double dt = s.spring_dt_;
    const RollingArm arm_mode = s.settings_.rolling_arm;
    auto& hits = scratch.hits;
    auto& touches = scratch.touches;
    auto& stiffness_sum = scratch.stiffness_sum;
    auto& old_slots = scratch.old_slots;
    using Touch = WallTouch;
    const std::uint64_t mask = s.b_wall_mask_[i];
    const int m0 = s.b_first_[i], m1 = m0 + s.b_count_[i];
    touches.clear();
    if (mask != 0) {  // a candidate wall
      for (int m = m0; m < m1; ++m) {
        for (int w = 0; w < nw; ++w) {
          if (!(mask >> w & 1u)) continue;
          const Wall& wall = s.walls_[w];
          hits.clear();
          wall.geometry().query(wall.to_local(s.m_pos_[m]), s.m_radius_[m], 0.0, hits);
          for (const WallHit& h : hits) {
            if (h.gap >= 0) continue;
            Touch t;
            t.member = m;
            t.wall = w;
            t.feature = h.feature;
            t.normal = wall.direction_to_world(h.normal);
            t.overlap = -h.gap;
            t.point = s.m_pos_[m] - t.normal * (s.m_radius_[m] - 0.5 * t.overlap);
            const PairCoefficients& c = s.coeffs_[s.mat_[i] * nm + wall.material()];
            t.sqrt_rd = std::sqrt(s.m_radius_[m] * t.overlap);
            t.stiffness = 2.0 * c.youngs_eff * t.sqrt_rd;  // hertz_normal_stiffness
            touches.push_back(t);
          }
        }
      }
    }
    if (touches.empty()) {
      // No candidate wall, or near one without touching it (most candidates): nothing to add, only
      // stale histories to clear, and those only if the body touched a wall last time (its slots lie
      // hundreds of bytes apart, so a look at each would cost a cache miss per body and step).
      if (s.b_wall_contacts_[i] != 0) clear_wall_slots(s, i);
      s.b_wall_contacts_[i] = 0;
      return;
    }
    // Only the walls touched are summed (a fill of all nw entries was a call to memset per body at a
    // wall, 2 % of a bed's step).
    for (const Touch& t : touches) stiffness_sum[t.wall] = 0.0;
    for (const Touch& t : touches) stiffness_sum[t.wall] += t.stiffness;
    // The lanes hold a constant restitution only.
    bool lanes = kLaneLaw<Law>;
    for (const Touch& t : touches)
      lanes &= !(s.coeffs_[s.mat_[i] * nm + s.walls_[t.wall].material()].restitution_velocity_scale > 0);
    WallBatch& batch = scratch.batch;
    Vec3 f = Vec3::Zero(), tq = Vec3::Zero(), tr = Vec3::Zero();
    const Vec3 wi = s.omega_[i];
    size_t next = 0;
    for (int m = m0; m < m1; ++m) {
      const size_t first_slot =
          static_cast<size_t>(s.b_wall_slot_[i]) + static_cast<size_t>(m - m0) * kWallSlots;
      WallSlot* slots = &s.wall_slots_[first_slot];
      // Used slots are packed from the front: only those hold histories to carry over.
      int old_used = 0;
      while (old_used < kWallSlots && slots[old_used].wall >= 0) ++old_used;
      std::copy(slots, slots + old_used, old_slots.begin());
      int used = 0;
      for (; next < touches.size() && touches[next].member == m; ++next) {
        const Touch& t = touches[next];
        if (used == kWallSlots) break;  // more features than slots: ignore the rest
        WallSlot& slot = slots[used++];
        slot = WallSlot{};
        slot.wall = t.wall;
        slot.feature = t.feature;
        for (int k = 0; k < old_used; ++k)
          if (old_slots[k].wall == t.wall && old_slots[k].feature == t.feature)
            slot.history = old_slots[k].history;
        const Wall& wall = s.walls_[t.wall];
        const Vec3 arm_i = t.point - s.pos_[i];
        const double mass_eff =
            s.mass_[i] * (stiffness_sum[t.wall] > 0 ? t.stiffness / stiffness_sum[t.wall] : 0);
        if (lanes) {
          if (batch.lanes.count == WallBatch::kLanes) flush_walls<Law>(s, batch);
          batch_wall_contact(s, i, t, s.mat_[i] * nm + wall.material(), arm_i, mass_eff,
                             static_cast<int>(first_slot) + used - 1, batch);
          continue;
        }
        const WallPair wp{arm_i,
                          s.vel_[i],
                          wi,
                          s.omega_axis_[i],
                          s.omega_norm_[i],
                          wall.velocity_at(t.point),
                          wall.motion().angular_velocity,
                          mass_eff,
                          &s.coeffs_[s.mat_[i] * nm + wall.material()]};
        ContactOutput out;
        wall_side<Law>(wp, SphereOverlap{t.normal, t.overlap, s.m_radius_[m], t.sqrt_rd}, dt, arm_mode,
                       slot.history, damping, out);
        slot.force = out.force_on_a;
        f += out.force_on_a;
        tq += arm_i.cross(out.force_on_a) + out.elastic_rolling_torque_a;
        tr += out.rolling_torque_a;
      }
      for (; next < touches.size() && touches[next].member == m; ++next) {
      }
      for (int k = used; k < old_used; ++k) slots[k] = WallSlot{};
    }
    if (lanes) {
      // The body's contacts are the batch's last lanes (a full batch is computed before a lane is added,
      // not after, so that the last one is still there to be marked).
      batch.last[batch.lanes.count - 1] = true;
    } else {
      s.force_[i] += f;
      s.torque_[i] += tq;
      s.rolling_torque_[i] += tr;
    }
    s.b_wall_contacts_[i] = static_cast<int>(touches.size());
    s.b_contacts_[i] += static_cast<int>(touches.size());
  }

  // The listed pairs of the cross groups that block k's thread computes first (their side slots are
  // consecutive).
  static int cross_pairs_of(const System& s, int k) {
    const int c0 = s.cross_block_start_[k], c1 = s.cross_block_start_[k + 1];
    if (c0 == c1) return 0;
    const int last = s.cross_by_block_[c1 - 1];
    return s.group_side_[last] + (s.group_start_[last + 1] - s.group_start_[last]) -
           s.group_side_[s.cross_by_block_[c0]];
  }

  // Laps of one thread's force pass into its PassPhases; nothing at all unless DEMCAL_PHASE_TIMING.
  struct PhaseLaps {
#ifdef DEMCAL_PHASE_TIMING
    PassPhases& phases;
    std::chrono::steady_clock::time_point last = std::chrono::steady_clock::now();
    void lap(double PassPhases::*part) {
      const auto now = std::chrono::steady_clock::now();
      phases.*part += std::chrono::duration<double>(now - last).count();
      last = now;
    }
    void count(std::int64_t PassPhases::*what, std::int64_t n) { phases.*what += n; }
#else
    void lap(double PassPhases::*) {}
    void count(std::int64_t PassPhases::*, std::int64_t) {}
#endif
  };

  // All forces of a step in one parallel region: per block (one per thread) the cross groups whose
  // body b it holds, then its pair sums, gravity and fields, and its wall contacts. The only wait is
  // for the side of a cross group that body a's block adds, and that block comes to it last.
  //
  // With advance_h > 0 each block then goes on to the next step's advance of its own bodies (the full
  // kick, the drift, the kinematics, the members), which reads nothing of the other blocks: every
  // cross group that reads the block's bodies is done before the block's own pass gets past it. The
  // threads meet once per step, and a block that is light on contacts but heavy on bodies evens out
  // with one that is the other way round. Returns the members' displacements since the last list build
  // (none without the advance).
  template <class Law>
  static Displacements forces(System& s, double advance_h) {
    const PairContext context{&s, s.materials_.size(), s.spring_dt_, s.settings_.rolling_arm};
    const int nw = s.num_walls();
    const int nblocks = static_cast<int>(s.block_body_.size()) - 1;
    Displacements all;
    const SphereMotion sphere_motion = s.sphere_motion();
    Impl& impl = *s.impl_;
    if (impl.cross_done.size() != static_cast<size_t>(nblocks))
      impl.cross_done = std::vector<CrossDone>(nblocks);
    // One entry per thread of the team, which has at most settings_.threads (parallel_region); the
    // pass_end entry of a thread the team did not start stays empty.
    const auto team_size = static_cast<size_t>(std::max(1, s.settings_.threads));
    if (impl.thread_scratch.size() < team_size) impl.thread_scratch.resize(team_size);
    if (nblocks > 1) impl.pass_end.assign(team_size, {});
#ifdef DEMCAL_PHASE_TIMING
    if (s.pass_phases_.size() < team_size) s.pass_phases_.resize(team_size);
#endif
    const std::int64_t evaluation = ++impl.evaluation;
    parallel_region(s.settings_.threads, [&] {
      // Each thread's own copies of what every contact and body reads: the originals lie in the calling
      // thread's stack, on lines its own calls below may write.
      const PairContext cx = context;
      const SphereMotion motion = sphere_motion;
      // The blocks are dealt out k = t, t + team, ...: one each when the team has a thread per block.
      const int t = omp_get_thread_num(), team = omp_get_num_threads();
      // Made by the thread that uses it, in memory of its own.
      if (impl.thread_scratch[t] == nullptr) impl.thread_scratch[t] = std::make_unique<ThreadScratch>();
      WallScratch& scratch = impl.thread_scratch[t]->walls;
      Batches& batches = impl.thread_scratch[t]->batches;
      // Empty after every pass that ended; not after one that threw.
      batches.spheres.count = batches.members.count = scratch.batch.lanes.count = 0;
      batches.spheres.deferred_count = 0;
      scratch.batch.streak = -1;
      auto start = nblocks > 1 ? std::chrono::steady_clock::now() : std::chrono::steady_clock::time_point{};
#ifdef DEMCAL_PHASE_TIMING
      PhaseLaps laps{s.pass_phases_[t]};
#else
      PhaseLaps laps;
#endif
      // First the cross groups whose body b lies in this thread's blocks: those bodies' sums start with
      // them, and they wait on nothing. Through the same lanes as the groups inside the blocks, so that
      // a pair gives the same bits whichever it is (the lanes and the scalar path agree only as far as
      // Eigen's operation order is fixed, which it is in the default build, not in every build).
      for (int k = t; k < nblocks; k += team)
        for (int c = s.cross_block_start_[k]; c < s.cross_block_start_[k + 1]; ++c) {
          const int g = s.cross_by_block_[c];
          const int p0 = s.group_start_[g], p1 = s.group_start_[g + 1];
          const int side0 = s.group_side_[g];
          if (in_lanes<Law>(s, p0)) {
            if (p1 - p0 == 1 && s.pairs_[p0].spheres)
              batch_sphere_pair<Law, false>(cx, s, p0, batches.spheres, side0);
            else
              batch_member_group<Law, false>(cx, s, p0, p1, batches.members, side0);
            continue;
          }
          pair_group<Law, false>(cx, s, p0, p1, side0);
        }
      flush_spheres<Law, false>(cx, s, batches.spheres);
      flush_members<Law, false>(cx, s, batches.members);
      for (int k = t; k < nblocks; k += team) {
        impl.cross_done[k].evaluation.store(evaluation, std::memory_order_release);
        laps.count(&PassPhases::cross_pairs, cross_pairs_of(s, k));
      }
      laps.lap(&PassPhases::cross_s);
      // Then the blocks. A block reaches its own cross groups (its bodies a, near the next block) last,
      // so the thread that computed them has long finished: the threads meet once per step, at its end.
      Displacements moved;
      for (int k = t; k < nblocks; k += team) {
        block_pairs<Law>(cx, s, k, batches, evaluation);
        laps.lap(&PassPhases::walk_s);
        laps.count(&PassPhases::listed_pairs,
                   s.group_start_[s.block_group_[k + 1]] - s.group_start_[s.block_group_[k]]);
        laps.count(&PassPhases::bodies, s.block_body_[k + 1] - s.block_body_[k]);
        gather_bodies(s, s.block_body_[k], s.block_body_[k + 1]);
        // Most bodies are far from every wall and touched none last time: nothing to do (a call for
        // each of them cost a tenth of the wall search). A body's wall contacts add to its force and
        // torques after its pair sums went in. In its own loop: called from inside the gather loop, the
        // search cost that loop about a third of a one-thread step's gather and walls.
        if (nw > 0)
          for (int i = s.block_body_[k]; i < s.block_body_[k + 1]; ++i)
            if ((s.b_wall_mask_[i] | static_cast<std::uint64_t>(s.b_wall_contacts_[i])) != 0)
              wall_contacts<Law>(s, i, scratch);
        flush_walls<Law>(s, scratch.batch);
        laps.lap(&PassPhases::gather_and_walls_s);
        if (advance_h > 0)
          moved.merge(s.advance_block(motion, s.block_body_[k], s.block_body_[k + 1], advance_h, true));
        laps.lap(&PassPhases::advance_s);
        if (nblocks > 1) {
          const auto now = std::chrono::steady_clock::now();
          s.block_seconds_[k] += std::chrono::duration<double>(now - start).count();
          start = now;
        }
      }
      // `start` is the end of this thread's last block (or the pass's start if it had none).
      if (nblocks > 1) impl.pass_end[t] = start;
#pragma omp critical(demcal_forces_moved)
      all.merge(moved);
    });
    if (nblocks > 1) {
      const auto last = *std::max_element(impl.pass_end.begin(), impl.pass_end.end());
      for (const auto& end : impl.pass_end)
        if (end != std::chrono::steady_clock::time_point{})
          s.pass_wait_seconds_ += std::chrono::duration<double>(last - end).count();
    }
    return all;
  }

  // Empties the wall slots of body i's members. Used slots are packed from the front of each member's
  // block, so an unused first slot means the whole block is already empty.
  DEMCAL_ALWAYS_INLINE static void clear_wall_slots(System& s, int i) {
    WallSlot* slots = &s.wall_slots_[static_cast<size_t>(s.b_wall_slot_[i])];
    for (int k = 0; k < s.b_count_[i]; ++k, slots += kWallSlots)
      if (slots[0].wall >= 0) std::fill(slots, slots + kWallSlots, WallSlot{});
  }

  template <class Rolling, class Cohesion>
  void select() {
    using Law = ContactLaw<HertzNormal, MindlinHistoryTangential, Rolling, Cohesion>;
    force_kernel = &forces<Law>;
  }
  template <class Rolling>
  void select(bool cohesion) {
    if (cohesion)
      select<Rolling, LinearCohesion>();
    else
      select<Rolling, NoCohesion>();
  }
  void select(RollingModel rolling, bool cohesion) {
    switch (rolling) {
      case RollingModel::kNone:
        select<NoRolling>(cohesion);
        break;
      case RollingModel::kConstantTorque:
        select<ConstantDirectionalTorqueRolling>(cohesion);
        break;
      case RollingModel::kElasticPlastic:
        select<ElasticPlasticRolling>(cohesion);
        break;
    }
  }
};

System::System(MaterialTable materials, SystemSettings settings)
    : materials_(std::move(materials)), settings_(std::move(settings)), impl_(std::make_unique<Impl>()) {}

System::~System() = default;

int System::add_template(ClumpTemplate t) {
  if (t.members.empty()) throw std::invalid_argument("template '" + t.name + "' has no member spheres");
  if (!(t.mass > 0) || !(t.principal_inertia.minCoeff() > 0))
    throw std::invalid_argument("template '" + t.name + "' needs positive mass and principal inertia");
  t.update_bounding_radius();
  templates_.push_back(std::move(t));
  return static_cast<int>(templates_.size()) - 1;
}

int System::add_body(int template_id, int material, const Vec3& position, const Quat& orientation,
                     const Vec3& velocity, const Vec3& angular_velocity) {
  const ClumpTemplate& t = templates_.at(template_id);
  if (material < 0 || material >= materials_.size()) throw std::out_of_range("add_body: bad material index");
  const int id = num_bodies();  // appended: its slot is its id until the next sort
  slot_.push_back(id);
  id_.push_back(id);
  pos_.push_back(position);
  vel_.push_back(velocity);
  quat_.push_back(orientation.normalized());
  mass_.push_back(t.mass);
  inertia_.push_back(t.principal_inertia);
  inv_inertia_.push_back(t.principal_inertia.cwiseInverse());
  const Vec3& I = t.principal_inertia;
  b_centred_.push_back(t.members.size() == 1 && t.members[0].offset.squaredNorm() == 0);
  b_isotropic_.push_back(isotropic(I));
  b_symmetry_axis_.push_back(static_cast<signed char>(symmetry_axis(I)));
  // Angular momentum in the world frame: L = R I R^T omega.
  const Vec3 wb = quat_.back().conjugate() * angular_velocity;
  angmom_.push_back(quat_.back() * Vec3(I.x() * wb.x(), I.y() * wb.y(), I.z() * wb.z()));
  force_.push_back(Vec3::Zero());
  torque_.push_back(Vec3::Zero());
  rolling_torque_.push_back(Vec3::Zero());
  tmpl_.push_back(template_id);
  mat_.push_back(material);
  b_first_.push_back(num_members());
  b_count_.push_back(static_cast<int>(t.members.size()));
  b_contacts_.push_back(0);
  b_wall_contacts_.push_back(0);
  b_wall_mask_.push_back(0);
  b_wall_slot_.push_back(-1);  // slots from the next list build on, if it is near a wall
  for (const MemberSphere& m : t.members) {
    m_body_.push_back(id);
    m_radius_.push_back(m.radius);
    m_offset_.push_back(m.offset);
    const Vec3 arm = quat_.back() * m.offset;
    m_arm_.push_back(arm);
    m_pos_.push_back(position + arm);
    m_pos_at_build_.push_back(position + arm);
  }
  needs_rebuild_ = true;
  return id;
}

// The reaction on wall w, summed in member order (bodies without wall contact hold no used slot).
Vec3 System::wall_force(int w) const {
  if (w < 0 || w >= num_walls())
    throw std::out_of_range("wall_force: no wall " + std::to_string(w) + " (the system has " +
                            std::to_string(num_walls()) + ")");
  Vec3 force = Vec3::Zero();
  for (int i = 0; i < static_cast<int>(b_wall_contacts_.size()); ++i) {
    if (b_wall_contacts_[i] == 0) continue;
    const auto first = wall_slots_.begin() + b_wall_slot_[i];
    const auto last = first + static_cast<std::ptrdiff_t>(b_count_[i]) * kWallSlots;
    for (auto slot = first; slot != last; ++slot)
      if (slot->wall == w) force -= slot->force;
  }
  return force;
}

int System::add_wall(Wall w) {
  if (walls_.size() >= kMaxWalls)
    throw std::invalid_argument("at most " + std::to_string(kMaxWalls) + " walls per system");
  const Aabb b = w.geometry().bounds();
  walls_.push_back(std::move(w));
  const double extent = std::max(b.lo.cwiseAbs().maxCoeff(), b.hi.cwiseAbs().maxCoeff());
  wall_extent_.push_back(std::isfinite(extent) ? extent * std::sqrt(3.0) : 0.0);
  needs_rebuild_ = true;
  return static_cast<int>(walls_.size()) - 1;
}

void System::remove_bodies(const std::function<bool(int)>& pred) {
  const int nb = num_bodies();
  std::vector<int> body_map(nb, -1), member_map(num_members(), -1);
  int nb_new = 0, nm_new = 0;
  for (int i = 0; i < nb; ++i) {  // i: a slot
    if (pred(id_[i])) continue;
    body_map[i] = nb_new;
    for (int k = 0; k < b_count_[i]; ++k) member_map[b_first_[i] + k] = nm_new + k;
    nm_new += b_count_[i];
    ++nb_new;
  }
  if (nb_new == nb) return;
  auto compact_b = [&](auto& v) {
    int j = 0;
    for (int i = 0; i < nb; ++i)
      if (body_map[i] >= 0) v[j++] = v[i];
    v.resize(nb_new);
  };
  // Surviving ids close up in id order.
  std::vector<int> new_id(nb, -1);
  for (int e = 0, next = 0; e < nb; ++e)
    if (body_map[slot_[e]] >= 0) new_id[e] = next++;
  compact_b(id_);
  for (int& e : id_) e = new_id[e];
  slot_.assign(nb_new, 0);
  for (int k = 0; k < nb_new; ++k) slot_[id_[k]] = k;
  compact_b(pos_);
  compact_b(vel_);
  compact_b(angmom_);
  compact_b(force_);
  compact_b(torque_);
  compact_b(rolling_torque_);
  compact_b(quat_);
  compact_b(mass_);
  compact_b(inertia_);
  compact_b(inv_inertia_);
  compact_b(tmpl_);
  compact_b(mat_);
  compact_b(b_count_);
  compact_b(b_contacts_);
  compact_b(b_wall_contacts_);
  compact_b(b_isotropic_);
  compact_b(b_symmetry_axis_);
  compact_b(b_centred_);
  compact_b(b_wall_mask_);
  compact_b(b_wall_slot_);  // the slots stay where they are until the next list build lays them out
  const int nm = num_members();
  auto compact_m = [&](auto& v) {
    int j = 0;
    for (int i = 0; i < nm; ++i)
      if (member_map[i] >= 0) v[j++] = v[i];
    v.resize(nm_new);
  };
  compact_m(m_body_);
  compact_m(m_radius_);
  compact_m(m_offset_);
  compact_m(m_pos_);
  compact_m(m_pos_at_build_);
  compact_m(m_arm_);
  for (auto& b : m_body_) b = body_map[b];
  b_first_.resize(nb_new);
  for (int i = 0, first = 0; i < nb_new; ++i) {
    b_first_[i] = first;
    first += b_count_[i];
  }
  // Keep histories of surviving pairs under their new member indices (order is preserved).
  PairList kept;
  std::vector<Vec3> kept_rolling;
  kept.reserve(pairs_.size());
  for (size_t k = 0; k < pairs_.size(); ++k) {
    const Pair& p = pairs_[k];
    if (member_map[p.a] >= 0 && member_map[p.b] >= 0) {
      Pair q = make_pair(member_map[p.a], member_map[p.b]);
      q.history = p.history;
      kept.push_back(q);
      if (rolling_history_) kept_rolling.push_back(pair_rolling_[k]);
    }
  }
  pairs_ = std::move(kept);
  pair_rolling_ = std::move(kept_rolling);
  bodies_removed_ = true;  // the next list build lays the wall slots out anew, without the removed
  needs_rebuild_ = true;
}

Vec3 System::anisotropic_angular_velocity(int i) const {
  return world_inverse_inertia_times(quat_[i].toRotationMatrix(), inv_inertia_[i], angmom_[i]);
}

Mat3 System::rotation_of(int i) const {
  if (plain_sphere(i)) return Mat3::Identity();  // not needed by a plain sphere
  return quat_[i].toRotationMatrix();
}

Vec3 System::omega_with(int i, const Mat3& r) const {
  if (b_isotropic_[i]) return angmom_[i] * inv_inertia_[i].x();
  return world_inverse_inertia_times(r, inv_inertia_[i], angmom_[i]);
}

void System::set_angular_velocity(int id, const Vec3& w) {
  const int i = slot_[id];
  const Vec3 wb = quat_[i].conjugate() * w;
  const Vec3& I = inertia_[i];
  angmom_[i] = quat_[i] * Vec3(I.x() * wb.x(), I.y() * wb.y(), I.z() * wb.z());
}

void System::set_pose(int id, const Vec3& p, const Quat& q) {
  const int i = slot_[id];
  const Vec3 w = slot_angular_velocity(i);
  pos_[i] = p;
  quat_[i] = q.normalized();
  set_angular_velocity(id, w);
  for (int m = b_first_[i]; m < b_first_[i] + b_count_[i]; ++m) {
    m_arm_[m] = quat_[i] * m_offset_[m];
    m_pos_[m] = pos_[i] + m_arm_[m];
  }
  needs_rebuild_ = true;
}

double System::rayleigh_time() const {
  double t = std::numeric_limits<double>::infinity();
  for (int i = 0; i < num_bodies(); ++i) {
    const Material& mat = materials_[mat_[i]];
    const double r = templates_[tmpl_[i]].min_member_radius();
    t = std::min(t, dem::rayleigh_time(r, mat.density, mat.shear_modulus, mat.poisson_ratio));
  }
  // No bodies yet: use every template with every material so the step is known before filling.
  if (!std::isfinite(t))
    for (const auto& tp : templates_)
      for (int k = 0; k < materials_.size(); ++k) {
        const Material& mat = materials_[k];
        t = std::min(
            t, dem::rayleigh_time(tp.min_member_radius(), mat.density, mat.shear_modulus, mat.poisson_ratio));
      }
  return t;
}

double System::skin() const {
  if (settings_.skin > 0) return settings_.skin;
  double rmin = std::numeric_limits<double>::infinity();
  for (const auto& t : templates_) rmin = std::min(rmin, t.min_member_radius());
  return std::isfinite(rmin) ? 0.5 * rmin : 1e-3;
}

double System::dt() {
  if (!initialized_) initialize();
  return dt_;
}

void System::initialize() {
  const int nm = materials_.size();
  coeffs_.assign(static_cast<size_t>(nm) * nm, PairCoefficients{});
  bool cohesion = false;
  for (int a = 0; a < nm; ++a)
    for (int b = 0; b < nm; ++b) {
      if (!materials_.has_pair(a, b)) continue;
      const Material& A = materials_[a];
      const Material& B = materials_[b];
      const PairProperties& p = materials_.pair(a, b);
      PairCoefficients c;
      c.youngs_eff = 1.0 / ((1 - A.poisson_ratio * A.poisson_ratio) / A.youngs_modulus +
                            (1 - B.poisson_ratio * B.poisson_ratio) / B.youngs_modulus);
      c.shear_eff = 1.0 / ((2 - A.poisson_ratio) / A.shear_modulus + (2 - B.poisson_ratio) / B.shear_modulus);
      c.restitution = p.restitution;
      c.damping_beta = damping_for_restitution(p.restitution, settings_.restitution_model);
      c.normal_damping_factor = 2.0 * std::sqrt(5.0 / 6.0) * std::sqrt(2.0 * c.youngs_eff);
      c.tangential_damping_factor =
          2.0 * std::sqrt(5.0 / 6.0) * c.damping_beta * std::sqrt(8.0 * c.shear_eff);
      c.static_friction = p.static_friction;
      c.rolling_friction = p.rolling_friction;
      c.cohesion_energy_density = p.cohesion_energy_density;
      c.restitution_velocity_scale = p.restitution_velocity_scale;
      cohesion = cohesion || p.cohesion_energy_density > 0;
      coeffs_[a * nm + b] = c;
    }
  bool velocity_dependent = false;
  for (const auto& c : coeffs_) velocity_dependent = velocity_dependent || c.restitution_velocity_scale > 0;
  if (velocity_dependent && impl_->beta_table_e.empty()) {
    for (int k = 1; k <= 199; ++k) {
      const double e = k / 200.0;
      impl_->beta_table_e.push_back(e);
      impl_->beta_table_b.push_back(damping_for_restitution(e, settings_.restitution_model));
    }
  }
  impl_->select(settings_.rolling, cohesion);
  rolling_history_ = settings_.rolling == RollingModel::kElasticPlastic;
  if (rolling_history_) pair_rolling_.assign(pairs_.size(), Vec3::Zero());

  const double tr = rayleigh_time();
  if (settings_.timestep > 0) {
    dt_ = settings_.timestep;
    const double fraction = dt_ / tr;
    if (std::isfinite(tr) && fraction > settings_.max_rayleigh_fraction && !settings_.force_timestep) {
      std::ostringstream msg;
      msg << "time step " << dt_ << " s is " << 100 * fraction << " % of the Rayleigh time " << tr
          << " s, above the stable limit of " << 100 * settings_.max_rayleigh_fraction
          << " %; lower it or force it (settings.force_timestep)";
      throw SimulationError(msg.str());
    }
  } else {
    if (!std::isfinite(tr))
      throw SimulationError("cannot choose a time step: the system has no bodies or templates");
    dt_ = settings_.rayleigh_fraction * tr;
  }
  spring_dt_ = dt_;
  skin_ = skin();
  initialized_ = true;
  needs_rebuild_ = true;
}

// Places the members of body i; returns the largest squared displacement of one since the last
// neighbour-list build.
Displacements System::place_members(int i, const Mat3& r) {
  const int m0 = b_first_[i], m1 = m0 + b_count_[i];
  if (b_centred_[i]) {
    m_pos_[m0] = pos_[i];
    const Vec3 d = m_pos_[m0] - m_pos_at_build_[m0];
    Displacements moved;
    moved.add(d.x(), d.y(), d.z(), d.squaredNorm());
    return moved;
  }
  return dem::place_members(r, pos_[i], m1 - m0, &m_offset_[m0], &m_arm_[m0], &m_pos_[m0],
                            &m_pos_at_build_[m0]);
}

void System::update_members() {
  const int nb = num_bodies();
  parallel_region(settings_.threads, [&] {
#pragma omp for schedule(static)
    for (int i = 0; i < nb; ++i) place_members(i, rotation_of(i));
  });
}

System::Pair System::make_pair(int a, int b) const {
  Pair p;
  p.a = a;
  p.b = b;
  p.body_a = m_body_[a];
  p.body_b = m_body_[b];
  p.coeff = mat_[p.body_a] * materials_.size() + mat_[p.body_b];
  p.spheres = b_centred_[p.body_a] && b_centred_[p.body_b];
  const double ra = m_radius_[a], rb = m_radius_[b];
  p.radius_sum = ra + rb;
  return p;
}

// Puts the bodies in the order of a linear cell grid (the box's shortest side fastest, its longest
// slowest) and their members with them, so that bodies near in space are near in memory; the cell is the
// largest body's bounding diameter. Ids keep pointing at the same bodies; pairs and wall slots carry their
// histories along.
void System::sort_bodies() {
  const int nb = num_bodies();
  last_sort_step_ = step_count_;
  if (nb < 2) return;
  double cell = 0;
  for (const auto& t : templates_) cell = std::max(cell, 2 * t.bounding_radius);
  // The box of all bodies, for the cells, and that of the bodies in contact, for the cells' order.
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  Vec3 busy_lo = lo, busy_hi = hi;
  int busy = 0;
  for (int i = 0; i < nb; ++i) {
    lo = lo.cwiseMin(pos_[i]);
    hi = hi.cwiseMax(pos_[i]);
    if (b_contacts_[i] > 0) {
      busy_lo = busy_lo.cwiseMin(pos_[i]);
      busy_hi = busy_hi.cwiseMax(pos_[i]);
      ++busy;
    }
  }
  const Vec3 extent = hi - lo;
  auto dims_for = [&](double c) {
    return std::array<std::int64_t, 3>{static_cast<std::int64_t>(extent.x() / c) + 1,
                                       static_cast<std::int64_t>(extent.y() / c) + 1,
                                       static_cast<std::int64_t>(extent.z() / c) + 1};
  };
  auto dims = dims_for(cell);
  while (dims[0] * dims[1] * dims[2] > 8L * nb + 1000) {  // stray bodies: coarser cells
    cell *= 1.5;
    dims = dims_for(cell);
  }
  // The cells are numbered with the longest side of the box of the bodies in contact varying slowest.
  // The threads' force blocks are runs of this order, so they meet on planes across that side, the
  // smallest cuts: a bed is split into side-by-side halves, not a lower and an upper layer, and far
  // fewer body pairs straddle two blocks. The box is that of the bodies in contact, where most of a
  // step's work lies: while a bed forms under a cloud of falling bodies, the cloud makes the box of
  // all bodies tall, and a cut across its height put a thin bottom layer of the bed, costly with its
  // floor contacts, against the rest (one thread then waited for the other's cross pairs at the start
  // of most steps).
  const Vec3 busy_extent = busy >= 2 ? Vec3(busy_hi - busy_lo) : extent;
  std::array<int, 3> axes{0, 1, 2};  // fastest to slowest
  std::stable_sort(axes.begin(), axes.end(), [&](int a, int b) { return busy_extent[a] < busy_extent[b]; });
  std::vector<std::int64_t> key(nb);
  for (int i = 0; i < nb; ++i) {
    const Vec3 r = (pos_[i] - lo) / cell;
    std::array<std::int64_t, 3> c;
    for (int k = 0; k < 3; ++k) c[k] = std::min<std::int64_t>(dims[k] - 1, static_cast<std::int64_t>(r[k]));
    key[i] = (c[axes[2]] * dims[axes[1]] + c[axes[1]]) * dims[axes[0]] + c[axes[0]];
  }
  std::vector<int> order(nb);  // order[new slot] = old slot
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return key[a] < key[b]; });
  bool identity = true;
  for (int k = 0; k < nb && identity; ++k) identity = order[k] == k;
  if (identity) return;
  ++sorts_;

  // Members, body by body in the new order.
  const int nm = num_members();
  std::vector<int> member_order;  // member_order[new member] = old member
  member_order.reserve(nm);
  std::vector<int> new_slot(nb);
  for (int k = 0; k < nb; ++k) {
    new_slot[order[k]] = k;
    for (int m = b_first_[order[k]]; m < b_first_[order[k]] + b_count_[order[k]]; ++m)
      member_order.push_back(m);
  }
  std::vector<int> member_map(nm);  // old member -> new member
  for (int m = 0; m < nm; ++m) member_map[member_order[m]] = m;

  permute(id_, order);
  for (int k = 0; k < nb; ++k) slot_[id_[k]] = k;
  permute(pos_, order);
  permute(vel_, order);
  permute(angmom_, order);
  permute(force_, order);
  permute(torque_, order);
  permute(rolling_torque_, order);
  permute(omega_, order);
  permute(omega_norm_, order);
  permute(omega_axis_, order);
  permute(quat_, order);
  permute(mass_, order);
  permute(inertia_, order);
  permute(inv_inertia_, order);
  permute(tmpl_, order);
  permute(mat_, order);
  permute(b_count_, order);
  permute(b_contacts_, order);
  permute(b_wall_contacts_, order);
  permute(b_isotropic_, order);
  permute(b_symmetry_axis_, order);
  permute(b_centred_, order);
  permute(b_wall_mask_, order);
  permute(b_wall_slot_, order);  // the slots stay where they are until the list build lays them out
  for (int k = 0, first = 0; k < nb; ++k) {
    b_first_[k] = first;
    first += b_count_[k];
  }
  permute(m_body_, member_order);
  for (int& b : m_body_) b = new_slot[b];
  permute(m_radius_, member_order);
  permute(m_offset_, member_order);
  permute(m_pos_, member_order);
  permute(m_pos_at_build_, member_order);
  permute(m_arm_, member_order);
  // Pairs keep body(a) < body(b): a pair whose bodies swapped order swaps its members, and its history,
  // which is a's relative to b's, changes sign.
  for (size_t k = 0; k < pairs_.size(); ++k) {
    Pair& p = pairs_[k];
    int a = member_map[p.a], b = member_map[p.b];
    PairHistory h = p.history;
    if (m_body_[a] > m_body_[b]) {
      std::swap(a, b);
      h.shear = -h.shear;
      if (rolling_history_) pair_rolling_[k] = -pair_rolling_[k];
    }
    p = make_pair(a, b);
    p.history = h;
  }
}

namespace {

// v sized to n (filled with x for assign_with_room), with a quarter more room than asked where it has
// to grow: the arrays sized by the pair list grow a little at many builds of a forming bed, and a
// vector grown to the exact size (as resize and assign do) would be reallocated, copied and paged in
// anew at each of them.
template <class V>
void resize_with_room(V& v, std::size_t n) {
  if (n > v.capacity()) v.reserve(n + n / 4);
  v.resize(n);
}
template <class V, class T>
void assign_with_room(V& v, std::size_t n, const T& x) {
  if (n > v.capacity()) v.reserve(n + n / 4);
  v.assign(n, x);
}

}  // namespace

void System::build_force_blocks() {
  const int nb = num_bodies();
  const int ng = static_cast<int>(group_start_.size()) - 1;
  const int nblocks = std::max(1, settings_.threads);
  // Zero from here on: gather_bodies empties every sum it reads something from.
  if (body_sums_.size() != static_cast<size_t>(nb)) body_sums_.assign(static_cast<size_t>(nb), BodySums{});
  // Block boundaries at about equal shares of the work of a step: a body's listed pairs (as body a)
  // plus its members' integration and gather, and their wall contacts where a wall is near. The shares
  // only balance the threads; the results do not depend on them.
  constexpr double kMemberCost = 4.0, kWallMemberCost = 4.0;  // in listed pairs, measured on the bed
  std::vector<double> cost(static_cast<size_t>(nb));
  for (int i = 0; i < nb; ++i)
    cost[i] = b_count_[i] * (kMemberCost + (b_wall_mask_[i] != 0 ? kWallMemberCost : 0.0));
  for (int h = 0; h < ng; ++h) cost[group_bodies_[h][0]] += group_start_[h + 1] - group_start_[h];
  // The model is only a guess at the machine (a wall contact's cost against a pair's, the cache): where
  // the threads' blocks have been timed since the last balance, each block's bodies are weighed by what
  // a unit of its modelled cost took, so that the next blocks share the measured time.
  const bool timed = block_seconds_.size() == static_cast<size_t>(nblocks) && nblocks > 1 &&
                     block_body_.size() == static_cast<size_t>(nblocks) + 1 && block_body_.back() == nb &&
                     *std::min_element(block_seconds_.begin(), block_seconds_.end()) > 0;
  if (timed) {
    std::vector<double> rate(static_cast<size_t>(nblocks));
    for (int k = 0; k < nblocks; ++k) {
      const double modelled =
          std::accumulate(cost.begin() + block_body_[k], cost.begin() + block_body_[k + 1], 0.0);
      rate[k] = modelled > 0 ? block_seconds_[k] / modelled : 0.0;
    }
    const double mean_rate = std::accumulate(rate.begin(), rate.end(), 0.0) / nblocks;
    for (int k = 0; k < nblocks; ++k)
      for (int i = block_body_[k]; i < block_body_[k + 1]; ++i)
        cost[i] *= rate[k] > 0 ? rate[k] / mean_rate : 1.0;
  }
  block_seconds_.assign(static_cast<size_t>(nblocks), 0.0);
  balance_step_ = step_count_;
  ++block_draws_;
  const double total = std::accumulate(cost.begin(), cost.end(), 0.0);
  block_body_.assign(1, 0);
  block_group_.assign(1, 0);
  {
    double sum = 0;
    int i = 0, g = 0;
    for (int k = 1; k < nblocks; ++k) {
      const double target = total * k / nblocks;
      while (i < nb && sum + 0.5 * cost[i] < target) sum += cost[i++];
      while (g < ng && group_bodies_[g][0] < i) ++g;
      block_body_.push_back(i);
      block_group_.push_back(g);
    }
  }
  block_body_.push_back(nb);
  block_group_.push_back(ng);
  // Cross groups.
  assign_with_room(group_cross_, static_cast<size_t>(ng), char{0});
  cross_groups_.clear();
  for (int k = 0; k < nblocks; ++k)
    for (int h = block_group_[k]; h < block_group_[k + 1]; ++h) {
      if (group_bodies_[h][1] < block_body_[k + 1]) continue;
      group_cross_[h] = 1;
      cross_groups_.push_back(h);
    }
  // The cross groups by the block of their body b (ascending in each).
  cross_block_start_.assign(static_cast<size_t>(nblocks) + 1, 0);
  for (const int h : cross_groups_) ++cross_block_start_[Impl::block_of(*this, group_bodies_[h][1]) + 1];
  for (int k = 0; k < nblocks; ++k) cross_block_start_[k + 1] += cross_block_start_[k];
  resize_with_room(cross_by_block_, cross_groups_.size());
  {
    std::vector<int> next(cross_block_start_.begin(), cross_block_start_.end() - 1);
    for (const int h : cross_groups_) cross_by_block_[next[Impl::block_of(*this, group_bodies_[h][1])]++] = h;
  }
  // Their pairs' slots in pair_side_, consecutive in the order the threads compute them, so that each
  // thread writes one dense run and a block reads its bodies' sides from a few hundred lines, not from
  // an array as long as the list.
  assign_with_room(group_side_, static_cast<size_t>(ng), -1);
  int sides = 0;
  for (const int h : cross_by_block_) {
    group_side_[h] = sides;
    sides += group_start_[h + 1] - group_start_[h];
  }
  resize_with_room(pair_side_, static_cast<size_t>(sides));
  // Runs of lone sphere pairs with a constant restitution inside each block (the whole list of a bed of
  // spheres), which the contact loop walks pair by pair without looking at each group.
  resize_with_room(sphere_run_end_, static_cast<size_t>(ng));
  for (int k = 0; k < nblocks; ++k)
    for (int h = block_group_[k + 1] - 1; h >= block_group_[k]; --h) {
      const bool sphere =
          !group_cross_[h] && group_start_[h + 1] - group_start_[h] == 1 && group_lane_spheres_[h];
      sphere_run_end_[h] = !sphere ? h
                           : h + 1 < block_group_[k + 1] && sphere_run_end_[h + 1] > h + 1
                               ? sphere_run_end_[h + 1]
                               : h + 1;
    }
}

void System::rebuild() {
  const auto started = std::chrono::steady_clock::now();
  const std::int64_t sorts_before = sorts_;
  if (settings_.sort_every > 0 &&
      (last_sort_step_ < 0 || step_count_ - last_sort_step_ >= settings_.sort_every))
    sort_bodies();
  ++rebuilds_;
  const int nm = num_members();
  const int nb = num_bodies();
  // Cell list over the members' bounding box. Each lane of the loop keeps minima and maxima of its own,
  // which are exact and so combine to those of one pass in order, and no member waits on the one before
  // it (a pass that did was 3 ns a member, a sixth of a clump heap's serial list-build time).
  double rmax = 0;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  double lo_x = kInf, lo_y = kInf, lo_z = kInf, hi_x = -kInf, hi_y = -kInf, hi_z = -kInf;
  {
    const double* const position = nm > 0 ? m_pos_[0].data() : nullptr;  // x, y, z of each member
    const double* const radius = m_radius_.data();
#pragma omp simd reduction(max : rmax, hi_x, hi_y, hi_z) reduction(min : lo_x, lo_y, lo_z)
    for (int m = 0; m < nm; ++m) {
      const int v = 3 * m;
      const double x = position[v], y = position[v + 1], z = position[v + 2];
      rmax = std::max(rmax, radius[m]);
      lo_x = std::min(lo_x, x), lo_y = std::min(lo_y, y), lo_z = std::min(lo_z, z);
      hi_x = std::max(hi_x, x), hi_y = std::max(hi_y, y), hi_z = std::max(hi_z, z);
    }
  }
  const Vec3 lo(lo_x, lo_y, lo_z), hi(hi_x, hi_y, hi_z);
  // Members are stored body by body, so body(a) <= body(b) whenever a < b.
  auto key_less = [](const Pair& x, const Pair& y) {
    if (x.body_a != y.body_a) return x.body_a < y.body_a;
    if (x.body_b != y.body_b) return x.body_b < y.body_b;
    if (x.a != y.a) return x.a < y.a;
    return x.b < y.b;
  };
  // The histories are carried over by a sorted merge with the previous list (sorted as built, and kept
  // in order by a removal of bodies; only a re-sort of the bodies, made above, can change its order).
  if (sorts_ != sorts_before && !std::is_sorted(pairs_.begin(), pairs_.end(), key_less)) {
    // A counting sort by body a, then each body's few pairs by the rest of the key: the keys are
    // distinct, so the order is the one a comparison sort of the whole list gives, without its
    // comparisons of scattered pairs.
    std::vector<int> order(pairs_.size()), run_start(static_cast<size_t>(nb) + 1, 0);
    for (const Pair& p : pairs_) ++run_start[p.body_a + 1];
    for (int i = 0; i < nb; ++i) run_start[i + 1] += run_start[i];
    {
      std::vector<int> fill(run_start.begin(), run_start.end() - 1);
      for (size_t k = 0; k < pairs_.size(); ++k) order[fill[pairs_[k].body_a]++] = static_cast<int>(k);
    }
    for (int i = 0; i < nb; ++i)
      std::sort(order.begin() + run_start[i], order.begin() + run_start[i + 1],
                [&](int x, int y) { return key_less(pairs_[x], pairs_[y]); });
    // Into the spare list (the next build's buffer, emptied below): a copy of the list in fresh
    // memory was paged in anew at every re-sort, and cost more than the sort.
    resize_with_room(pairs_next_, pairs_.size());
    for (size_t k = 0; k < order.size(); ++k) pairs_next_[k] = pairs_[order[k]];
    std::swap(pairs_, pairs_next_);
    permute(pair_rolling_, order);  // the spring moments follow their pairs (empty for other laws)
  }
  // The new list is built in the buffers of the last build (kept for their capacity: a list of tens of
  // thousands of pairs, built every few dozen steps, would otherwise be allocated and paged in anew).
  PairList& fresh = pairs_next_;
  fresh.clear();
  group_start_.clear();
  group_bodies_.clear();
  group_lane_spheres_.clear();
  if (rolling_history_) pair_rolling_next_.clear();
  const int nw = num_walls();
  if (nm > 0) {
    double cell = 2 * rmax + skin_;
    Vec3 extent = hi - lo;
    auto dims_for = [&](double c) {
      return std::array<long, 3>{static_cast<long>(extent.x() / c) + 1, static_cast<long>(extent.y() / c) + 1,
                                 static_cast<long>(extent.z() / c) + 1};
    };
    auto dims = dims_for(cell);
    while (dims[0] * dims[1] * dims[2] > 4L * nm + 1000) {  // sparse or stray bodies: coarser cells
      cell *= 1.5;
      dims = dims_for(cell);
    }
    const long ncell = dims[0] * dims[1] * dims[2];
    std::vector<int>& cell_of = cell_of_;
    std::vector<int>& cell_start = cell_start_;
    std::vector<int>& sorted = cell_sorted_;
    cell_of.resize(static_cast<size_t>(nm));
    sorted.resize(static_cast<size_t>(nm));
    cell_start.assign(static_cast<size_t>(ncell) + 1, 0);
    parallel_region(settings_.threads, [&] {
#pragma omp for schedule(static)
      for (int m = 0; m < nm; ++m) {
        const Vec3 r = (m_pos_[m] - lo) / cell;
        const long cx = std::min<long>(dims[0] - 1, static_cast<long>(r.x()));
        const long cy = std::min<long>(dims[1] - 1, static_cast<long>(r.y()));
        const long cz = std::min<long>(dims[2] - 1, static_cast<long>(r.z()));
        cell_of[m] = static_cast<int>((cz * dims[1] + cy) * dims[0] + cx);
      }
    });
    for (int m = 0; m < nm; ++m) ++cell_start[cell_of[m] + 1];
    for (long c = 0; c < ncell; ++c) cell_start[c + 1] += cell_start[c];
    {
      std::vector<int> fill(cell_start.begin(), cell_start.end() - 1);
      for (int m = 0; m < nm; ++m) sorted[fill[cell_of[m]]++] = m;
    }
    const int nthreads = settings_.threads;
    std::vector<PairList>& per_thread = found_;
    per_thread.resize(static_cast<size_t>(nthreads));
    search_candidates_.resize(static_cast<size_t>(nthreads));
    search_finds_.resize(static_cast<size_t>(nthreads));
    found_groups_.resize(static_cast<size_t>(nthreads));
    std::vector<size_t> offset(static_cast<size_t>(nthreads) + 1, 0);
    std::vector<size_t> group_offset(static_cast<size_t>(nthreads) + 1, 0);
    const double skin = skin_;
    // The runs of bodies the threads search: those drawn from the last build's search times, else the
    // last build's force blocks, so that a thread writes about the part of the list its force pass will
    // walk. A re-sort of the bodies or a change in their number starts them from the blocks again.
    if (sorts_ != sorts_before || search_runs_.size() != static_cast<size_t>(nthreads) + 1 ||
        search_runs_.back() != nb)
      search_runs_.clear();
    const bool blocks_fit =
        block_body_.size() == static_cast<size_t>(nthreads) + 1 && block_body_.back() == nb;
    const std::vector<int> runs = !search_runs_.empty() ? search_runs_
                                  : blocks_fit          ? block_body_
                                                        : std::vector<int>{};
    // Each thread's search time, kept only when every run was searched by a thread of its own.
    std::vector<double> searched(static_cast<size_t>(nthreads), 0.0);
    // One pass per thread over a run of whole bodies: it finds their pairs, sorts each body's, carries
    // their histories over and finds their groups, so that the threads meet only to place their lists
    // one after the other. Every pair of a body starts at one of its members, and its members lie in
    // one thread's run: the list and its groups are those of one pass over all members.
    parallel_region(nthreads, [&] {
      const int t = omp_get_thread_num();
      // The team may have fewer threads than asked for (a region inside another team gets one): the
      // runs are cut for the threads that run, and no buffer left from an earlier build is gathered.
      const int team = omp_get_num_threads();
      const auto search_started = std::chrono::steady_clock::now();
      // Run k starts at body runs[k] where the runs were drawn for a team of this size (search_runs_);
      // else it starts at the first body whose members start at or after a k-th share of the members.
      const bool by_runs = runs.size() == static_cast<size_t>(team) + 1;
      const auto run_start = [&](int k) {
        if (k >= team) return nm;
        if (by_runs) return runs[k] < nb ? b_first_[runs[k]] : nm;
        const auto share = static_cast<int>(static_cast<std::int64_t>(nm) * k / team);
        const auto body = std::lower_bound(b_first_.begin(), b_first_.begin() + nb, share) - b_first_.begin();
        return body < nb ? b_first_[body] : nm;
      };
      const int m0 = run_start(t), m1 = run_start(t + 1);
      // The first thread's finds go straight into the list, the others' into a vector of each thread's
      // own (the buffer of the last build, for its capacity), merged in after them. Not into per_thread
      // itself: the threads' vectors lie side by side there, and a push_back into one writes its end
      // pointer into the cache line the other threads' push_backs write too.
      PairList& home = t == 0 ? fresh : per_thread[t];
      PairList out;
      out.swap(home);
      out.clear();
      // The candidates of the last member's cell and body: a clump's members lie next to each other
      // in storage and in space, so several in a row share them and the 27 cells are visited once.
      // Cells are numbered with x fastest, so the three cells of a row of the stencil are one run of
      // `sorted`: nine runs per member. Candidates and finds are kept without branching on them (about
      // half of each run are members of a's body or before it, in no order a predictor could learn).
      std::vector<int>& candidates = search_candidates_[t];
      std::vector<int>& finds = search_finds_[t];
      int ncand = 0;
      int cached_cell = -1, cached_body = -1;
      for (int a = m0; a < m1; ++a) {
        const int c = cell_of[a];
        const int ba = m_body_[a];
        if (c != cached_cell || ba != cached_body) {
          cached_cell = c, cached_body = ba;
          ncand = 0;
          const long cx = c % dims[0], cy = (c / dims[0]) % dims[1], cz = c / (dims[0] * dims[1]);
          const long x0 = std::max(0L, cx - 1), x1 = std::min(dims[0] - 1, cx + 1);
          // Members are stored body by body, so the partners of a (b > a, another body) are exactly
          // the members from the end of a's body on.
          const int first_partner = b_first_[ba] + b_count_[ba];
          for (long z = std::max(0L, cz - 1); z <= std::min(dims[2] - 1, cz + 1); ++z)
            for (long y = std::max(0L, cy - 1); y <= std::min(dims[1] - 1, cy + 1); ++y) {
              const long row = (z * dims[1] + y) * dims[0];
              const int k0 = cell_start[row + x0], k1 = cell_start[row + x1 + 1];
              if (candidates.size() < static_cast<size_t>(ncand + k1 - k0))
                candidates.resize(2 * static_cast<size_t>(ncand + k1 - k0));
              int* const put = candidates.data();
              for (int k = k0; k < k1; ++k) {
                const int b = sorted[k];
                put[ncand] = b;
                ncand += b >= first_partner;
              }
            }
          if (finds.size() < static_cast<size_t>(ncand)) finds.resize(static_cast<size_t>(ncand));
        }
        const Vec3 pa = m_pos_[a];
        const double ra = m_radius_[a];
        int nfound = 0;
        int* const found = finds.data();
        for (int q = 0; q < ncand; ++q) {
          const int b = candidates[q];
          const double reach = ra + m_radius_[b] + skin;
          found[nfound] = b;
          nfound += (pa - m_pos_[b]).squaredNorm() < reach * reach;
        }
        // In ascending b, the order a body's pairs are sorted in when it has one member (a sphere).
        std::sort(found, found + nfound);
        for (int i = 0; i < nfound; ++i) out.push_back(make_pair(a, found[i]));
      }
      // The finds are in member order, hence in body-a order; only each body's own pairs need sorting
      // (a clump's, found member by member).
      for (auto first = out.begin(); first != out.end();) {
        const int body = first->body_a;
        const auto last = std::find_if(first, out.end(), [body](const Pair& p) { return p.body_a != body; });
        if (!std::is_sorted(first, last, key_less)) std::sort(first, last, key_less);
        first = last;
      }
      out.swap(home);
      if (by_runs && team > 1)
        searched[t] =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - search_started).count();
#pragma omp barrier
#pragma omp single
      {
        offset[1] = fresh.size();
        for (int k = 1; k < team; ++k) offset[k + 1] = offset[k] + per_thread[k].size();
        // Keeps the first thread's finds in place; each thread writes the rest of its share below.
        resize_with_room(fresh, offset[team]);
        resize_with_room(pair_touch_, offset[team]);
        if (rolling_history_) assign_with_room(pair_rolling_next_, offset[team], Vec3::Zero());
      }
      // Each thread merges its finds with the previous list into place (the first one's are there).
      {
        const size_t q0 = offset[t], n = offset[t + 1] - q0;
        const Pair* const src = t == 0 ? fresh.data() : per_thread[t].data();
        Pair* const dst = fresh.data() + q0;
        // Into a vector of its own, swapped back after: as for the finds, a push_back into
        // found_groups_[t] would write its end pointer into the line the other threads' push_backs write.
        std::vector<GroupInfo> groups;
        groups.swap(found_groups_[t]);
        groups.clear();
        auto j = n > 0 ? std::lower_bound(pairs_.begin(), pairs_.end(), src[0], key_less) : pairs_.end();
        for (size_t q = 0; q < n; ++q) {
          Pair p = src[q];
          while (j != pairs_.end() && key_less(*j, p)) ++j;
          if (j != pairs_.end() && j->a == p.a && j->b == p.b) {
            p.history = j->history;
            if (rolling_history_) pair_rolling_next_[q0 + q] = pair_rolling_[j - pairs_.begin()];
          }
          // Whether the pair touched in the last evaluation, as far as its carried history tells, and
          // the groups (the pairs of one body pair; a run's first pair starts one, its body is new).
          pair_touch_[q0 + q] = p.history.impact_speed >= 0;
          if (q == 0 || p.body_a != dst[q - 1].body_a || p.body_b != dst[q - 1].body_b)
            groups.push_back(GroupInfo{static_cast<int>(q0 + q), p.body_a, p.body_b,
                                       p.spheres && !(coeffs_[p.coeff].restitution_velocity_scale > 0)});
          dst[q] = p;
        }
        groups.swap(found_groups_[t]);
      }
      // Candidate walls per body: the wall comes within the skin of the body's bounding sphere (the
      // geometry's own query, so an infinite plane is a candidate only for bodies near it).
      std::vector<WallHit> hits;
#pragma omp for schedule(static)
      for (int i = 0; i < nb; ++i) {
        std::uint64_t mask = 0;
        const double reach = templates_[tmpl_[i]].bounding_radius;
        for (int w = 0; w < nw; ++w) {
          const Wall& wall = walls_[w];
          hits.clear();
          wall.geometry().query(wall.to_local(pos_[i]), reach, skin_, hits);
          if (!hits.empty()) mask |= (std::uint64_t{1} << w);
        }
        b_wall_mask_[i] = mask;
      }
      // The groups, each thread's after the ones before it, copied by the thread that found them.
#pragma omp single
      {
        for (int k = 0; k < team; ++k) group_offset[k + 1] = group_offset[k] + found_groups_[k].size();
        resize_with_room(group_start_, group_offset[team] + 1);  // and the end, pushed after the region
        group_start_.resize(group_offset[team]);
        resize_with_room(group_bodies_, group_offset[team]);
        resize_with_room(group_lane_spheres_, group_offset[team]);
      }
      size_t h = group_offset[t];
      for (const GroupInfo& info : found_groups_[t]) {
        group_start_[h] = info.start;
        group_bodies_[h] = {info.body_a, info.body_b};
        group_lane_spheres_[h++] = static_cast<char>(info.lane_spheres);
      }
    });
    search_runs_ = redraw_search_runs(runs, searched, b_first_, nm);
  }
  std::swap(pairs_, pairs_next_);
  std::swap(pair_rolling_, pair_rolling_next_);
  resize_with_room(pair_geometry_, pairs_.size());
  // pair_stiffness_ is written for each touching pair of a group before it is read.
  resize_with_room(pair_stiffness_, pairs_.size());
  resize_with_room(pair_touch_, pairs_.size());
  group_start_.push_back(static_cast<int>(pairs_.size()));
  lay_out_wall_slots(sorts_ != sorts_before || bodies_removed_);
  bodies_removed_ = false;
  build_force_blocks();  // after the wall candidates, which weigh in the blocks' shares
  m_pos_at_build_ = m_pos_;
  wall_moved_ = 0;
  needs_rebuild_ = false;
  list_build_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
}

void System::lay_out_wall_slots(bool bodies_moved_in_storage) {
  const auto candidate = [&](int i) { return b_wall_mask_[i] != 0 || b_wall_contacts_[i] != 0; };
  const int nb = num_bodies();
  std::size_t needed = 0;
  for (int i = 0; i < nb; ++i)
    if (candidate(i)) needed += static_cast<std::size_t>(b_count_[i]) * kWallSlots;
  // Between re-sorts the table only grows: a new candidate gets a block at the end, and a body that
  // left keeps its (empty) block for when it comes back. Laying the table out anew in body order costs
  // a copy of every candidate's slots, which at a list build every few dozen steps of a clump heap
  // would cost more than it saves; it is done when the bodies were re-sorted, or when the blocks of
  // bodies gone from the walls make up more than half the table.
  if (!bodies_moved_in_storage && wall_slots_.size() <= 2 * needed + size_t{64} * kWallSlots) {
    for (int i = 0; i < nb; ++i)
      if (b_wall_slot_[i] < 0 && candidate(i)) {
        b_wall_slot_[i] = static_cast<int>(wall_slots_.size());
        wall_slots_.resize(wall_slots_.size() + static_cast<std::size_t>(b_count_[i]) * kWallSlots);
      }
    return;
  }
  std::vector<WallSlot>& next = wall_slots_next_;
  next.clear();
  next.reserve(needed);
  for (int i = 0; i < nb; ++i) {
    const int old = b_wall_slot_[i];
    if (!candidate(i)) {  // far from every wall, touching none: its slots are empty
      b_wall_slot_[i] = -1;
      continue;
    }
    const auto n = static_cast<std::ptrdiff_t>(b_count_[i]) * kWallSlots;
    b_wall_slot_[i] = static_cast<int>(next.size());
    if (old >= 0)
      next.insert(next.end(), wall_slots_.begin() + old, wall_slots_.begin() + old + n);
    else
      next.resize(next.size() + static_cast<std::size_t>(n));
  }
  std::swap(wall_slots_, next);
}

// Moves the block boundaries if the threads' timed blocks have drifted apart since the last balance
// (a bed that settles, a heap that forms: the work moves while the list lasts).
void System::rebalance() {
  const auto [lo, hi] = std::minmax_element(block_seconds_.begin(), block_seconds_.end());
  if (*lo > 0 && *hi > settings_.balance_tolerance * *lo) {
    build_force_blocks();  // restarts the timing
    return;
  }
  std::fill(block_seconds_.begin(), block_seconds_.end(), 0.0);
  balance_step_ = step_count_;
}

void System::store_spin(int i, const Vec3& omega) {
  omega_[i] = omega;
  // Once per body rather than once per contact: the rolling arm and torque need |omega| and its axis.
  omega_norm_[i] = omega.norm();
  omega_axis_[i] = omega_norm_[i] > 0 ? Vec3(omega / omega_norm_[i]) : Vec3::Zero();
}

void System::body_kinematics(int i, const Mat3& r) { store_spin(i, omega_with(i, r)); }

void System::resize_kinematics() {
  const size_t nb = pos_.size();
  omega_.resize(nb);
  omega_norm_.resize(nb);
  omega_axis_.resize(nb);
}

template <class BodyFunction>
void System::for_each_body_by_block(BodyFunction&& f) {
  const std::vector<int>& blocks = thread_blocks();
  const int nblocks = static_cast<int>(blocks.size()) - 1;
  parallel_region(settings_.threads, [&] {
#pragma omp for schedule(static)
    for (int k = 0; k < nblocks; ++k)
      for (int i = blocks[k]; i < blocks[k + 1]; ++i) f(i);
  });
}

// The forces of the state as it stands, for the opening half kick after a change made from outside
// (the first step, set_pose, add_body, remove_bodies). No time passes in this evaluation, so the contact
// springs (tangential and rolling) are wound over a zero step: they give the force of their present
// extension and are not wound on (dt() and the force fields still see the step). Wound with a full step,
// every contact would take an extra step's slip each time the caller touched the state, and the kick would
// use a force the state does not have.
void System::forces_at_rest_in_time() {
  spring_dt_ = 0;
  compute_forces();
  spring_dt_ = dt_;
}

void System::compute_forces(bool kinematics_ready) {
  if (!kinematics_ready) {
    resize_kinematics();
    for_each_body_by_block([this](int i) { body_kinematics(i, rotation_of(i)); });
  }
  impl_->force_kernel(*this, 0.0);  // needs the force blocks of the last list build
}

Displacements System::forces_then_advance(double h) {
  return impl_->force_kernel(*this, h);  // kinematics of this step are ready
}

void System::kick_body(int i, double h, const Mat3& r) {
  vel_[i] += force_[i] * (h / mass_[i]);
  angmom_[i] += torque_[i] * h;
  // Rolling resistance may stop a rotation but never reverse it within the step.
  const Vec3 tr = rolling_torque_[i];
  if (tr.squaredNorm() == 0) return;
  const Vec3 w = omega_with(i, r);
  if (w.squaredNorm() == 0) return;
  const Vec3 dw = b_isotropic_[i] ? Vec3(tr * (h * inv_inertia_[i].x()))
                                  : world_inverse_inertia_times(r, inv_inertia_[i], tr * h);
  angmom_[i] += tr * (h * rolling_stop_scale(w, dw));
}

void System::drift_body(int i, double h, const Mat3& r) {
  pos_[i] += vel_[i] * h;
  if (const int k = b_symmetry_axis_[i]; k >= 0) {
    symmetric_top_rotation(quat_[i], angmom_[i], inv_inertia_[i], k, r.col(k), h);
    return;
  }
  free_rotation(quat_[i], angmom_[i], inv_inertia_[i], h);
}

const std::vector<int>& System::thread_blocks() {
  const int nb = num_bodies();
  if (!block_body_.empty() && block_body_.back() == nb &&
      static_cast<int>(block_body_.size()) - 1 == std::max(1, settings_.threads))
    return block_body_;
  // Before the first list build (or after bodies came or went): equal shares of the bodies.
  const int nblocks = std::max(1, settings_.threads);
  fallback_blocks_.resize(static_cast<size_t>(nblocks) + 1);
  for (int k = 0; k <= nblocks; ++k)
    fallback_blocks_[k] = static_cast<int>(static_cast<std::int64_t>(nb) * k / nblocks);
  return fallback_blocks_;
}

void System::kick(double h) {
  for_each_body_by_block([&](int i) { kick_body(i, h, rotation_of(i)); });
}

// One pass per body for the closing half kick of the previous step (when `close_previous`) merged with this
// step's opening half kick, the drift, the angular velocity at the force evaluation and the member positions:
// each body's updates are those of separate passes, in the same order. Returns how far a member has
// moved at most since the last neighbour-list build.
Displacements System::advance_body(int i, double h, bool close_previous) {
  const Mat3 r_before = rotation_of(i);
  // The previous step's closing half kick and this step's opening one use the same forces, so they
  // are one full kick (leapfrog); the rolling-torque clamp then limits the full step's spin change.
  kick_body(i, close_previous ? h : 0.5 * h, r_before);
  drift_body(i, h, r_before);  // the kick does not turn the body: r_before is still its rotation
  const Mat3 r_after = rotation_of(i);
  body_kinematics(i, r_after);
  return place_members(i, r_after);
}

const Quat& System::orientation(int i) const {
  const int k = slot_[i];
  if (!settings_.sphere_orientation && plain_sphere(k))
    throw std::logic_error("orientation of body " + std::to_string(i) +
                           ": a plain sphere's orientation is not integrated (sphere_orientation is off)");
  return quat_[k];
}

SphereMotion System::sphere_motion() {
  Quat* const quat = settings_.sphere_orientation ? quat_.data() : nullptr;
  return SphereMotion{vel_.data(),           angmom_.data(),
                      pos_.data(),           omega_.data(),
                      omega_axis_.data(),    quat,
                      omega_norm_.data(),    force_.data(),
                      torque_.data(),        rolling_torque_.data(),
                      inv_inertia_.data(),   mass_.data(),
                      b_first_.data(),       m_pos_.data(),
                      m_pos_at_build_.data()};
}

Displacements System::advance_block(const SphereMotion& motion, int i0, int i1, double h,
                                    bool close_previous) {
  const double kick_h = close_previous ? h : 0.5 * h;
  Displacements moved;
  int run = i0;  // first body of the current run of plain spheres
  for (int i = i0; i < i1; ++i) {
    if (plain_sphere(i)) continue;
    if (run < i) moved.merge(advance_spheres(motion, run, i, kick_h, h));
    moved.merge(advance_body(i, h, close_previous));
    run = i + 1;
  }
  if (run < i1) moved.merge(advance_spheres(motion, run, i1, kick_h, h));
  return moved;
}

Displacements System::advance_bodies(double h, bool close_previous) {
  resize_kinematics();
  Displacements all;
  const std::vector<int>& blocks = thread_blocks();
  const int nblocks = static_cast<int>(blocks.size()) - 1;
  const SphereMotion motion = sphere_motion();
  parallel_region(settings_.threads, [&] {
    Displacements moved;
#pragma omp for schedule(static) nowait
    for (int k = 0; k < nblocks; ++k)
      moved.merge(advance_block(motion, blocks[k], blocks[k + 1], h, close_previous));
#pragma omp critical(demcal_advance_moved)
    all.merge(moved);
  });
  return all;
}

void System::check_state() const {
  const bool box = (settings_.domain_hi - settings_.domain_lo).minCoeff() > 0;
  for (int i = 0; i < num_bodies(); ++i) {
    const bool finite = pos_[i].allFinite() && vel_[i].allFinite() && angmom_[i].allFinite();
    const bool inside = !box || ((pos_[i].array() >= settings_.domain_lo.array()).all() &&
                                 (pos_[i].array() <= settings_.domain_hi.array()).all());
    if (finite && inside) continue;
    std::ostringstream msg;
    msg << (finite ? "body left the domain" : "non-finite state (the simulation blew up)") << ": body "
        << id_[i] << " (template '" << templates_[tmpl_[i]].name << "') at t = " << time_ << " s, step "
        << step_count_ << ", position " << fmt_vec(pos_[i]) << " m, velocity " << fmt_vec(vel_[i]) << " m/s";
    if (box) msg << "; domain " << fmt_vec(settings_.domain_lo) << " to " << fmt_vec(settings_.domain_hi);
    msg << "; time step " << dt_ << " s (" << 100 * dt_ / rayleigh_time() << " % of Rayleigh)";
    throw SimulationError(msg.str());
  }
}

void System::step(std::int64_t n) {
  if (!initialized_) initialize();
  if (needs_rebuild_) {
    update_members();
    rebuild();
    forces_at_rest_in_time();
  }
  const double h = dt_;
  // True when this step's advance (the previous step's closing half kick merged with this one's
  // opening half kick, the drift, the members) was already made at the end of the previous force pass.
  bool advanced = false;
  Displacements moved;
  for (std::int64_t s = 0; s < n; ++s) {
    if (!advanced) moved = advance_bodies(h, false);
    for (size_t w = 0; w < walls_.size(); ++w)
      if (walls_[w].is_moving()) wall_moved_ = std::max(wall_moved_, walls_[w].advance(h, wall_extent_[w]));
    // The list holds every pair within a skin of touching and the wall candidates every body within a
    // skin of a wall (see Displacements): it is built again before a pair or a member and a wall could
    // have closed that skin.
    if (needs_rebuild_ || moved.approach() > skin_ || moved.largest() + wall_moved_ > skin_) rebuild();
    const bool check = settings_.check_every > 0 && (step_count_ + 1) % settings_.check_every == 0;
    // The next step's advance follows the forces in the same pass unless the state is looked at first
    // (a check, or the end of this call), which needs the closing half kick alone.
    advanced = s + 1 < n && !check;
    if (advanced)
      moved = forces_then_advance(h);
    else
      compute_forces(true);
    if (settings_.threads > 1 && settings_.balance_every > 0 &&
        step_count_ - balance_step_ >= settings_.balance_every)
      rebalance();
    time_ += h;
    ++step_count_;
    if (!advanced) kick(0.5 * h);
    if (check) check_state();
  }
}

double System::translational_kinetic_energy() const {
  double e = 0;
  for (int i = 0; i < num_bodies(); ++i) e += 0.5 * mass_[i] * vel_[i].squaredNorm();
  return e;
}

double System::rotational_kinetic_energy() const {
  double e = 0;
  for (int i = 0; i < num_bodies(); ++i) e += 0.5 * slot_angular_velocity(i).dot(angmom_[i]);
  return e;
}

double System::gravitational_potential_energy() const {
  double e = 0;
  for (int i = 0; i < num_bodies(); ++i) e -= mass_[i] * settings_.gravity.dot(pos_[i]);
  return e;
}

}  // namespace demcal::dem
