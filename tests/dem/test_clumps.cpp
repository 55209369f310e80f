// Rigid multi-sphere bodies against theory: flat landing restitution whatever the member count,
// rolling distance under constant-torque resistance, torque-free rotation, determinism across threads.
#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <memory>

#include "dem/stem_model.hpp"
#include "physics_fixtures.hpp"

using namespace demcal::dem;
using namespace demcal::dem::testing;

namespace {

// The scene of the pile tests (threads, spatial order): stems on a steel floor at e = 0.3, mu_s = 0.5,
// mu_r = 0.05, with the coarse 10 mm stem as template kPileStem; the test adds the bodies.
constexpr int kPileStem = 0;
std::unique_ptr<System> pile_on_floor(const SystemSettings& st) {
  PairProperties p;
  p.restitution = 0.3;
  p.static_friction = 0.5;
  p.rolling_friction = 0.05;
  auto s = std::make_unique<System>(stem_steel_table(p), st);
  add_floor(*s);
  const int t = s->add_template(make_stem(stem_preset(StemResolution::coarse, 7e-3, 10e-3)));
  REQUIRE(t == kPileStem);
  return s;
}

// Horizontal stem piece (axis along world x) released at `height` of its lowest point above the floor.
double flat_landing_restitution(StemResolution res, double e, double timestep) {
  PairProperties p;
  p.restitution = e;
  p.static_friction = 0.0;
  p.rolling_friction = 0.0;
  SystemSettings st;
  st.timestep = timestep;
  System s(stem_steel_table(p), st);
  add_floor(s);
  const ClumpTemplate stem = make_stem(stem_preset(res, 7e-3, 15e-3));
  const int t = s.add_template(stem);
  const Quat axis_along_x(Eigen::AngleAxisd(kPi / 2, Vec3::UnitY()));
  double lowest = 0;
  for (const auto& m : stem.members) lowest = std::min(lowest, (axis_along_x * m.offset).z() - m.radius);
  const double gap = 1e-4;
  s.add_body(t, 0, Vec3(0, 0, -lowest + gap), axis_along_x, Vec3(0, 0, -1.0));
  bool touched = false;
  double v_in = 0;
  for (int i = 0; i < 400000; ++i) {
    const double v_before = s.velocity(0).z();
    s.step();
    if (!touched && s.contact_count(0) > 0) {
      touched = true;
      v_in = -v_before;
    }
    if (touched && s.contact_count(0) == 0) break;
  }
  REQUIRE(touched);
  return s.velocity(0).z() / v_in;
}

}  // namespace

TEST_CASE("a stem landing flat on many members rebounds with the set restitution", "[dem][clump]") {
  // Every member contact damps with its stiffness share of the body mass; damping each with the whole
  // mass would over-damp by sqrt(number of contacts) and a fine stem would hardly rebound.
  for (auto res :
       {StemResolution::chain, StemResolution::coarse, StemResolution::medium, StemResolution::fine}) {
    for (double e : {0.321, 0.7}) {
      INFO("resolution " << to_string(res) << ", e = " << e);
      const double measured = flat_landing_restitution(res, e, 2e-7);
      CHECK(measured == Approx(e).epsilon(0.05));
    }
  }
}

TEST_CASE("torque-free rotation of an asymmetric clump conserves energy and angular momentum",
          "[dem][clump]") {
  PairProperties p;
  SystemSettings st;
  st.gravity = Vec3::Zero();
  st.timestep = 1e-5;
  System s(stem_steel_table(p), st);
  // Three different principal moments (a stem is a symmetric top, which has a rotation of its own).
  ClumpTemplate block = make_stem(stem_preset(StemResolution::coarse, 7e-3, 20e-3));
  block.principal_inertia = Vec3(1.0, 2.0, 3.5) * block.principal_inertia.minCoeff();
  const int t = s.add_template(block);
  // Spin mostly about the axis of the largest moment with a tumble component.
  s.add_body(t, 0, Vec3::Zero(), Quat::Identity(), Vec3::Zero(), Vec3(3.0, 0.5, 20.0));
  const double e0 = s.rotational_kinetic_energy();
  const Quat q0 = s.orientation(0);
  auto angmom = [&] {
    const Vec3 w = s.angular_velocity(0);
    const Vec3 wb = s.orientation(0).conjugate() * w;
    const Vec3 I = s.body_template(0).principal_inertia;
    return Vec3(s.orientation(0) * Vec3(I.x() * wb.x(), I.y() * wb.y(), I.z() * wb.z()));
  };
  const Vec3 l0 = angmom();
  s.step(20000);
  CHECK(s.rotational_kinetic_energy() == Approx(e0).epsilon(1e-4));
  CHECK((angmom() - l0).norm() < 1e-9 * l0.norm());
  CHECK(s.orientation(0).angularDistance(q0) > 0.1);  // it did rotate
}

TEST_CASE("a free stem precesses as Euler's equations of a symmetric top say", "[dem][clump]") {
  // With I1 = I2 about the axes across the stem and I3 about its axis k, the spin about the axis stays
  // constant and the cross component turns in the body frame at Omega = (I1 - I3) w3 / I1.
  PairProperties p;
  SystemSettings st;
  st.gravity = Vec3::Zero();
  st.timestep = 1e-5;
  System s(stem_steel_table(p), st);
  const ClumpTemplate stem = make_stem(stem_preset(StemResolution::coarse, 7e-3, 20e-3));
  const Vec3 I = stem.principal_inertia;
  int k = 0;
  for (int a = 0; a < 3; ++a)
    if (std::abs(I[(a + 1) % 3] - I[(a + 2) % 3]) < 1e-12 * I.maxCoeff()) k = a;
  const int i1 = (k + 1) % 3, i2 = (k + 2) % 3;
  REQUIRE(std::abs(I[k] - I[i1]) > 0.1 * I[k]);  // a real top, not a sphere
  Vec3 w0_body = Vec3::Zero();
  w0_body[k] = 40.0;
  w0_body[i1] = 6.0;
  w0_body[i2] = -2.0;
  const Quat q0(Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()));
  s.add_body(s.add_template(stem), 0, Vec3::Zero(), q0, Vec3::Zero(), q0 * w0_body);
  const double omega = (I[i1] - I[k]) * w0_body[k] / I[i1];
  const int n = 30000;  // 0.3 s, several precession periods
  s.step(n);
  const double t = n * st.timestep;
  const Vec3 w_body = s.orientation(0).conjugate() * s.angular_velocity(0);
  Vec3 expected;
  expected[k] = w0_body[k];
  expected[i1] = w0_body[i1] * std::cos(omega * t) + w0_body[i2] * std::sin(omega * t);
  expected[i2] = w0_body[i2] * std::cos(omega * t) - w0_body[i1] * std::sin(omega * t);
  INFO("body-frame omega " << w_body.transpose() << ", expected " << expected.transpose());
  CHECK(std::abs(omega * t) > 2 * kPi);
  CHECK((w_body - expected).norm() < 1e-6 * w0_body.norm());
}

namespace {

// Rolling distance on a flat plate from rolling without slip at v0, over the energy-balance distance
// L = v0^2 (1 + I/(m R^2)) / (2 mu_r g) of a solid cylinder under constant-torque resistance.
double rolled_over_energy_balance(StemResolution res) {
  const double mu_r = 0.05, v0 = 0.2;
  PairProperties p;
  p.restitution = 0.3;
  p.static_friction = 0.6;
  p.rolling_friction = mu_r;
  SystemSettings st;
  System s(stem_steel_table(p), st);
  add_floor(s);
  const ClumpTemplate stem = make_stem(stem_preset(res, 7e-3, 15e-3));
  const int t = s.add_template(stem);
  const Quat axis_along_y(Eigen::AngleAxisd(kPi / 2, Vec3::UnitX()));
  const double radius = 3.5e-3;
  s.add_body(t, 0, Vec3(0, 0, radius - 2e-6), axis_along_y);
  s.step(3000);  // settle onto the skin
  const double x0 = s.position(0).x();
  s.set_velocity(0, Vec3(v0, 0, 0));
  s.set_angular_velocity(0, Vec3(0, v0 / radius, 0));
  int still = 0;
  while (s.time() < 5.0 && still < 200) {
    s.step(10);
    still = s.velocity(0).norm() < 1e-4 ? still + 1 : 0;
  }
  const double I = stem.principal_inertia.z();  // about the cylinder axis
  const double theory = v0 * v0 * (1 + I / (stem.mass * radius * radius)) / (2 * mu_r * 9.81);
  return (s.position(0).x() - x0) / theory;
}

}  // namespace

TEST_CASE("a rolling cylinder stops where the energy balance says", "[dem][clump][rolling]") {
  // The chain's envelope is exactly round (spheres of the stem's radius on its axis): the only loss
  // is the rolling torque, so the energy balance must hold.
  CHECK(rolled_over_energy_balance(StemResolution::chain) == Approx(1.0).epsilon(0.05));
  // A skin of small spheres is not round: each hand-over of the load from one ring of skin spheres to
  // the next is a small impact. With the ring phases spread the fine skin still rolls most of the way;
  // the coarse skin stops near half of it (measured 0.86 and 0.52 of the balance).
  const double fine = rolled_over_energy_balance(StemResolution::fine);
  CHECK(fine < 1.0);
  CHECK(fine > 0.8);
}

TEST_CASE("one, two and three threads give identical trajectories", "[dem][threads]") {
  std::size_t cross = 0;
  std::int64_t draws = 0, builds = 0;
  double wait = 0, wall = 0;  // the threads' end-of-pass waits and the wall time of the steps
  // The second set re-draws the threads' blocks from their measured times after every step that did
  // not build the list, so that the blocks change while contacts and their histories persist.
  const bool redraw = GENERATE(false, true);
  auto run = [&](int threads) {
    SystemSettings st;
    st.threads = threads;
    if (redraw) {
      st.balance_every = 1;
      st.balance_tolerance = 1.0;
    }
    auto owned = pile_on_floor(st);
    System& s = *owned;
    const int t = kPileStem;
    const int ball = s.add_template(sphere_template(1.5e-3, 615.0));
    for (int i = 0; i < 40; ++i) {
      const Vec3 pos(0.004 * (i % 4), 0.004 * ((i / 4) % 3), 0.006 + 0.009 * (i / 12));
      const Quat q(Eigen::AngleAxisd(0.7 * i, Vec3(1, 2, 3).normalized()));
      s.add_body(i % 3 == 0 ? ball : t, 0, pos, q, Vec3(0.01 * (i % 5), 0, -0.2));
    }
    cross = 0;
    const auto start = std::chrono::steady_clock::now();
    for (int chunk = 0; chunk < 40; ++chunk) {
      s.step(100);
      cross = std::max(cross, s.cross_body_pairs());
    }
    wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    wait = s.force_pass_wait_seconds();
    draws = s.force_block_draws();
    builds = s.neighbor_rebuilds();
    std::vector<double> state;
    for (int i = 0; i < s.num_bodies(); ++i)
      for (int k = 0; k < 3; ++k)
        state.push_back(s.position(i)[k]), state.push_back(s.angular_velocity(i)[k]);
    return state;
  };
  const auto one = run(1);
  CHECK(cross == 0);
  CHECK(wait == 0);
  for (const int threads : {2, 3}) {
    const auto many = run(threads);
    CHECK(cross > 0);  // contacts between the threads' blocks of bodies
    // Some thread of a team finishes first in some of 4000 passes, and no thread waits longer than the
    // steps took.
    CHECK(wait > 0);
    CHECK(wait < threads * wall);
    INFO("threads " << threads << " draws " << draws << " builds " << builds);
    if (redraw) CHECK(draws > builds + 1000);  // re-drawn between builds (4000 steps, about 2000 builds)
    REQUIRE(one.size() == many.size());
    for (size_t i = 0; i < one.size(); ++i) CHECK(one[i] == many[i]);
  }
}

TEST_CASE("one-thread systems stepped inside a caller's OpenMP team give their numbers alone",
          "[dem][threads]") {
  // A one-thread system runs its loops as plain calls, but inside a caller's team (one system per
  // thread) its loops must not be shared out among the team's threads.
  auto run = [](int seed) {
    SystemSettings st;
    st.threads = 1;
    auto owned = pile_on_floor(st);
    System& s = *owned;
    for (int i = 0; i < 12; ++i) {
      const Vec3 pos(0.004 * (i % 3) + 1e-4 * seed, 0.004 * ((i / 3) % 2), 0.006 + 0.009 * (i / 6));
      s.add_body(kPileStem, 0, pos, Quat(Eigen::AngleAxisd(0.3 * i + seed, Vec3(1, 2, 3).normalized())),
                 Vec3(0, 0, -0.2));
    }
    s.step(2000);
    std::vector<double> state;
    for (int i = 0; i < s.num_bodies(); ++i)
      for (int k = 0; k < 3; ++k) state.push_back(s.position(i)[k]);
    return state;
  };
  const std::vector<double> alone0 = run(0), alone1 = run(1);
  std::vector<std::vector<double>> in_team(2);
#pragma omp parallel for num_threads(2) schedule(static)
  for (int k = 0; k < 2; ++k) in_team[k] = run(k);
  CHECK(in_team[0] == alone0);
  CHECK(in_team[1] == alone1);
  CHECK(alone0 != alone1);
}

TEST_CASE("the engine's spatial order keeps ids on their bodies", "[dem][order]") {
  // Pieces that only ever touch the floor, added top layer first so that the spatial order (z last) is
  // not the id order: re-sorting every 10 steps must give bit-identical trajectories per id, since
  // each body's force is then summed over its own members in the same order whatever its slot.
  struct Outcome {
    std::vector<Vec3> positions, spins;
    std::int64_t sorts = 0;
    bool members_consistent = true;
    std::vector<int> templates_after_removal;
  };
  auto run = [](int sort_every) {
    SystemSettings st;
    st.sort_every = sort_every;
    auto owned = pile_on_floor(st);
    System& s = *owned;
    const int t = kPileStem;
    const int ball = s.add_template(sphere_template(1.5e-3, 615.0));
    for (int i = 0; i < 36; ++i) {
      const Vec3 pos(0.03 * (i % 6), 0.03 * (i / 6), 0.006 + 0.002 * (35 - i));
      const Quat q(Eigen::AngleAxisd(0.7 * i, Vec3(1, 2, 3).normalized()));
      s.add_body(i % 3 == 0 ? ball : t, 0, pos, q, Vec3(0.05 * (i % 5), -0.03 * (i % 4), -0.2));
    }
    Outcome o;
    s.step(6000);
    for (int i = 0; i < s.num_bodies(); ++i) {
      o.positions.push_back(s.position(i));
      o.spins.push_back(s.angular_velocity(i));
      for (int m = s.first_member(i); m < s.first_member(i) + s.member_count(i); ++m)
        o.members_consistent = o.members_consistent && s.member_body(m) == i;
    }
    o.sorts = s.spatial_sorts();
    s.remove_bodies([](int id) { return id % 3 == 0; });  // the balls
    for (int i = 0; i < s.num_bodies(); ++i) o.templates_after_removal.push_back(s.template_of(i));
    return o;
  };
  const Outcome sorted = run(10);
  const Outcome unsorted = run(0);
  CHECK(sorted.sorts > 1);
  CHECK(unsorted.sorts == 0);
  CHECK(sorted.members_consistent);
  REQUIRE(sorted.positions.size() == unsorted.positions.size());
  for (size_t i = 0; i < sorted.positions.size(); ++i) {
    CHECK(sorted.positions[i] == unsorted.positions[i]);
    CHECK(sorted.spins[i] == unsorted.spins[i]);
  }
  // Removing ids 0, 3, 6, ... (the balls) leaves the 24 stems, in id order.
  CHECK(sorted.templates_after_removal == std::vector<int>(24, 0));
}

TEST_CASE("re-sorting a settling pile leaves its physics alone", "[dem][order]") {
  // Here pieces touch each other, so sorting changes summation order and the pile, which is chaotic
  // (a 1e-15 m nudge of one piece grows to 0.05 mm in 200 steps), settles differently in detail; a
  // contact history carried with the wrong sign would instead kick the pile at every re-sort. (Measured:
  // mean height 7.54 mm sorted against 7.46 mm unsorted after 30000 steps.)
  auto run = [](int sort_every) {
    SystemSettings st;
    st.sort_every = sort_every;
    auto owned = pile_on_floor(st);
    System& s = *owned;
    const int t = kPileStem;
    for (int i = 0; i < 36; ++i) {
      const Vec3 pos(0.012 * (i % 3), 0.012 * ((i / 3) % 3), 0.008 + 0.012 * (3 - i / 9));
      const Quat q(Eigen::AngleAxisd(0.7 * i, Vec3(1, 2, 3).normalized()));
      s.add_body(t, 0, pos, q, Vec3(0.01 * (i % 5), 0, -0.2));
    }
    s.step(30000);
    double z = 0;
    for (int i = 0; i < s.num_bodies(); ++i) z += s.position(i).z() / s.num_bodies();
    return std::make_tuple(z, s.kinetic_energy(), s.spatial_sorts());
  };
  const auto [z_sorted, ke_sorted, sorts] = run(10);
  const auto [z_unsorted, ke_unsorted, none] = run(0);
  CHECK(sorts > 1);
  CHECK(none == 0);
  CHECK(z_sorted == Approx(z_unsorted).epsilon(0.05));
  // Pieces still creep apart on the open floor after 0.2 s (about 1e-4 J in both runs); a re-sort that
  // kicked the pile 78 times would leave far more.
  CHECK(ke_sorted < 5 * ke_unsorted);
}
