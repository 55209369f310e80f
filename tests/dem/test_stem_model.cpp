#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "dem/mass_properties.hpp"
#include "dem/stem_model.hpp"

using namespace demcal::dem;

namespace {

constexpr double kD = 7.0e-3;
constexpr double kRho = 615.0;
const double kLengths[] = {0.010, 0.015, 0.020};
const StemResolution kAll[] = {StemResolution::paper, StemResolution::fine, StemResolution::medium,
                               StemResolution::coarse, StemResolution::chain};
const StemResolution kShells[] = {StemResolution::paper, StemResolution::fine, StemResolution::medium,
                                  StemResolution::coarse};

double relative(double a, double b) { return std::abs(a - b) / std::abs(b); }

double nearest_centre(const std::vector<MemberSphere>& members, const Vec3& p, std::size_t skip = SIZE_MAX) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < members.size(); ++k)
    if (k != skip) best = std::min(best, (members[k].offset - p).norm());
  return best;
}

double sphere_volume(double r) { return 4.0 / 3.0 * kPi * r * r * r; }

}  // namespace

TEST_CASE("make_stem takes mass and inertia from the true solid cylinder for every preset", "[stem]") {
  for (StemResolution res : kAll)
    for (double length : kLengths) {
      const ClumpTemplate t = make_stem(stem_preset(res, kD, length, kRho));
      const double r = kD / 2.0, m = kRho * kPi * r * r * length;
      INFO(t.name);
      CHECK(relative(t.mass, m) < 1e-12);
      CHECK(relative(t.principal_inertia.x(), m * (3 * r * r + length * length) / 12.0) < 1e-12);
      CHECK(relative(t.principal_inertia.y(), m * (3 * r * r + length * length) / 12.0) < 1e-12);
      CHECK(relative(t.principal_inertia.z(), m * r * r / 2.0) < 1e-12);
    }
}

TEST_CASE("shell skins stay inside the cylinder and reach its surface", "[stem]") {
  for (StemResolution res : kShells)
    for (bool flat : {true, false})
      for (double length : kLengths) {
        StemModelSpec spec = stem_preset(res, kD, length, kRho);
        spec.flat_ends = flat;
        const ClumpTemplate t = make_stem(spec);
        const double radius = kD / 2.0;
        double radial_reach = 0.0, axial_reach = 0.0;
        for (const auto& m : t.members) {
          const double radial = std::hypot(m.offset.x(), m.offset.y());
          REQUIRE(radial + m.radius <= radius + 1e-9);
          REQUIRE(std::abs(m.offset.z()) + m.radius <= length / 2.0 + 1e-9);
          radial_reach = std::max(radial_reach, radial + m.radius);
          axial_reach = std::max(axial_reach, std::abs(m.offset.z()) + m.radius);
        }
        INFO(t.name << (flat ? " flat" : " rounded"));
        CHECK(relative(radial_reach, radius) < 0.02);
        CHECK(relative(axial_reach, length / 2.0) < 0.02);
      }
}

TEST_CASE("skin neighbours touch and the skin is closed to spheres of its own size", "[stem]") {
  for (StemResolution res : {StemResolution::fine, StemResolution::medium, StemResolution::coarse}) {
    const double length = 0.015;
    const StemModelSpec spec = stem_preset(res, kD, length, kRho);
    const StemModel model = build_stem(spec);
    const auto& members = model.clump.members;
    const double r = spec.skin_sphere_diameter / 2.0;
    INFO(model.clump.name);
    for (std::size_t k = 0; k < model.skin_members; ++k)
      REQUIRE(nearest_centre(members, members[k].offset, k) <= 2.0 * r * (1.0 + 1e-12));

    // The centre surface S: the cylinder of radius R - r between the two end discs at +-(L/2 - r).
    // Every point of it must lie within the reported gap bound of a skin centre.
    const double rho = kD / 2.0 - r, h = length / 2.0 - r;
    double worst = 0.0;
    for (int i = 0; i < 360; ++i) {
      const double phi = 2.0 * kPi * (i + 0.37) / 360.0;
      for (int j = 0; j <= 60; ++j) {
        const double z = -h + 2.0 * h * j / 60.0;
        worst = std::max(worst, nearest_centre(members, Vec3(rho * std::cos(phi), rho * std::sin(phi), z)));
        const double s = rho * j / 60.0;
        for (double end : {-h, h})
          worst = std::max(worst, nearest_centre(members, Vec3(s * std::cos(phi), s * std::sin(phi), end)));
      }
    }
    CHECK(worst <= model.skin_gap * (1.0 + 1e-12));
    CHECK(worst > 0.5 * model.skin_gap);  // the bound is not vacuous
    // A probe of radius r passes only where a point of S is farther than 2r from every centre.
    CHECK(model.skin_gap < 2.0 * r);
  }
}

TEST_CASE("a flat-ended piece stands on a flat disc of spheres", "[stem]") {
  const double length = 0.010;
  const StemModelSpec spec = stem_preset(StemResolution::fine, kD, length, kRho);
  const StemModel model = build_stem(spec);
  const double r = spec.skin_sphere_diameter / 2.0, rho = kD / 2.0 - r;
  std::vector<MemberSphere> base;
  for (const auto& m : model.clump.members)
    if (std::abs(m.offset.z() - m.radius + length / 2.0) < 1e-12) base.push_back(m);
  REQUIRE(base.size() > 7);
  // Any point of the disc (radius R - r) is within the gap bound of a base centre, so a plate
  // cannot meet anything but the base spheres' lowest points.
  for (int i = 0; i < 90; ++i)
    for (int j = 0; j <= 30; ++j) {
      const double phi = 2.0 * kPi * (i + 0.5) / 90.0, s = rho * j / 30.0;
      REQUIRE(nearest_centre(base, Vec3(s * std::cos(phi), s * std::sin(phi), -length / 2.0 + r)) <=
              model.skin_gap * (1.0 + 1e-12));
    }
}

TEST_CASE("member count grows as the skin spheres shrink", "[stem]") {
  std::size_t previous = 0;
  for (double skin : {3.0e-3, 2.5e-3, 2.0e-3, 1.5e-3, 1.0e-3, 0.7e-3, 0.5e-3, 0.3e-3}) {
    StemModelSpec spec;
    spec.length = 0.015;
    spec.skin_sphere_diameter = skin;
    const std::size_t n = make_stem(spec).members.size();
    INFO("skin " << skin);
    CHECK(n > previous);
    previous = n;
  }
  std::size_t last = 0;
  for (StemResolution res : {StemResolution::chain, StemResolution::coarse, StemResolution::medium,
                             StemResolution::fine, StemResolution::paper}) {
    const std::size_t n = make_stem(stem_preset(res, kD, 0.015, kRho)).members.size();
    CHECK(n > last);
    last = n;
  }
}

TEST_CASE("coarse rings keep six spheres and the paper preset has thousands", "[stem]") {
  const StemModel coarse = build_stem(stem_preset(StemResolution::coarse, kD, 0.010, kRho));
  // 4 rings of 6 along the side (7.5 mm between end rings, pitch <= 2.5 mm) plus one sphere per end.
  CHECK(coarse.skin_members == 26);
  const StemModel paper = build_stem(stem_preset(StemResolution::paper, kD, 0.020, kRho));
  CHECK(paper.skin_members > 5000);
}

TEST_CASE("core spheres: shadowed ones are omitted, the rest sit clear of the skin", "[stem]") {
  StemModelSpec spec = stem_preset(StemResolution::fine, kD, 0.015, kRho);
  const double r = spec.skin_sphere_diameter / 2.0, rc = spec.core_sphere_diameter / 2.0;
  const StemModel shadowed = build_stem(spec);
  spec.core = CoreFill::all;
  const StemModel full = build_stem(spec);
  REQUIRE(full.core_members > 0);
  CHECK(shadowed.core_members == 0);
  CHECK(shadowed.core_omitted_as_shadowed == full.core_members);
  CHECK(full.skin_members == shadowed.skin_members);

  const auto& m = full.clump.members;
  for (std::size_t c = full.skin_members; c < m.size(); ++c) {
    REQUIRE(m[c].radius == Approx(rc));
    for (std::size_t s = 0; s < full.skin_members; ++s)
      REQUIRE((m[c].offset - m[s].offset).norm() >= r + rc - 1e-12);
  }

  // A probe thinner than gap - r slips through the skin: nothing is shadowed from it.
  spec.core = CoreFill::unshadowed;
  spec.probe_radius = 0.5 * (full.skin_gap - r);
  REQUIRE(spec.probe_radius > 0.0);
  CHECK(build_stem(spec).core_members == full.core_members);
  // So does a same-size probe once the skin is opened up.
  spec.probe_radius = 0.0;
  spec.skin_spacing = 2.5;
  const StemModel open = build_stem(spec);
  CHECK(open.skin_gap > 2.0 * r);
  CHECK(open.core_members > 0);
  CHECK(open.core_omitted_as_shadowed == 0);
  spec.core = CoreFill::none;
  CHECK(build_stem(spec).core_members == 0);
}

TEST_CASE("chain: stem-diameter spheres on the axis, ends tangent to the end planes", "[stem]") {
  const std::size_t expected[] = {2, 4, 5};
  for (int k = 0; k < 3; ++k) {
    const double length = kLengths[k];
    const StemModel model = build_stem(stem_preset(StemResolution::chain, kD, length, kRho));
    const auto& m = model.clump.members;
    CHECK(m.size() == expected[k]);
    for (std::size_t i = 0; i < m.size(); ++i) {
      CHECK(m[i].radius == kD / 2.0);
      CHECK(m[i].offset.head<2>().norm() == 0.0);
      if (i > 0) CHECK(m[i].offset.z() - m[i - 1].offset.z() <= kD / 2.0 * (1 + 1e-12));
    }
    CHECK(m.front().offset.z() - kD / 2.0 == Approx(-length / 2.0).margin(1e-15));
    CHECK(m.back().offset.z() + kD / 2.0 == Approx(length / 2.0).margin(1e-15));
  }
}

TEST_CASE("stem inputs are checked with messages that name them", "[stem]") {
  CHECK(parse_stem_resolution("medium") == StemResolution::medium);
  for (std::string_view name : stem_resolution_names()) CHECK(to_string(parse_stem_resolution(name)) == name);
  CHECK_THROWS_WITH(parse_stem_resolution("ultra"), Catch::Contains("ultra") && Catch::Contains("coarse"));
  StemModelSpec spec;
  spec.skin_sphere_diameter = 8.0e-3;
  CHECK_THROWS_WITH(make_stem(spec), Catch::Contains("skin_sphere_diameter"));
  spec = StemModelSpec{};
  spec.flat_ends = false;
  spec.length = 5.0e-3;
  CHECK_THROWS_WITH(make_stem(spec), Catch::Contains("length"));
  spec = stem_preset(StemResolution::chain, kD, 0.015, kRho);
  spec.flat_ends = true;
  CHECK_THROWS_WITH(make_stem(spec), Catch::Contains("flat_ends"));
}

TEST_CASE("union_of_spheres recovers a single sphere", "[mass]") {
  const double r = 1.3e-3, rho = 615.0;
  const Vec3 centre(0.4e-3, -2.0e-3, 5.0e-3);
  const MassProperties p = union_of_spheres({{centre, r}}, rho);
  const double m = rho * sphere_volume(r), i = 0.4 * m * r * r;
  CHECK(relative(p.mass, m) < 0.01);
  CHECK((p.centre_of_mass - centre).norm() < 0.01 * r);
  for (int a = 0; a < 3; ++a) {
    CHECK(relative(p.inertia(a, a), i) < 0.01);
    for (int b = 0; b < 3; ++b)
      if (a != b) CHECK(std::abs(p.inertia(a, b)) < 0.01 * i);
  }
}

TEST_CASE("union_of_spheres counts an overlap once (lens formula)", "[mass]") {
  const double r = 1.0, d = 1.0;  // each centre on the other's surface
  const MassProperties p = union_of_spheres({{Vec3(0, 0, 0), r}, {Vec3(d, 0, 0), r}}, 1.0);
  const double lens = kPi * (4 * r + d) * (2 * r - d) * (2 * r - d) / 12.0;
  CHECK(relative(p.volume, 2 * sphere_volume(r) - lens) < 0.01);
  CHECK(p.centre_of_mass.x() == Approx(d / 2).margin(0.01 * r));

  // Apart, the parallel-axis theorem holds exactly: I_yy = 2 (2/5 m r^2 + m (s/2)^2).
  const double s = 3.0;
  const MassProperties apart = union_of_spheres({{Vec3(-s / 2, 0, 0), r}, {Vec3(s / 2, 0, 0), r}}, 2.0);
  const double m = 2.0 * sphere_volume(r);
  CHECK(relative(apart.inertia(1, 1), 2 * (0.4 * m * r * r + m * s * s / 4)) < 0.01);
  CHECK(relative(apart.inertia(0, 0), 2 * 0.4 * m * r * r) < 0.01);
}

TEST_CASE("make_clump_from_spheres moves members into the principal frame", "[mass]") {
  const Vec3 axis = Vec3(1, 1, 1).normalized(), shift(0.5, -0.2, 0.1);
  const double r = 0.5, s = 1.6;
  std::vector<MemberSphere> members{{shift - axis * s / 2, r}, {shift + axis * s / 2, r}, {shift, 0.3}};
  const ClumpTemplate t = make_clump_from_spheres(members, 1000.0, "dumbbell");
  CHECK(t.name == "dumbbell");
  // Symmetric about its middle: the centre of mass is the middle sphere, and the long axis carries the
  // smallest moment, so the outer members land on body x.
  CHECK(t.members[2].offset.norm() < 0.01 * r);
  CHECK(std::abs(std::abs(t.members[0].offset.x()) - s / 2) < 0.01 * r);
  CHECK(t.members[0].offset.tail<2>().norm() < 0.01 * r);
  CHECK(t.principal_inertia.x() <= t.principal_inertia.y());
  CHECK(t.principal_inertia.y() <= t.principal_inertia.z());
  const double m_outer = 1000.0 * sphere_volume(r), m_mid = 1000.0 * sphere_volume(0.3);
  CHECK(relative(t.mass, 2 * m_outer + m_mid) < 0.01);
  CHECK(relative(t.principal_inertia.z(),
                 2 * (0.4 * m_outer * r * r + m_outer * s * s / 4) + 0.4 * m_mid * 0.09) < 0.01);

  // A rigid, proper rotation: distances and handedness of an asymmetric set are kept.
  std::vector<MemberSphere> odd{
      {Vec3(0, 0, 0), 0.3}, {Vec3(1.0, 0, 0), 0.2}, {Vec3(0, 0.7, 0), 0.25}, {Vec3(0, 0, 0.4), 0.15}};
  const ClumpTemplate u = make_clump_from_spheres(odd, 500.0);
  auto triple = [](const std::vector<MemberSphere>& v) {
    return (v[1].offset - v[0].offset).cross(v[2].offset - v[0].offset).dot(v[3].offset - v[0].offset);
  };
  CHECK(triple(u.members) == Approx(triple(odd)).epsilon(1e-9));
  for (std::size_t a = 0; a < odd.size(); ++a)
    for (std::size_t b = 0; b < odd.size(); ++b)
      CHECK((u.members[a].offset - u.members[b].offset).norm() ==
            Approx((odd[a].offset - odd[b].offset).norm()).margin(1e-12));
}

TEST_CASE("union_of_spheres rejects inputs it cannot integrate", "[mass]") {
  CHECK_THROWS_WITH(union_of_spheres({}, 1.0), Catch::Contains("empty"));
  CHECK_THROWS_WITH(union_of_spheres({{Vec3::Zero(), -1.0}}, 1.0), Catch::Contains("sphere 0"));
  CHECK_THROWS_WITH(union_of_spheres({{Vec3::Zero(), 1.0}}, 0.0), Catch::Contains("density"));
}

TEST_CASE("solid_cylinder matches the closed forms", "[mass]") {
  const MassProperties p = solid_cylinder(0.007, 0.02, 615.0);
  const double m = 615.0 * kPi * 0.0035 * 0.0035 * 0.02;
  CHECK(relative(p.mass, m) < 1e-14);
  CHECK(relative(p.inertia(2, 2), m * 0.0035 * 0.0035 / 2) < 1e-14);
  CHECK(relative(p.inertia(0, 0), m * (3 * 0.0035 * 0.0035 + 0.0004) / 12) < 1e-14);
  CHECK_THROWS_WITH(solid_cylinder(-1.0, 0.02, 615.0), Catch::Contains("diameter"));
}

TEST_CASE("sample_stem draws the three lengths in equal shares, reproducibly", "[population]") {
  StemPopulation population;
  std::mt19937_64 rng(20240611);
  std::size_t counts[3] = {0, 0, 0};
  constexpr int kDraws = 30000;
  for (int i = 0; i < kDraws; ++i) {
    const StemSample s = sample_stem(population, rng);
    REQUIRE(s.length == population.lengths[s.length_class]);
    REQUIRE(s.diameter == population.diameter_mean);  // CV 0: exactly the mean
    ++counts[s.length_class];
  }
  for (std::size_t c : counts) CHECK(relative(static_cast<double>(c) / kDraws, 1.0 / 3.0) < 0.02);

  population.diameter_cv = 0.0268;
  std::mt19937_64 a(7), b(7), c(8);
  bool all_same = true, any_differs = false;
  for (int i = 0; i < 100; ++i) {
    const StemSample x = sample_stem(population, a), y = sample_stem(population, b),
                     z = sample_stem(population, c);
    all_same = all_same && x.length_class == y.length_class && x.diameter == y.diameter;
    any_differs = any_differs || x.diameter != z.diameter;
  }
  CHECK(all_same);
  CHECK(any_differs);

  population.weights = {1.0, 2.0, 1.0};
  std::size_t weighted[3] = {0, 0, 0};
  for (int i = 0; i < kDraws; ++i) ++weighted[sample_stem(population, rng).length_class];
  CHECK(relative(weighted[1] / double(kDraws), 0.5) < 0.02);
  CHECK(relative(weighted[0] / double(kDraws), 0.25) < 0.04);
}

TEST_CASE("sampled diameters follow the normal truncated at 3 sigma", "[population]") {
  StemPopulation population;
  population.diameter_mean = 7.13e-3;
  population.diameter_cv = 0.0268;
  const double sigma = population.diameter_cv * population.diameter_mean;
  std::mt19937_64 rng(99);
  constexpr int kDraws = 30000;
  double sum = 0.0, sum2 = 0.0;
  for (int i = 0; i < kDraws; ++i) {
    const double d = sample_stem(population, rng).diameter;
    REQUIRE(std::abs(d - population.diameter_mean) <= 3.0 * sigma * (1 + 1e-12));
    sum += d;
    sum2 += d * d;
  }
  const double mean = sum / kDraws, sd = std::sqrt(sum2 / kDraws - mean * mean);
  // Truncation at +-3 sigma keeps the mean and scales the variance by 1 - 6 phi(3) / (2 Phi(3) - 1).
  const double phi3 = std::exp(-4.5) / std::sqrt(2 * kPi), mass3 = std::erf(3.0 / std::sqrt(2.0));
  const double sd_truncated = sigma * std::sqrt(1.0 - 6.0 * phi3 / mass3);
  CHECK(std::abs(mean - population.diameter_mean) < 4.0 * sd_truncated / std::sqrt(double(kDraws)));
  CHECK(relative(sd, sd_truncated) < 0.02);

  population.diameter_cv = 0.4;
  CHECK_THROWS_WITH(sample_stem(population, rng), Catch::Contains("diameter_cv"));
  population.diameter_cv = 0.0;
  population.weights = {1.0, 1.0};
  CHECK_THROWS_WITH(sample_stem(population, rng), Catch::Contains("weights"));
}

TEST_CASE("diameter classes share templates at equal probability and keep the mean", "[population]") {
  StemPopulation population;
  population.diameter_cv = 0.05;
  const DiameterClasses classes = diameter_classes(population, 3);
  REQUIRE(classes.representatives.size() == 3);
  REQUIRE(classes.edges.size() == 2);
  const double mean_rep =
      (classes.representatives[0] + classes.representatives[1] + classes.representatives[2]) / 3.0;
  CHECK(relative(mean_rep, population.diameter_mean) < 1e-12);
  CHECK(relative(classes.representatives[1], population.diameter_mean) < 1e-12);
  for (std::size_t k = 0; k < 3; ++k) {
    CHECK(classes.class_of(classes.representatives[k]) == k);
    CHECK(classes.quantize(classes.representatives[k]) == classes.representatives[k]);
  }

  std::mt19937_64 rng(3);
  std::size_t counts[3] = {0, 0, 0};
  constexpr int kDraws = 30000;
  for (int i = 0; i < kDraws; ++i) ++counts[classes.class_of(sample_stem(population, rng).diameter)];
  for (std::size_t c : counts) CHECK(relative(static_cast<double>(c) / kDraws, 1.0 / 3.0) < 0.03);

  population.diameter_cv = 0.0;
  const DiameterClasses single = diameter_classes(population, 3);
  for (double d : single.representatives) CHECK(d == population.diameter_mean);
  CHECK_THROWS_WITH(diameter_classes(population, 0), Catch::Contains("count"));
}
