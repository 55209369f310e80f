// Head-on impacts against theory: restitution, Hertz contact duration, energy conservation.
#include <catch2/catch.hpp>
#include <cmath>

#include "dem/restitution.hpp"
#include "dem/timestep.hpp"
#include "physics_fixtures.hpp"

using namespace demcal::dem;
using namespace demcal::dem::testing;

namespace {

PairProperties frictionless(double e) {
  PairProperties p;
  p.restitution = e;
  p.static_friction = 0.0;
  p.rolling_friction = 0.0;
  return p;
}

// Runs until the sphere has left the floor again; returns rebound/approach speed and contact duration.
struct Impact {
  double ratio, duration;
};

Impact sphere_on_plane(double e, double speed, double timestep = 0) {
  SystemSettings st;
  st.gravity = Vec3::Zero();
  st.timestep = timestep;
  System s(stem_steel_table(frictionless(e)), st);
  add_floor(s);
  const double r = 1e-3;
  const int t = s.add_template(sphere_template(r, 615.0));
  s.add_body(t, 0, Vec3(0, 0, r + 2e-6), Quat::Identity(), Vec3(0, 0, -speed));
  double t_on = -1, t_off = -1;
  for (int i = 0; i < 200000 && t_off < 0; ++i) {
    s.step();
    if (s.contact_count(0) > 0 && t_on < 0) t_on = s.time();
    if (t_on >= 0 && s.contact_count(0) == 0) t_off = s.time();
  }
  REQUIRE(t_off > 0);
  return {s.velocity(0).z() / speed, t_off - t_on};
}

// Hertz contact duration of the 1 mm stem sphere on steel at `speed`.
double stem_on_steel_contact_time(double speed) {
  Material steel = steel_material();
  steel.complete_elastic_constants();
  const double ystar =
      1.0 / ((1 - 0.37 * 0.37) / stem_material().youngs_modulus + (1 - 0.09) / steel.youngs_modulus);
  const double m = 615.0 * 4.0 / 3.0 * kPi * 1e-9;
  return hertz_contact_time(m, 1e-3, ystar, speed);
}

}  // namespace

TEST_CASE("the exact Hertz damping map reproduces the restitution it was built for", "[dem][restitution]") {
  for (double e : {0.1, 0.3, 0.5, 0.7, 0.9}) {
    const double beta = damping_for_restitution(e, RestitutionModel::kExactHertz);
    CHECK(hertz_restitution_for_damping(beta) == Approx(e).epsilon(1e-4));
  }
  // The linear spring-dashpot formula is not the Hertz answer: it misses by far at low e.
  const double linear = damping_for_restitution(0.1, RestitutionModel::kLinearFormula);
  CHECK(hertz_restitution_for_damping(linear) > 0.2);
}

// Velocity Verlet is first order in the damping term, so restitution is exact only for a resolved
// contact: these impacts use 200 steps per Hertz contact time (the default 20 % of the Rayleigh time
// gives about 13 steps here and rebounds a few per cent low at small e).
TEST_CASE("sphere-plane impact rebounds with the set restitution", "[dem][impact]") {
  for (double e : {0.1, 0.3, 0.5, 0.7, 0.9}) {
    INFO("e = " << e);
    const Impact imp = sphere_on_plane(e, 1.0, stem_on_steel_contact_time(1.0) / 200);
    CHECK(imp.ratio == Approx(e).epsilon(0.01));
  }
}

TEST_CASE("sphere-sphere head-on impact rebounds with the set restitution", "[dem][impact]") {
  for (double e : {0.1, 0.3, 0.5, 0.7, 0.9}) {
    INFO("e = " << e);
    SystemSettings st;
    st.gravity = Vec3::Zero();
    st.timestep = stem_on_steel_contact_time(1.0) / 200;
    System s(stem_steel_table(frictionless(e)), st);
    const double r = 1e-3;
    const int small = s.add_template(sphere_template(r, 615.0));
    const int large = s.add_template(sphere_template(1.5 * r, 615.0));
    // Unequal spheres: the restitution of the relative velocity must still be e.
    s.add_body(small, 0, Vec3(-r - 1e-6, 0, 0), Quat::Identity(), Vec3(0.5, 0, 0));
    s.add_body(large, 0, Vec3(1.5 * r + 1e-6, 0, 0), Quat::Identity(), Vec3(-0.5, 0, 0));
    bool touched = false;
    for (int i = 0; i < 100000; ++i) {
      s.step();
      touched = touched || s.contact_count(0) > 0;
      if (touched && s.contact_count(0) == 0) break;
    }
    REQUIRE(touched);
    const double rel = s.velocity(1).x() - s.velocity(0).x();
    CHECK(rel / 1.0 == Approx(e).epsilon(0.01));
    // Momentum is conserved exactly by equal and opposite pair forces.
    const double p = s.mass(0) * s.velocity(0).x() + s.mass(1) * s.velocity(1).x();
    CHECK(std::abs(p - (s.mass(0) - s.mass(1)) * 0.5) < 1e-12 * s.mass(1));
  }
}

TEST_CASE("contact duration of a nearly elastic impact follows Hertz theory", "[dem][impact]") {
  const double speed = 0.5;
  const double theory = stem_on_steel_contact_time(speed);
  const Impact imp = sphere_on_plane(0.99, speed, theory / 300);
  CHECK(imp.duration == Approx(theory).epsilon(0.03));
}

TEST_CASE("elastic frictionless bouncing conserves energy over ten bounces", "[dem][energy]") {
  SystemSettings st;
  System s(stem_steel_table(frictionless(1.0)), st);
  add_floor(s);
  const double r = 1e-3;
  const int t = s.add_template(sphere_template(r, 615.0));
  s.add_body(t, 0, Vec3(0, 0, r + 5e-3));
  auto energy = [&] { return s.kinetic_energy() + s.gravitational_potential_energy(); };
  const double e0 = energy();
  int bounces = 0;
  bool in_contact = false;
  double worst = 0;
  while (bounces < 10 && s.time() < 5.0) {
    s.step();
    const bool now = s.contact_count(0) > 0;
    if (in_contact && !now) ++bounces;
    in_contact = now;
    if (!now) worst = std::max(worst, std::abs(energy() - e0) / e0);
  }
  REQUIRE(bounces == 10);
  CHECK(worst < 0.005);
}

TEST_CASE("a time step above the stable limit is refused unless forced", "[dem][timestep]") {
  SystemSettings st;
  System probe(stem_steel_table(frictionless(0.5)), st);
  const int t = probe.add_template(sphere_template(1e-3, 615.0));
  probe.add_body(t, 0, Vec3::Zero());
  const double tr = probe.rayleigh_time();
  CHECK(tr == Approx(kPi * 1e-3 * std::sqrt(615.0 / 10.43e6) / (0.1631 * 0.37 + 0.8766)));
  CHECK(probe.dt() == Approx(0.2 * tr));

  st.timestep = 0.8 * tr;
  System refused(stem_steel_table(frictionless(0.5)), st);
  refused.add_body(refused.add_template(sphere_template(1e-3, 615.0)), 0, Vec3::Zero());
  CHECK_THROWS_AS(refused.step(), SimulationError);

  st.force_timestep = true;
  System forced(stem_steel_table(frictionless(0.5)), st);
  forced.add_body(forced.add_template(sphere_template(1e-3, 615.0)), 0, Vec3::Zero());
  CHECK_NOTHROW(forced.step());
}

TEST_CASE("a blow-up or escape stops the run with a message that says where", "[dem][errors]") {
  SystemSettings st;
  st.domain_lo = Vec3(-0.01, -0.01, -0.01);
  st.domain_hi = Vec3(0.01, 0.01, 0.01);
  st.check_every = 1;
  System s(stem_steel_table(frictionless(0.5)), st);
  const int t = s.add_template(sphere_template(1e-3, 615.0));
  s.add_body(t, 0, Vec3::Zero(), Quat::Identity(), Vec3(100.0, 0, 0));
  try {
    s.step(1000);
    FAIL("no error");
  } catch (const SimulationError& e) {
    const std::string msg = e.what();
    CHECK(msg.find("left the domain") != std::string::npos);
    CHECK(msg.find("body 0") != std::string::npos);
  }
}

TEST_CASE("a sphere at rest on the floor presses on it with its weight, and on no other wall",
          "[dem][walls]") {
  PairProperties p = frictionless(0.3);
  p.static_friction = 0.5;
  SystemSettings st;
  System s(stem_steel_table(p), st);
  const int floor = add_floor(s);
  const int roof =
      s.add_wall(Wall("roof", std::make_shared<PlaneGeometry>(Vec3(0, 0, 0.05), Vec3(0, 0, -1)), 1));
  const double r = 1e-3;
  const int t = s.add_template(sphere_template(r, 615.0));
  s.add_body(t, 0, Vec3(0, 0, r + 1e-4));
  s.add_body(t, 0, Vec3(0.01, 0, r + 3e-4));
  s.step(40000);  // 0.4 s: long settled at e = 0.3
  const double weight = 2 * 615.0 * 4.0 / 3.0 * kPi * r * r * r * 9.81;
  CHECK(s.wall_force(floor).z() == Approx(-weight).epsilon(1e-6));
  CHECK(s.wall_force(floor).head<2>().norm() < 1e-9 * weight);
  CHECK(s.wall_force(roof).norm() == 0.0);
  CHECK_THROWS_AS(s.wall_force(2), std::out_of_range);
}

TEST_CASE("a spinning sphere landing on the floor moves alike whether its orientation is integrated or not",
          "[dem][integrator]") {
  // Friction and rolling resistance turn the spin into motion along the floor, so the check sees the
  // spin, the clamp and the contact history, not only a free flight.
  auto run = [](bool orientation) {
    SystemSettings st;
    st.sphere_orientation = orientation;
    PairProperties p = frictionless(0.5);
    p.static_friction = 0.5;
    p.rolling_friction = 0.05;
    System s(stem_steel_table(p), st);
    add_floor(s);
    const double r = 1e-3;
    const int t = s.add_template(sphere_template(r, 615.0));
    s.add_body(t, 0, Vec3(0, 0, r - 1e-6), Quat::Identity(), Vec3(0.1, 0, 0), Vec3(0, 100, 0));
    for (int i = 0; i < 2000; ++i) s.step();
    return std::make_pair(s.position(0), orientation ? s.orientation(0) : Quat::Identity());
  };
  const auto [with_pos, turned] = run(true);
  const auto [without_pos, unused] = run(false);
  CHECK(with_pos == without_pos);        // same bits: the orientation changes nothing of the motion
  CHECK(std::abs(with_pos.x()) > 1e-4);  // it moved along the floor
  CHECK(turned.angularDistance(Quat::Identity()) > 0.1);
  SystemSettings off;
  off.sphere_orientation = false;
  System s(stem_steel_table(frictionless(0.5)), off);
  s.add_body(s.add_template(sphere_template(1e-3, 615.0)), 0, Vec3::Zero());
  CHECK_THROWS_AS(s.orientation(0), std::logic_error);
}
