// A bed of plain spheres, the benchmark's kind of scene, on one, two and three threads: the sphere lanes,
// the pairs between the threads' blocks and the sides those add into sums must give the same bits. And
// with a force field that adds nothing: the gather applies the fields only where there are any, and
// with or without that call the forces must have the same bits.
#include <catch2/catch.hpp>
#include <memory>
#include <random>
#include <vector>

#include "physics_fixtures.hpp"

using namespace demcal::dem;
using namespace demcal::dem::testing;

namespace {

// Adds zero force and torque: changes nothing but the way the engine gathers the forces.
class NoForce : public BodyForceField {
 public:
  void apply(int /*body*/, const System& /*s*/, Vec3& force, Vec3& torque) const override {
    force += Vec3::Zero();
    torque += Vec3::Zero();
  }
};

// 1000 spheres of 1 mm on a jittered grid 2.05 mm apart in a 30 mm box, falling with random velocities,
// with the benchmark's coefficients; the state after `steps` steps.
std::vector<double> sphere_bed(int threads, int steps, std::size_t& cross, bool null_field = false) {
  PairProperties p;
  p.restitution = 0.21;
  p.static_friction = 0.24;
  p.rolling_friction = 0.03;
  SystemSettings st;
  st.threads = threads;
  st.timestep = 1e-5;
  st.skin = 0.5e-3;
  System s(stem_steel_table(p), st);
  const double half = 0.015;
  const auto plane = [&](const char* name, const Vec3& point, const Vec3& normal) {
    s.add_wall(Wall(name, std::make_shared<PlaneGeometry>(point, normal), 0));
  };
  plane("floor", Vec3(0, 0, 0), Vec3(0, 0, 1));
  plane("x-", Vec3(-half, 0, 0), Vec3(1, 0, 0));
  plane("x+", Vec3(half, 0, 0), Vec3(-1, 0, 0));
  plane("y-", Vec3(0, -half, 0), Vec3(0, 1, 0));
  plane("y+", Vec3(0, half, 0), Vec3(0, -1, 0));
  const double r = 1e-3, spacing = 2.05e-3;
  const int t = s.add_template(sphere_template(r, 615.0));
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int k = 0; k < 1000; ++k) {
    const Vec3 grid(spacing * (k % 10 - 4.5), spacing * ((k / 10) % 10 - 4.5), 1.2e-3 + spacing * (k / 100));
    const Vec3 jitter = 1e-5 * Vec3(u(rng), u(rng), u(rng));
    s.add_body(t, 0, grid + jitter, Quat::Identity(), Vec3(0.2 * u(rng), 0.2 * u(rng), -0.3 + 0.2 * u(rng)));
  }
  if (null_field) s.add_force_field(std::make_shared<NoForce>());
  cross = 0;
  for (int done = 0; done < steps; done += 100) {
    s.step(100);
    cross = std::max(cross, s.cross_body_pairs());
  }
  std::vector<double> state;
  for (int i = 0; i < s.num_bodies(); ++i)
    for (int k = 0; k < 3; ++k)
      state.push_back(s.position(i)[k]), state.push_back(s.velocity(i)[k]),
          state.push_back(s.angular_velocity(i)[k]);
  return state;
}

}  // namespace

TEST_CASE("a bed of spheres gives the same bits on one, two and three threads", "[dem][threads]") {
  std::size_t cross = 0;
  const auto one = sphere_bed(1, 2000, cross);
  CHECK(cross == 0);
  for (const int threads : {2, 3}) {
    const auto many = sphere_bed(threads, 2000, cross);
    INFO("threads " << threads);
    CHECK(cross > 50);  // many sphere pairs between the threads' blocks
    REQUIRE(one.size() == many.size());
    std::size_t differ = 0;
    for (std::size_t i = 0; i < one.size(); ++i) differ += one[i] != many[i];
    CHECK(differ == 0);
  }
}

TEST_CASE("a force field that adds nothing leaves a bed of spheres as it is, to the bit", "[dem][threads]") {
  std::size_t cross = 0;
  for (const int threads : {1, 2}) {
    INFO("threads " << threads);
    const auto plain = sphere_bed(threads, 2000, cross);
    const auto with_field = sphere_bed(threads, 2000, cross, true);
    REQUIRE(plain.size() == with_field.size());
    std::size_t differ = 0;
    for (std::size_t i = 0; i < plain.size(); ++i) differ += plain[i] != with_field[i];
    CHECK(differ == 0);
  }
}
