#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "dem/system.hpp"
#include "experiments/config.hpp"
#include "experiments/rigs/heap_angle.hpp"
#include "experiments/rigs/particle_factory.hpp"
#include "experiments/rigs/repose.hpp"
#include "experiments/scene.hpp"

using namespace demcal::experiments;
using demcal::dem::Vec3;

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

// Sphere centres drawn uniformly inside a heap whose surface height above the floor is
// h - rho * tan(angle(side)), where the side is +X (x > 0) or -X; apex at `apex` (x, y).
struct SyntheticHeap {
  std::vector<Vec3> centres;
  std::vector<double> radii;
};

SyntheticHeap sample_heap(double angle_px_deg, double angle_mx_deg, double height, double sphere_radius,
                          int count, const Vec3& apex, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const double tan_px = std::tan(angle_px_deg * kDeg), tan_mx = std::tan(angle_mx_deg * kDeg);
  const double reach = height / std::min(tan_px, tan_mx);
  SyntheticHeap heap;
  while (static_cast<int>(heap.centres.size()) < count) {
    const Vec3 p(reach * (2 * unit_uniform(rng) - 1), reach * (2 * unit_uniform(rng) - 1),
                 height * unit_uniform(rng));
    const double rho = std::hypot(p.x(), p.y());
    const double surface = height - rho * (p.x() >= 0 ? tan_px : tan_mx);
    if (p.z() > surface) continue;
    heap.centres.push_back(p + Vec3(apex.x(), apex.y(), 0));
    heap.radii.push_back(sphere_radius);
  }
  return heap;
}

std::string repose_test_config(double stem_friction, double stem_rolling, int pieces) {
  return R"(include = [")" DEMCAL_SOURCE_DIR R"(/experiments/paper/materials.toml"]
[engine]
rayleigh_fraction = 0.5
[particle]
resolution = "chain"
flat_ends = false
[contact.stem-stem]
restitution = 0.21
static_friction = )" +
         std::to_string(stem_friction) +
         R"(
rolling_friction = )" +
         std::to_string(stem_rolling) +
         R"(
[rig]
name = "repose"
cylinder_diameter = 0.05
cylinder_height = 0.1
pieces = )" +
         std::to_string(pieces) + "\n";
}

RigResult run_test_repose(double stem_friction, double stem_rolling, std::uint64_t seed, int pieces = 60) {
  const Config cfg =
      Config::parse(repose_test_config(stem_friction, stem_rolling, pieces), "repose-test.toml");
  RunContext ctx;
  ctx.seed = seed;
  return run_repose(cfg, ctx);
}

double mean_angle(double stem_friction, double stem_rolling) {
  double sum = 0;
  for (const std::uint64_t seed : {1u, 2u})
    sum += run_test_repose(stem_friction, stem_rolling, seed).observables.at("repose_angle_deg");
  return sum / 2;
}

}  // namespace

TEST_CASE("heap_angle recovers the angle of sampled cones on every side", "[repose][heap_angle]") {
  for (const double angle : {30.0, 40.0}) {
    const double height = 0.06;
    const SyntheticHeap heap = sample_heap(angle, angle, height, 1.25e-3, 40000, Vec3(0.004, -0.003, 0), 7);
    HeapAngleSettings settings;
    settings.centre = Vec3(0.004, -0.003, 0);
    const HeapAngles h = measure_heap_angles(heap.centres, heap.radii, settings);
    INFO("cone of " << angle << " deg");
    CHECK(h.px.angle_deg == Approx(angle).margin(1.0));
    CHECK(h.mx.angle_deg == Approx(angle).margin(1.0));
    CHECK(h.py.angle_deg == Approx(angle).margin(1.0));
    CHECK(h.my.angle_deg == Approx(angle).margin(1.0));
    CHECK(h.mean_deg == Approx(angle).margin(1.0));
    CHECK(h.px.points == settings.samples);
    // The tallest sphere top lies within a few sphere radii below the apex plus one radius.
    CHECK(h.heap_height <= height + 1.25e-3 + 1e-12);
    CHECK(h.heap_height > height - 5e-3);
  }
}

TEST_CASE("heap_angle measures each side on its own silhouette", "[repose][heap_angle]") {
  // +X half at 30 deg, -X half at 40 deg: the XZ silhouette shows both; along Y the flatter half reaches
  // further out at every height, so both Y sides show 30 deg.
  const SyntheticHeap heap = sample_heap(30.0, 40.0, 0.05, 1.0e-3, 40000, Vec3::Zero(), 11);
  const HeapAngles h = measure_heap_angles(heap.centres, heap.radii);
  CHECK(h.px.angle_deg == Approx(30.0).margin(1.0));
  CHECK(h.mx.angle_deg == Approx(40.0).margin(1.0));
  CHECK(h.py.angle_deg == Approx(30.0).margin(1.0));
  CHECK(h.my.angle_deg == Approx(30.0).margin(1.0));
  CHECK(h.mean_deg == Approx((30.0 * 3 + 40.0) / 4).margin(1.0));
}

TEST_CASE("heap_angle rejects bad input and reports an empty heap as not measurable",
          "[repose][heap_angle]") {
  const HeapAngles empty = measure_heap_angles({}, {});
  CHECK(std::isnan(empty.mean_deg));
  CHECK(std::isnan(empty.px.angle_deg));
  CHECK_THROWS_AS(measure_heap_angles({Vec3::Zero()}, {}), std::invalid_argument);
  HeapAngleSettings bad;
  bad.band_low = 0.8;
  bad.band_high = 0.2;
  CHECK_THROWS_AS(measure_heap_angles({Vec3::Zero()}, {1e-3}, bad), std::invalid_argument);
}

TEST_CASE("segment_distance matches hand-computed configurations", "[repose][factory]") {
  // Crossing skew segments one unit apart in z.
  CHECK(segment_distance(Vec3(-1, 0, 0), Vec3(1, 0, 0), Vec3(0, -1, 1), Vec3(0, 1, 1)) == Approx(1.0));
  // Parallel, offset along their length: end to end.
  CHECK(segment_distance(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(3, 2, 0), Vec3(5, 2, 0)) ==
        Approx(std::sqrt(4.0 + 4.0)));
  // Point to segment interior.
  CHECK(segment_distance(Vec3(0.5, 3, 0), Vec3(0.5, 3, 0), Vec3(0, 0, 0), Vec3(1, 0, 0)) == Approx(3.0));
  // Collinear overlapping segments touch.
  CHECK(segment_distance(Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(1, 0, 0), Vec3(3, 0, 0)) ==
        Approx(0.0).margin(1e-12));
}

TEST_CASE("the particle factory fills a region with non-overlapping pieces, reproducibly",
          "[repose][factory]") {
  const Config cfg = Config::parse(R"(include = [")" DEMCAL_SOURCE_DIR R"(/experiments/paper/materials.toml"]
)",
                                   "factory-test.toml");
  const Scene scene = read_scene(cfg, 1);
  auto fill = [&](std::uint64_t seed, std::vector<Vec3>& positions) {
    demcal::dem::System sys(scene.materials, scene.settings);
    ParticleFactory factory(sys, scene.particle, scene.material("stem"));
    std::mt19937_64 rng(seed);
    std::vector<PieceDraw> queue = factory.draw_count(60, rng);
    const FillRegion region = FillRegion::cylinder(Vec3(0, 0, 0.01), 0.03, 0.15);
    const PlacementReport report = factory.place(queue, region, rng);
    CHECK(report.placed == 60);
    CHECK(queue.empty());
    CHECK(sys.num_bodies() == 60);
    CHECK(factory.template_count() == 3);  // one per length class
    // No two members of different pieces overlap; every member lies in the region.
    double closest_gap = 1.0;
    bool all_inside = true;
    for (int a = 0; a < sys.num_members(); ++a) {
      const Vec3& p = sys.member_position(a);
      const double r = sys.member_radius(a);
      all_inside = all_inside && region.holds_ball(p, r);
      for (int b = a + 1; b < sys.num_members(); ++b)
        if (sys.member_body(a) != sys.member_body(b))
          closest_gap = std::min(closest_gap, (p - sys.member_position(b)).norm() - r - sys.member_radius(b));
    }
    CHECK(all_inside);
    CHECK(closest_gap >= 0.0);
    positions.clear();
    for (int i = 0; i < sys.num_bodies(); ++i) positions.push_back(sys.position(i));
  };
  std::vector<Vec3> first, again, other;
  fill(5, first);
  fill(5, again);
  fill(6, other);
  CHECK(first == again);
  CHECK(first != other);
}

TEST_CASE("the particle factory draws by mass and stops where the region is full", "[repose][factory]") {
  const Config cfg = Config::parse(R"(include = [")" DEMCAL_SOURCE_DIR R"(/experiments/paper/materials.toml"]
)",
                                   "factory-test.toml");
  const Scene scene = read_scene(cfg, 1);
  demcal::dem::System sys(scene.materials, scene.settings);
  ParticleFactory factory(sys, scene.particle, scene.material("stem"));
  std::mt19937_64 rng(3);
  std::vector<PieceDraw> queue = factory.draw_mass(0.05, rng);
  double mass = 0;
  for (const PieceDraw& d : queue) mass += d.mass;
  CHECK(mass >= 0.05);
  CHECK(mass - queue.back().mass < 0.05);
  // A box that holds few 7 mm pieces: placement stops and leaves the rest queued.
  const std::size_t drawn = queue.size();
  const PlacementReport report =
      factory.place(queue, FillRegion::box(Vec3(0, 0, 0), Vec3(0.03, 0.03, 0.03)), rng, 100);
  CHECK(report.placed > 0);
  CHECK(report.placed < drawn);
  CHECK(queue.size() == drawn - report.placed);
  CHECK(sys.num_bodies() == static_cast<int>(report.placed));
}

TEST_CASE("the repose rig reports every observable and rejects misspelt keys", "[repose][rig]") {
  const RigResult r = run_test_repose(0.5, 0.05, 1, 40);
  for (const char* name : {"repose_angle_deg", "repose_angle_px_deg", "repose_angle_mx_deg",
                           "repose_angle_py_deg", "repose_angle_my_deg", "heap_height_mm", "pieces"})
    CHECK(r.observables.count(name) == 1);
  CHECK(r.observables.at("pieces") <= 40);
  CHECK(r.observables.at("pieces") + r.info.at("pieces_removed").get<double>() == 40);
  CHECK(r.observables.at("heap_height_mm") > 7.0);  // at least one stem thick
  // The cylinder is lifted until its rim clears the heap.
  CHECK(r.info.at("lift").at("distance_mm").get<double>() > r.observables.at("heap_height_mm"));
  CHECK(r.info.at("timestep_s").get<double>() > 0);

  Config typo = Config::parse(repose_test_config(0.5, 0.05, 40), "typo.toml");
  typo.set("rig.lift_sped", 0.1);
  CHECK_THROWS_AS(run_repose(typo, RunContext{}), ConfigError);
  Config both = Config::parse(repose_test_config(0.5, 0.05, 40), "both.toml");
  both.set("rig.fill_mass", 0.01);
  CHECK_THROWS_WITH(run_repose(both, RunContext{}), Catch::Contains("rig.fill_mass"));
}

// Heaps of 60 chain pieces scatter by several degrees from seed to seed, so the contrasts are wide:
// over seeds 1..6 the angles were 14-19 deg against 26-39 deg (static friction 0.1 / 0.8) and 16-23 deg
// against 34-47 deg (rolling friction 0 / 0.2); the checks ask for less than half the gap of the
// two-seed means (about 10 deg in both).
TEST_CASE("the repose angle rises with stem-stem static friction", "[repose][rig]") {
  const double low = mean_angle(0.1, 0.1), high = mean_angle(0.8, 0.1);
  INFO("static friction 0.1: " << low << " deg, 0.8: " << high << " deg");
  CHECK(high > low + 4.0);
}

TEST_CASE("the repose angle rises with stem-stem rolling friction", "[repose][rig]") {
  const double low = mean_angle(0.5, 0.0), high = mean_angle(0.5, 0.2);
  INFO("rolling friction 0: " << low << " deg, 0.2: " << high << " deg");
  CHECK(high > low + 4.0);
}

TEST_CASE("the shipped heaps load, and the bench-sized one runs at a tenth of the stem moduli",
          "[repose][rig]") {
  const std::string dir = std::string(DEMCAL_SOURCE_DIR) + "/experiments/paper/";
  const Config materials = Config::load(dir + "materials.toml");
  const double measured_shear = materials.get_double("materials.stem.shear_modulus");
  // Runs a shipped heap with a token fill (every shipped key is still read and checked); its time step.
  auto timestep_of = [&](const std::string& name) {
    INFO(name);
    Config cfg = Config::load(dir + name);
    cfg.set("rig.pieces", "12");
    RunContext ctx;
    ctx.seed = 3;
    const RigResult r = run_repose(cfg, ctx);
    CHECK(r.observables.at("pieces") + r.info.at("pieces_removed").get<double>() == 12);
    return r.info.at("timestep_s").get<double>();
  };
  const double bench_step = timestep_of("repose.toml"),
               calibration_step = timestep_of("repose-calibration.toml");
  CHECK(Config::load(dir + "repose.toml").get_double("materials.stem.shear_modulus") ==
        Approx(0.1 * measured_shear));
  // The Rayleigh step grows as 1/sqrt(G): sqrt(10) for a tenth of the modulus.
  CHECK(bench_step / calibration_step == Approx(std::sqrt(10.0)).epsilon(0.02));
}
