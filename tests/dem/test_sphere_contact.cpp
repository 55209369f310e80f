// The lane forms of the sphere, member and wall contacts against their scalar forms: the same bits for every
// contact, in any lane of any batch, for every rolling and cohesion law. The engine's results for one and two
// threads rest on it, since a pair falls into a different batch when the force blocks change.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <random>
#include <utility>
#include <vector>

#include "dem/sphere_contact.hpp"

using namespace demcal::dem;

namespace {

// A contact history as the lanes meet it: fresh (three in ten), or springs within the Coulomb cap and
// springs far beyond it (sliding), with a rolling spring moment for the elastic-plastic law.
ContactHistory random_history(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1, 1), unit(0, 1);
  ContactHistory h;
  if (unit(rng) < 0.3) return h;
  const double scale = unit(rng) < 0.5 ? 1e-7 : 1e-3;
  h.shear = scale * Vec3(u(rng), u(rng), u(rng));
  const double rolling_scale = unit(rng) < 0.5 ? 1e-9 : 1e-4;
  h.rolling_torque = rolling_scale * Vec3(u(rng), u(rng), u(rng));
  h.impact_speed = unit(rng);
  return h;
}

// History h into lane l of any batch kind.
template <class Batch>
void put_history(Batch& b, int l, const ContactHistory& h) {
  b.shx[l] = h.shear.x(), b.shy[l] = h.shear.y(), b.shz[l] = h.shear.z();
  b.rtx[l] = h.rolling_torque.x(), b.rty[l] = h.rolling_torque.y(), b.rtz[l] = h.rolling_torque.z();
  b.impact[l] = h.impact_speed;
}

// Batches of every fill, from one lane to all of them, 300 in all: `make` draws a case, `put` sets a
// lane to it, `run` computes the batch, and `matches` computes the case's scalar form and says whether
// lane l holds its bits. Returns how many contacts were compared and how many differed.
template <class Batch, class Make, class Put, class Run, class Matches>
std::pair<int, int> compare_batches(Make make, Put put, Run run, Matches matches) {
  int contacts = 0, mismatches = 0;
  for (int round = 0; round < 300; ++round) {
    const int fill = 1 + round % Batch::kLanes;
    Batch batch{};
    std::vector<decltype(make())> cases;
    for (int l = 0; l < fill; ++l) {
      cases.push_back(make());
      put(batch, l, cases.back());
    }
    batch.count = fill;
    run(batch);
    for (int l = 0; l < fill; ++l) {
      ++contacts;
      mismatches += !matches(cases[l], batch, l);
    }
  }
  return {contacts, mismatches};
}

// One random touching sphere pair and its history, in the scalar form's terms.
struct Case {
  Vec3 d;
  double d2;
  SpherePair pair;
  ContactHistory history;
  int coeff;
  double radius_a, mass_a, mass_b;  // what the lanes take in place of R* and the reduced mass
};

std::vector<PairCoefficients> coefficient_table() {
  std::vector<PairCoefficients> t(2);
  for (int k = 0; k < 2; ++k) {
    PairCoefficients& c = t[k];
    c.youngs_eff = k == 0 ? 2.7e6 : 1.1e8;
    c.shear_eff = c.youngs_eff / 2.6;
    c.restitution = k == 0 ? 0.21 : 0.6;
    c.damping_beta = k == 0 ? 0.44 : 0.16;
    c.static_friction = k == 0 ? 0.24 : 0.5;
    c.rolling_friction = k == 0 ? 0.03 : 0.1;
    c.cohesion_energy_density = k == 0 ? 0 : 3e3;
    c.normal_damping_factor = 2 * std::sqrt(5.0 / 6.0) * std::sqrt(2 * c.youngs_eff);
    c.tangential_damping_factor = 2 * std::sqrt(5.0 / 6.0) * c.damping_beta * std::sqrt(8 * c.shear_eff);
  }
  return t;
}

Case random_case(std::mt19937_64& rng, const std::vector<PairCoefficients>& table) {
  std::uniform_real_distribution<double> u(-1, 1), unit(0, 1);
  Case c;
  const double ra = 5e-4 + 1e-3 * unit(rng), rb = 5e-4 + 1e-3 * unit(rng);
  const Vec3 dir = Vec3(u(rng), u(rng), u(rng)).normalized();
  const int kind = static_cast<int>(8 * unit(rng));
  // Mostly ordinary overlaps; now and then coincident centres or a graze.
  const double depth = kind == 0 ? ra + rb : (kind == 1 ? 1e-12 : 0.05 * (ra + rb) * unit(rng));
  c.d = dir * (ra + rb - depth);
  c.d2 = c.d.squaredNorm();
  c.coeff = unit(rng) < 0.5 ? 0 : 1;
  SpherePair& p = c.pair;
  p.velocity_difference = 0.5 * Vec3(u(rng), u(rng), u(rng));
  const bool spin_a = kind != 2, spin_b = kind != 3;
  p.omega_a = spin_a ? Vec3(50 * Vec3(u(rng), u(rng), u(rng))) : Vec3::Zero();
  p.omega_b = spin_b ? Vec3(50 * Vec3(u(rng), u(rng), u(rng))) : Vec3::Zero();
  p.spin_a = p.omega_a.norm();
  p.spin_b = p.omega_b.norm();
  p.axis_a = spin_a ? Vec3(p.omega_a / p.spin_a) : Vec3::Zero();
  p.axis_b = spin_b ? Vec3(p.omega_b / p.spin_b) : Vec3::Zero();
  p.radius_sum = ra + rb;
  p.radius_b = rb;
  c.radius_a = ra;
  c.mass_a = 1e-6 * (0.5 + unit(rng)), c.mass_b = 1e-6 * (0.5 + unit(rng));
  p.mass_eff = c.mass_a * c.mass_b / (c.mass_a + c.mass_b);
  p.coeffs = &table[c.coeff];
  // Fresh contacts, springs within the Coulomb cap and springs far beyond it (sliding).
  c.history = random_history(rng);
  return c;
}

// With two-double packets (SSE2, the default build) Eigen's scalar path has the operation order the
// lanes follow, and the two agree to the bit; with wider packets Eigen sums some dot products in
// another order, and they agree to rounding.
constexpr bool kEigenOrder = Eigen::internal::packet_traits<double>::size == 2;
bool same_bits(double a, double b) {
  if (kEigenOrder) return std::memcmp(&a, &b, sizeof a) == 0;
  return std::abs(a - b) <= 1e-9 * std::max({std::abs(a), std::abs(b), 1e-300});
}
bool same_bits(const Vec3& a, const Vec3& b) {
  return same_bits(a.x(), b.x()) && same_bits(a.y(), b.y()) && same_bits(a.z(), b.z());
}

// Whether lane l of a computed batch holds what the scalar form gave (sides a and b, history h).
template <class Batch>
bool lane_matches(const ContactSide& a, const ContactSide& b, const ContactHistory& h, const Batch& batch,
                  int l) {
  return same_bits(a.force, Vec3(batch.fx[l], batch.fy[l], batch.fz[l])) &&
         same_bits(a.torque, Vec3(batch.tax[l], batch.tay[l], batch.taz[l])) &&
         same_bits(a.rolling, Vec3(batch.rax[l], batch.ray[l], batch.raz[l])) &&
         same_bits(b.torque, Vec3(batch.tbx[l], batch.tby[l], batch.tbz[l])) &&
         same_bits(b.rolling, Vec3(batch.rbx[l], batch.rby[l], batch.rbz[l])) &&
         same_bits(h.shear, Vec3(batch.shx[l], batch.shy[l], batch.shz[l])) &&
         same_bits(h.rolling_torque, Vec3(batch.rtx[l], batch.rty[l], batch.rtz[l])) &&
         same_bits(h.impact_speed, batch.impact[l]);
}

void put(SphereContactBatch& b, int l, const Case& c) {
  const SpherePair& p = c.pair;
  b.coeff[l] = c.coeff;
  b.dx[l] = c.d.x(), b.dy[l] = c.d.y(), b.dz[l] = c.d.z(), b.d2[l] = c.d2;
  b.radius_sum[l] = p.radius_sum, b.radius_a[l] = c.radius_a, b.radius_b[l] = p.radius_b;
  b.mass_a[l] = c.mass_a, b.mass_b[l] = c.mass_b;
  b.dvx[l] = p.velocity_difference.x(), b.dvy[l] = p.velocity_difference.y(),
  b.dvz[l] = p.velocity_difference.z();
  b.wax[l] = p.omega_a.x(), b.way[l] = p.omega_a.y(), b.waz[l] = p.omega_a.z();
  b.wbx[l] = p.omega_b.x(), b.wby[l] = p.omega_b.y(), b.wbz[l] = p.omega_b.z();
  b.axx[l] = p.axis_a.x(), b.axy[l] = p.axis_a.y(), b.axz[l] = p.axis_a.z();
  b.bxx[l] = p.axis_b.x(), b.bxy[l] = p.axis_b.y(), b.bxz[l] = p.axis_b.z();
  b.spin_a[l] = p.spin_a, b.spin_b[l] = p.spin_b;
  put_history(b, l, c.history);
}

template <class Rolling, class Cohesion>
void check_law(RollingArm arm_mode) {
  using Law = ContactLaw<HertzNormal, MindlinHistoryTangential, Rolling, Cohesion>;
  const auto table = coefficient_table();
  std::mt19937_64 rng(20261219);
  const double dt = 1e-6;
  int sliding = 0;
  const auto [contacts, mismatches] = compare_batches<SphereContactBatch>(
      [&] { return random_case(rng, table); }, put,
      [&](SphereContactBatch& batch) {
        sphere_contact_lanes<Rolling, Cohesion>(batch, table.data(), dt, arm_mode == RollingArm::kAcrossSpin);
      },
      [&](Case& c, const SphereContactBatch& batch, int l) {
        SphereOverlap g;
        overlap_geometry(c.d, c.d2, c.pair.radius_sum, c.radius_a * c.pair.radius_b / c.pair.radius_sum, g);
        ContactSide a, b;
        const double shear_before = c.history.shear.norm();
        sphere_sides<Law>(
            c.pair, g, dt, arm_mode, c.history, [](double) { return 0.0; }, a, b);
        sliding += c.history.shear.norm() < shear_before;
        return lane_matches(a, b, c.history, batch, l);
      });
  CHECK(mismatches == 0);
  CHECK(contacts > 1000);
  CHECK(sliding > contacts / 10);  // the Coulomb cap was exercised, not only the sticking branch
}

}  // namespace

TEST_CASE("sphere contact lanes give the scalar law's bits", "[contact][lanes]") {
  const auto arm = GENERATE(RollingArm::kAcrossSpin, RollingArm::kCentreOfMass);
  SECTION("no rolling resistance") {
    check_law<NoRolling, NoCohesion>(arm);
    check_law<NoRolling, LinearCohesion>(arm);
  }
  SECTION("constant directional torque") {
    check_law<ConstantDirectionalTorqueRolling, NoCohesion>(arm);
    check_law<ConstantDirectionalTorqueRolling, LinearCohesion>(arm);
  }
  SECTION("elastic-plastic spring") {
    check_law<ElasticPlasticRolling, NoCohesion>(arm);
    check_law<ElasticPlasticRolling, LinearCohesion>(arm);
  }
}

namespace {

// One random touching member pair of two clumps, in the scalar form's terms.
struct MemberCase {
  SphereOverlap g;
  MemberPair pair;
  ContactHistory history;
  int coeff;
};

MemberCase random_member_case(std::mt19937_64& rng, const std::vector<PairCoefficients>& table) {
  std::uniform_real_distribution<double> u(-1, 1), unit(0, 1);
  MemberCase c;
  const double ra = 3e-4 + 1e-3 * unit(rng), rb = 3e-4 + 1e-3 * unit(rng);
  const Vec3 dir = Vec3(u(rng), u(rng), u(rng)).normalized();
  const double depth = 0.05 * (ra + rb) * unit(rng);
  const Vec3 member_b = 0.05 * Vec3(u(rng), u(rng), u(rng));
  const Vec3 d = dir * (ra + rb - depth);
  overlap_geometry(d, d.squaredNorm(), ra + rb, ra * rb / (ra + rb), c.g);
  c.coeff = unit(rng) < 0.5 ? 0 : 1;
  MemberPair& p = c.pair;
  const int kind = static_cast<int>(6 * unit(rng));
  p.member_b = member_b;
  p.centre_a = member_b + d + 5e-3 * Vec3(u(rng), u(rng), u(rng));
  p.centre_b = member_b + 5e-3 * Vec3(u(rng), u(rng), u(rng));
  p.vel_a = 0.5 * Vec3(u(rng), u(rng), u(rng));
  p.vel_b = 0.5 * Vec3(u(rng), u(rng), u(rng));
  p.omega_a = kind == 1 ? Vec3::Zero() : Vec3(50 * Vec3(u(rng), u(rng), u(rng)));
  p.omega_b = kind == 2 ? Vec3::Zero() : Vec3(50 * Vec3(u(rng), u(rng), u(rng)));
  p.spin_a = p.omega_a.norm();
  p.spin_b = p.omega_b.norm();
  p.axis_a = p.spin_a > 0 ? Vec3(p.omega_a / p.spin_a) : Vec3::Zero();
  p.axis_b = p.spin_b > 0 ? Vec3(p.omega_b / p.spin_b) : Vec3::Zero();
  p.radius_b = rb;
  p.mass_eff = 1e-5 * (0.5 + unit(rng)) * (kind == 3 ? 0.25 : 1.0);  // a stiffness share
  p.coeffs = &table[c.coeff];
  c.history = random_history(rng);
  return c;
}

void put_member(MemberContactBatch& b, int l, const MemberCase& c) {
  const MemberPair& p = c.pair;
  b.coeff[l] = c.coeff;
  b.nx[l] = c.g.normal.x(), b.ny[l] = c.g.normal.y(), b.nz[l] = c.g.normal.z();
  b.overlap[l] = c.g.overlap, b.radius_eff[l] = c.g.radius_eff, b.sqrt_rd[l] = c.g.sqrt_rd;
  b.mbx[l] = p.member_b.x(), b.mby[l] = p.member_b.y(), b.mbz[l] = p.member_b.z();
  b.radius_b[l] = p.radius_b, b.mass_eff[l] = p.mass_eff;
  b.cax[l] = p.centre_a.x(), b.cay[l] = p.centre_a.y(), b.caz[l] = p.centre_a.z();
  b.cbx[l] = p.centre_b.x(), b.cby[l] = p.centre_b.y(), b.cbz[l] = p.centre_b.z();
  b.vax[l] = p.vel_a.x(), b.vay[l] = p.vel_a.y(), b.vaz[l] = p.vel_a.z();
  b.vbx[l] = p.vel_b.x(), b.vby[l] = p.vel_b.y(), b.vbz[l] = p.vel_b.z();
  b.wax[l] = p.omega_a.x(), b.way[l] = p.omega_a.y(), b.waz[l] = p.omega_a.z();
  b.wbx[l] = p.omega_b.x(), b.wby[l] = p.omega_b.y(), b.wbz[l] = p.omega_b.z();
  b.axx[l] = p.axis_a.x(), b.axy[l] = p.axis_a.y(), b.axz[l] = p.axis_a.z();
  b.bxx[l] = p.axis_b.x(), b.bxy[l] = p.axis_b.y(), b.bxz[l] = p.axis_b.z();
  b.spin_a[l] = p.spin_a, b.spin_b[l] = p.spin_b;
  put_history(b, l, c.history);
}

template <class Rolling, class Cohesion>
void check_member_law(RollingArm arm_mode) {
  using Law = ContactLaw<HertzNormal, MindlinHistoryTangential, Rolling, Cohesion>;
  const auto table = coefficient_table();
  std::mt19937_64 rng(1219);
  const double dt = 1e-6;
  const auto [contacts, mismatches] = compare_batches<MemberContactBatch>(
      [&] { return random_member_case(rng, table); }, put_member,
      [&](MemberContactBatch& batch) {
        member_contact_lanes<Rolling, Cohesion>(batch, table.data(), dt, arm_mode == RollingArm::kAcrossSpin);
      },
      [&](MemberCase& c, const MemberContactBatch& batch, int l) {
        ContactSide a, b;
        member_sides<Law>(
            c.pair, c.g, dt, arm_mode, c.history, [](double) { return 0.0; }, a, b);
        return lane_matches(a, b, c.history, batch, l);
      });
  CHECK(mismatches == 0);
  CHECK(contacts > 1000);
}

}  // namespace

TEST_CASE("member contact lanes give the scalar law's bits", "[contact][lanes]") {
  const auto arm = GENERATE(RollingArm::kAcrossSpin, RollingArm::kCentreOfMass);
  check_member_law<NoRolling, NoCohesion>(arm);
  check_member_law<NoRolling, LinearCohesion>(arm);
  check_member_law<ConstantDirectionalTorqueRolling, NoCohesion>(arm);
  check_member_law<ConstantDirectionalTorqueRolling, LinearCohesion>(arm);
  check_member_law<ElasticPlasticRolling, NoCohesion>(arm);
  check_member_law<ElasticPlasticRolling, LinearCohesion>(arm);
}

namespace {

// One random member touching a wall, in the scalar form's terms.
struct WallCase {
  SphereOverlap g;
  WallPair pair;
  ContactHistory history;
  int coeff;
};

WallCase random_wall_case(std::mt19937_64& rng, const std::vector<PairCoefficients>& table) {
  std::uniform_real_distribution<double> u(-1, 1), unit(0, 1);
  WallCase c;
  const double r = 3e-4 + 1e-3 * unit(rng);
  c.g.normal = Vec3(u(rng), u(rng), u(rng)).normalized();
  c.g.overlap = 0.05 * r * unit(rng);
  c.g.radius_eff = r;
  c.g.sqrt_rd = std::sqrt(r * c.g.overlap);
  c.coeff = unit(rng) < 0.5 ? 0 : 1;
  WallPair& p = c.pair;
  const int kind = static_cast<int>(6 * unit(rng));
  p.arm = -(r - 0.5 * c.g.overlap) * c.g.normal +
          (kind == 4 ? Vec3::Zero() : Vec3(5e-3 * Vec3(u(rng), u(rng), u(rng))));
  p.vel = 0.5 * Vec3(u(rng), u(rng), u(rng));
  p.omega = kind == 1 ? Vec3::Zero() : Vec3(50 * Vec3(u(rng), u(rng), u(rng)));
  p.spin = p.omega.norm();
  p.axis = p.spin > 0 ? Vec3(p.omega / p.spin) : Vec3::Zero();
  // A wall standing still (most), translating, or turning.
  p.wall_velocity = kind == 2 ? Vec3(0.1 * Vec3(u(rng), u(rng), u(rng))) : Vec3::Zero();
  p.wall_omega = kind == 3 ? Vec3(2 * Vec3(u(rng), u(rng), u(rng))) : Vec3::Zero();
  p.mass_eff = 1e-5 * (0.5 + unit(rng)) * (kind == 5 ? 0.25 : 1.0);  // a stiffness share
  p.coeffs = &table[c.coeff];
  c.history = random_history(rng);
  return c;
}

void put_wall(WallContactBatch& b, int l, const WallCase& c) {
  const WallPair& p = c.pair;
  b.coeff[l] = c.coeff;
  b.nx[l] = c.g.normal.x(), b.ny[l] = c.g.normal.y(), b.nz[l] = c.g.normal.z();
  b.overlap[l] = c.g.overlap, b.sqrt_rd[l] = c.g.sqrt_rd, b.radius_eff[l] = c.g.radius_eff;
  b.mass_eff[l] = p.mass_eff;
  b.rx[l] = p.arm.x(), b.ry[l] = p.arm.y(), b.rz[l] = p.arm.z();
  b.vax[l] = p.vel.x(), b.vay[l] = p.vel.y(), b.vaz[l] = p.vel.z();
  b.vwx[l] = p.wall_velocity.x(), b.vwy[l] = p.wall_velocity.y(), b.vwz[l] = p.wall_velocity.z();
  b.wax[l] = p.omega.x(), b.way[l] = p.omega.y(), b.waz[l] = p.omega.z();
  b.wbx[l] = p.wall_omega.x(), b.wby[l] = p.wall_omega.y(), b.wbz[l] = p.wall_omega.z();
  b.axx[l] = p.axis.x(), b.axy[l] = p.axis.y(), b.axz[l] = p.axis.z(), b.spin_a[l] = p.spin;
  put_history(b, l, c.history);
}

template <class Rolling, class Cohesion>
void check_wall_law(RollingArm arm_mode) {
  using Law = ContactLaw<HertzNormal, MindlinHistoryTangential, Rolling, Cohesion>;
  const auto table = coefficient_table();
  std::mt19937_64 rng(1222);
  const double dt = 1e-6;
  int sliding = 0;
  const auto [contacts, mismatches] = compare_batches<WallContactBatch>(
      [&] { return random_wall_case(rng, table); }, put_wall,
      [&](WallContactBatch& batch) {
        wall_contact_lanes<Rolling, Cohesion>(batch, table.data(), dt, arm_mode == RollingArm::kAcrossSpin);
      },
      [&](WallCase& c, const WallContactBatch& batch, int l) {
        ContactOutput out;
        const double shear_before = c.history.shear.norm();
        wall_side<Law>(
            c.pair, c.g, dt, arm_mode, c.history, [](double) { return 0.0; }, out);
        sliding += c.history.shear.norm() < shear_before;
        return same_bits(out.force_on_a, Vec3(batch.fx[l], batch.fy[l], batch.fz[l])) &&
               same_bits(out.rolling_torque_a, Vec3(batch.rax[l], batch.ray[l], batch.raz[l])) &&
               (!Law::has_elastic_rolling ||
                (same_bits(out.elastic_rolling_torque_a, Vec3(batch.erx[l], batch.ery[l], batch.erz[l])) &&
                 same_bits(c.history.rolling_torque, Vec3(batch.rtx[l], batch.rty[l], batch.rtz[l])))) &&
               same_bits(c.history.shear, Vec3(batch.shx[l], batch.shy[l], batch.shz[l])) &&
               same_bits(c.history.impact_speed, batch.impact[l]);
      });
  CHECK(mismatches == 0);
  CHECK(contacts > 1000);
  CHECK(sliding > contacts / 10);
}

}  // namespace

TEST_CASE("wall contact lanes give the scalar law's bits", "[contact][lanes]") {
  const auto arm = GENERATE(RollingArm::kAcrossSpin, RollingArm::kCentreOfMass);
  check_wall_law<NoRolling, NoCohesion>(arm);
  check_wall_law<NoRolling, LinearCohesion>(arm);
  check_wall_law<ConstantDirectionalTorqueRolling, NoCohesion>(arm);
  check_wall_law<ConstantDirectionalTorqueRolling, LinearCohesion>(arm);
  check_wall_law<ElasticPlasticRolling, NoCohesion>(arm);
  check_wall_law<ElasticPlasticRolling, LinearCohesion>(arm);
}
