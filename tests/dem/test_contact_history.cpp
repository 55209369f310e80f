// Contact springs through the whole engine: the elastic-plastic rolling spring between two spheres and
// the tangential spring of a sphere held on the floor by static friction are contact history, and they
// must survive the neighbour-list builds, re-sorts and wall-slot layouts that happen while the contact
// lasts.
#include <catch2/catch.hpp>
#include <cmath>

#include "dem/clump_template.hpp"
#include "dem/system.hpp"
#include "physics_fixtures.hpp"

using namespace demcal::dem;
using namespace demcal::dem::testing;

namespace {

constexpr double kRadius = 1e-3, kPress = 0.05, kRollingFriction = 0.05;

// Presses sphere 0 (at the origin) and sphere 1 (on +x) together with kPress and turns them the
// opposite ways about z with `torque`: they roll on each other without slip, which only the rolling
// spring resists.
class PressAndTurn : public BodyForceField {
 public:
  explicit PressAndTurn(double torque) : torque_(torque) {}
  void apply(int body, const System&, Vec3& force, Vec3& torque) const override {
    const double sign = body == 0 ? 1.0 : -1.0;
    force.x() += sign * kPress;
    torque.z() += sign * torque_;
  }

 private:
  double torque_;
};

double z_angle(const Quat& q) { return 2.0 * std::atan2(q.z(), q.w()); }

struct SpringRun {
  double max_angle = 0, final_angle = 0;
  std::int64_t rebuilds = 0;
};

// Relative rotation about z of the two spheres over `steps`, while both drift along y at `drift`
// (m/s): that changes nothing of the contact, but with a skin of 5 um it makes the engine build its
// list (and re-sort) anew every few dozen steps while the contact lasts (the two move as one, so only
// the rule for the wall candidates, a skin per member, calls for the builds).
// Every `pose_every` steps (0: never) both spheres are put back where they are with set_pose, as a rig
// that places bodies does, which also makes the engine build its list anew.
SpringRun roll_against_spring(double torque, int steps, double drift, int pose_every = 0) {
  PairProperties p;
  p.restitution = 0.3;
  p.static_friction = 0.5;
  p.rolling_friction = kRollingFriction;
  SystemSettings st;
  st.gravity = Vec3::Zero();
  st.rolling = RollingModel::kElasticPlastic;
  st.sort_every = 1;
  st.skin = 5e-6;
  System s(stem_steel_table(p), st);
  const int ball = s.add_template(sphere_template(kRadius, stem_material().density));
  // Start at the Hertz overlap of the pressing force, so that the normal contact starts at rest.
  const Material m = stem_material();
  const double e_eff = 1.0 / (2 * (1 - m.poisson_ratio * m.poisson_ratio) / m.youngs_modulus);
  const double r_eff = 0.5 * kRadius;
  const double overlap = std::pow(kPress / (4.0 / 3.0 * e_eff * std::sqrt(r_eff)), 2.0 / 3.0);
  s.add_body(ball, 0, Vec3(0, 0, 0), Quat::Identity(), Vec3(0, drift, 0));
  s.add_body(ball, 0, Vec3(2 * kRadius - overlap, 0, 0), Quat::Identity(), Vec3(0, drift, 0));
  s.add_force_field(std::make_shared<PressAndTurn>(torque));
  SpringRun out;
  for (int k = 1; k <= steps; ++k) {
    s.step();
    if (pose_every > 0 && k % pose_every == 0)
      for (int i = 0; i < 2; ++i) s.set_pose(i, s.position(i), s.orientation(i));
    const double angle = z_angle(s.orientation(0)) - z_angle(s.orientation(1));
    out.max_angle = std::max(out.max_angle, angle);
    out.final_angle = angle;
  }
  out.rebuilds = s.neighbor_rebuilds();
  return out;
}

}  // namespace

TEST_CASE("an elastic-plastic rolling spring holds a torque below its limit across list builds",
          "[dem][rolling][history]") {
  // The spring: k_r = k_t R*^2 with k_t = 8 G* sqrt(R* delta), capped at mu_r Fn R*. A torque T on each
  // sphere winds the relative angle theta up as theta'' = 2 (T - k_r theta) / I: undamped, it swings
  // between 0 and 2 T / k_r.
  const Material m = stem_material();
  const double g_eff = 1.0 / (2 * (2 - m.poisson_ratio) / m.shear_modulus);
  const double e_eff = 1.0 / (2 * (1 - m.poisson_ratio * m.poisson_ratio) / m.youngs_modulus);
  const double r_eff = 0.5 * kRadius;
  const double overlap = std::pow(kPress / (4.0 / 3.0 * e_eff * std::sqrt(r_eff)), 2.0 / 3.0);
  const double k_roll = 8.0 * g_eff * std::sqrt(r_eff * overlap) * r_eff * r_eff;
  const double cap = kRollingFriction * kPress * r_eff;
  const double torque = 0.5 * cap;

  const SpringRun undisturbed = roll_against_spring(torque, 3000, 0.0);
  const SpringRun rebuilt = roll_against_spring(torque, 3000, 0.05);
  INFO("max angle " << undisturbed.max_angle << " rad, theory " << 2 * torque / k_roll);
  CHECK(undisturbed.max_angle == Approx(2 * torque / k_roll).epsilon(0.03));
  CHECK(undisturbed.final_angle <= undisturbed.max_angle);
  CHECK(undisturbed.final_angle >= 0);
  // About 150 list builds in the second run; a spring that lost its moment at a build would restart
  // from zero at the angle reached and wind on, about T / k_r further each time.
  INFO("list builds " << undisturbed.rebuilds << " and " << rebuilt.rebuilds);
  CHECK(rebuilt.rebuilds > undisturbed.rebuilds + 100);
  CHECK(rebuilt.max_angle == Approx(undisturbed.max_angle).epsilon(1e-6));
  CHECK(rebuilt.final_angle == Approx(undisturbed.final_angle).margin(1e-6 * undisturbed.max_angle));
  // Putting the bodies back where they are changes nothing either: the forces evaluated for the
  // next step's opening half kick do not wind the springs again (a wound spring would creep, as above).
  const SpringRun posed = roll_against_spring(torque, 3000, 0.0, 37);
  CHECK(posed.rebuilds > undisturbed.rebuilds + 70);
  CHECK(posed.max_angle == Approx(undisturbed.max_angle).epsilon(1e-6));
  CHECK(posed.final_angle == Approx(undisturbed.final_angle).margin(1e-6 * undisturbed.max_angle));
}

namespace {

struct HeldSphere {
  double shift = 0;  // how far the held sphere's contact point has moved along x
  std::int64_t sorts = 0;
};

// A sphere on the floor pushed along x by `push` at its centre, with the torque that cancels the push's
// turning about the contact (so that only the floor's static friction holds it; rolling resistance
// keeps it from rolling off in the free rolling mode). It starts at the overlap of its weight.
// With `passers`, a file of six spheres rolls along the floor past it at 1 m/s, 5 mm to the side: they
// never touch it, but each one that passes changes the bodies' storage order, so the engine re-sorts
// them and lays the wall slots out anew while the held sphere's floor contact lasts.
HeldSphere hold_on_floor(double push, double start_overlap, bool passers, int steps) {
  PairProperties p;
  p.restitution = 0.3;
  p.static_friction = 0.5;
  p.rolling_friction = 0.05;
  SystemSettings st;
  st.sort_every = 1;
  System s(stem_steel_table(p), st);
  add_floor(s);
  const int ball = s.add_template(sphere_template(kRadius, stem_material().density));
  const int held = s.add_body(ball, 0, Vec3(0, 0, kRadius - start_overlap));
  if (passers)
    for (int k = 0; k < 6; ++k)
      s.add_body(ball, 0, Vec3(-0.005 - 0.004 * k, 0.005, kRadius), Quat::Identity(), Vec3(1, 0, 0),
                 Vec3(0, 1.0 / kRadius, 0));
  struct Push : BodyForceField {
    double f;
    int body;
    void apply(int b, const System&, Vec3& force, Vec3& torque) const override {
      if (b != body) return;
      force.x() += f;
      torque.y() -= f * kRadius;
    }
  };
  auto field = std::make_shared<Push>();
  field->f = push;
  field->body = held;
  s.add_force_field(field);
  s.step(steps);
  // The centre moves by the contact point's shift plus R times the turn about y (the free rolling mode,
  // which the rolling resistance only brakes).
  const Quat& q = s.orientation(held);
  const double turn = 2.0 * std::atan2(q.y(), q.w());
  return {s.position(held).x() - kRadius * turn, s.spatial_sorts()};
}

}  // namespace

TEST_CASE("static friction on a wall holds a sphere across re-sorts and wall-slot layouts",
          "[dem][friction][history]") {
  // Half the friction limit on the floor: the tangential spring k_t = 8 G* sqrt(R delta) stretches to
  // F / k_t and holds there; its swing about that, undamped by the spring, is damped by the contact.
  const double weight = stem_material().density * 4.0 / 3.0 * kPi * std::pow(kRadius, 3) * 9.81;
  const double push = 0.25 * weight;
  Material a = stem_material(), b = steel_material();
  a.complete_elastic_constants();
  b.complete_elastic_constants();
  const double g_eff =
      1.0 / ((2 - a.poisson_ratio) / a.shear_modulus + (2 - b.poisson_ratio) / b.shear_modulus);
  const double e_eff = 1.0 / ((1 - a.poisson_ratio * a.poisson_ratio) / a.youngs_modulus +
                              (1 - b.poisson_ratio * b.poisson_ratio) / b.youngs_modulus);
  const double overlap = std::pow(weight / (4.0 / 3.0 * e_eff * std::sqrt(kRadius)), 2.0 / 3.0);
  const double stretch = push / (8.0 * g_eff * std::sqrt(kRadius * overlap));
  const HeldSphere alone = hold_on_floor(push, overlap, false, 6000);
  const HeldSphere passed = hold_on_floor(push, overlap, true, 6000);
  INFO("shift " << alone.shift << " m, spring stretch " << stretch << " m");
  CHECK(alone.shift == Approx(stretch).epsilon(0.05));
  // The passing sphere changes the storage order of the bodies many times; the held sphere's contact
  // is its own, so it moves by the same bits (a history lost or misplaced would let it slip).
  CHECK(passed.sorts > alone.sorts + 5);
  CHECK(passed.shift == alone.shift);
}
