// The neighbour list against a search of every member pair: a list build must find each pair of members
// of different bodies that lies within the reach of the skin, once, whatever the mix of sphere sizes and
// clumps and on one thread or two.
#include <catch2/catch.hpp>
#include <cstdint>
#include <random>
#include <vector>

#include "dem/stem_model.hpp"
#include "physics_fixtures.hpp"

using namespace demcal::dem;
using namespace demcal::dem::testing;

namespace {

constexpr double kSkin = 2e-3;  // wide, so that a loose random placement lists many pairs

// Spheres of three sizes and coarse stem pieces (members of several radii) placed at random in a
// 30 mm box without touching each other, at rest and without gravity: no force moves a member, so the
// members are where the list was built from when the test looks at them.
std::unique_ptr<System> loose_mix(int threads) {
  SystemSettings st;
  st.gravity = Vec3::Zero();
  st.skin = kSkin;
  st.threads = threads;
  PairProperties p;
  p.restitution = 0.3;
  p.static_friction = 0.5;
  p.rolling_friction = 0.05;
  auto s = std::make_unique<System>(stem_steel_table(p), st);
  const double density = stem_material().density;
  const std::vector<int> templates{
      s->add_template(sphere_template(0.6e-3, density, "small")),
      s->add_template(sphere_template(1.0e-3, density, "mid")),
      s->add_template(sphere_template(1.5e-3, density, "large")),
      s->add_template(make_stem(stem_preset(StemResolution::coarse, 7e-3, 10e-3)))};
  std::mt19937_64 rng(20261220);
  std::uniform_real_distribution<double> coordinate(0.0, 30e-3), unit(-1.0, 1.0);
  std::uniform_int_distribution<int> pick(0, static_cast<int>(templates.size()) - 1);
  // Member spheres in world coordinates of the bodies placed so far, for the overlap check.
  std::vector<Vec3> placed_centre;
  std::vector<double> placed_radius;
  for (int attempt = 0; attempt < 20000 && s->num_bodies() < 600; ++attempt) {
    const int template_id = templates[pick(rng)];
    const ClumpTemplate& t = s->body_template(template_id);
    const Vec3 centre(coordinate(rng), coordinate(rng), coordinate(rng));
    const Quat q = Quat(unit(rng), unit(rng), unit(rng), unit(rng)).normalized();
    bool free = true;
    std::vector<Vec3> centres;
    for (const MemberSphere& member : t.members) {
      const Vec3 c = centre + q * member.offset;
      for (size_t k = 0; k < placed_centre.size() && free; ++k)
        free = (c - placed_centre[k]).norm() > member.radius + placed_radius[k];
      centres.push_back(c);
    }
    if (!free) continue;
    for (size_t k = 0; k < centres.size(); ++k) {
      placed_centre.push_back(centres[k]);
      placed_radius.push_back(t.members[k].radius);
    }
    s->add_body(template_id, 0, centre, q);
  }
  return s;
}

// Member pairs of different bodies within the skin's reach, by looking at every pair.
std::int64_t pairs_within_reach(const System& s) {
  std::int64_t n = 0;
  for (int a = 0; a < s.num_members(); ++a)
    for (int b = a + 1; b < s.num_members(); ++b) {
      if (s.member_body(a) == s.member_body(b)) continue;
      const double reach = s.member_radius(a) + s.member_radius(b) + kSkin;
      if ((s.member_position(a) - s.member_position(b)).squaredNorm() < reach * reach) ++n;
    }
  return n;
}

}  // namespace

TEST_CASE("a list build finds every member pair within the skin's reach, once", "[engine][neighbours]") {
  for (const int threads : {1, 2}) {
    auto s = loose_mix(threads);
    REQUIRE(s->num_bodies() > 450);
    s->step(1);  // builds the list (and puts the bodies in spatial order first)
    CHECK(s->spatial_sorts() == 1);
    const std::int64_t expected = pairs_within_reach(*s);
    REQUIRE(expected > 1000);  // the test means something only if the list is long
    INFO("threads " << threads);
    CHECK(static_cast<std::int64_t>(s->pair_list_size()) == expected);
    CHECK(s->kinetic_energy() == 0.0);  // nothing touched, nothing moved
  }
}

TEST_CASE("a two-thread system stepped inside another team lists the same pairs", "[engine][neighbours]") {
  // Inside an active team a nested region gets one thread (nesting is off by default), fewer than the
  // system's two: the search must not count on the threads it asked for.
  auto alone = loose_mix(2);
  alone->step(1);
  auto nested = loose_mix(2);
  nested->step(1);  // a first list build with both threads, so that a second one finds earlier finds
  for (int b = 0; b < nested->num_bodies(); ++b) nested->set_velocity(b, Vec3::Zero());
  std::size_t listed = 0;
#pragma omp parallel num_threads(2)
  {
#pragma omp single
    {
      nested->set_pose(0, nested->position(0), nested->orientation(0));  // asks for a new list
      nested->step(1);
      listed = nested->pair_list_size();
    }
  }
  CHECK(listed == alone->pair_list_size());
  CHECK(listed == static_cast<std::size_t>(pairs_within_reach(*nested)));
}
