// The single-piece rigs (drop, slide, roll) against closed-form answers: rebound height e^2 h, sliding
// at tan(alpha) = mu_s plus the kinematic detection lag, tipping not before the static limit, rolling
// speed at the foot and distance under the energy-balance bound. Shipped configs with small overrides.
#include <catch2/catch.hpp>
#include <cmath>
#include <string>

#include "experiments/config.hpp"
#include "experiments/rig.hpp"
#include "experiments/rigs/drop.hpp"
#include "experiments/rigs/roll.hpp"
#include "experiments/rigs/slide.hpp"

using namespace demcal::experiments;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegree = kPi / 180.0;
constexpr double kG = 9.81;

Config paper_config(const std::string& name) {
  return Config::load(std::string(DEMCAL_SOURCE_DIR) + "/experiments/paper/" + name);
}

RunContext context(std::uint64_t seed) {
  RunContext ctx;
  ctx.seed = seed;
  return ctx;
}

double degrees(double radians) { return radians / kDegree; }

}  // namespace

TEST_CASE("drop: a sphere rebounds to e^2 h", "[rig][drop]") {
  for (double e : {0.321, 0.7}) {
    INFO("e = " << e);
    Config cfg = paper_config("drop.toml");
    cfg.set("rig.shape", "sphere");
    cfg.set("contact.stem-steel.restitution", e);
    cfg.set("engine.timestep", 1e-6);  // some 300 steps per impact: restitution resolved
    const RigResult r = run_drop(cfg, context(7));
    const double h = 0.200;
    CHECK(r.observables.at("rebound_height_mm") == Approx(e * e * h * 1e3).epsilon(0.02));
  }
}

TEST_CASE("drop: a stem landing flat rebounds close to e^2 h", "[rig][drop]") {
  // Several coarse-skin members land together; each damps with its stiffness share of the body mass.
  const double e = 0.321, h = 0.200;
  for (std::uint64_t seed : {1u, 2u}) {
    INFO("seed " << seed);
    const Config cfg = paper_config("drop.toml");  // Table 5 values, coarse 15 mm stem, axis horizontal
    const RigResult r = run_drop(cfg, context(seed));
    CHECK(r.observables.at("rebound_height_mm") == Approx(e * e * h * 1e3).epsilon(0.10));
    CHECK(r.info.at("members_per_piece").get<int>() > 1);
  }
}

TEST_CASE("drop: the pose comes from the seed alone", "[rig][drop]") {
  Config cfg = paper_config("drop.toml");
  cfg.set("rig.shape", "sphere");
  cfg.set("rig.tilt_spread_deg", 30.0);
  const RigResult a = run_drop(cfg, context(11)), b = run_drop(cfg, context(11)),
                  c = run_drop(cfg, context(12));
  CHECK(a.info.at("tilt_deg").get<double>() == b.info.at("tilt_deg").get<double>());
  CHECK(a.observables.at("rebound_height_mm") == b.observables.at("rebound_height_mm"));
  CHECK(a.info.at("tilt_deg").get<double>() != c.info.at("tilt_deg").get<double>());
  CHECK(std::abs(a.info.at("tilt_deg").get<double>()) <= 30.0);
}

TEST_CASE("slide: a block slides when tan(alpha) passes mu_s", "[rig][slide]") {
  // A flat-ended coarse piece on a plane: all contacts share the plate normal, so it can hold up to
  // tan(alpha) = mu_s and no further. Past that it accelerates at g w t / cos(alpha_s) on the plate
  // turning at w, so it reaches the slide threshold s after t = (6 s cos(alpha_s) / (g w))^(1/3).
  const double rate = 2.0 * kDegree, threshold = 5e-4;
  for (double mu : {0.3, 0.6}) {
    INFO("mu_s = " << mu);
    Config cfg = paper_config("slide.toml");
    cfg.set("contact.stem-steel.static_friction", mu);
    // Big skin spheres: fewer members and a longer step; the piece stays a block.
    cfg.set("particle.skin_sphere_diameter", 3.5e-3);
    const RigResult r = run_slide(cfg, context(3));
    const double alpha_s = std::atan(mu);
    const double lag = rate * std::cbrt(6 * threshold * std::cos(alpha_s) / (kG * rate));
    REQUIRE(r.observables.at("tipped") == 0.0);
    const double angle = r.observables.at("sliding_angle_deg");
    CHECK(std::abs(angle - degrees(alpha_s)) < 1.0);
    CHECK(angle == Approx(degrees(alpha_s + lag)).margin(0.1));
  }
}

TEST_CASE("slide: a short rounded piece tips end over end, not before its static limit", "[rig][slide]") {
  // A 10 mm chain of 7 mm spheres rests on its end spheres' lowest points, (L - d) / 2 from the centre
  // of mass along the axis and d / 2 below it: it tips once tan(alpha) > (L - d) / d, well before it
  // would slide at mu_s = 0.6.
  const double length = 0.010, d = 0.007, mu = 0.6;
  Config cfg = paper_config("slide.toml");
  cfg.set("particle.resolution", "chain");
  cfg.set("particle.flat_ends", "false");
  cfg.set("rig.length", length);
  cfg.set("contact.stem-steel.static_friction", mu);
  const RigResult r = run_slide(cfg, context(5));
  CHECK(r.observables.at("tipped") == 1.0);
  CHECK(std::isnan(r.observables.at("sliding_angle_deg")));
  const double stop = r.info.at("stop_angle_deg").get<double>();
  CHECK(stop > degrees(std::atan((length - d) / d)));
  CHECK(stop < degrees(std::atan(mu)));
}

TEST_CASE("roll: a round piece reaches the foot at the energy-balance speed and stops short of L_max",
          "[rig][roll]") {
  // The shipped roll config uses the chain model: exactly round across its axis. Constant-torque
  // resistance takes mu_r Fn per unit distance, so with I = m R^2 / 2 the centre of mass passes over the
  // foot (after the contact has rolled S - R tan(beta)) at v^2 = 2 g (S - R tan(beta))
  // (sin(beta) - mu_r cos(beta)) / 1.5, and on the plate it rolls at most L_max = S sin(beta)/mu_r -
  // S cos(beta); the kink at the foot costs some speed, so it stops a little short.
  const double beta = 20.0 * kDegree, S = 0.030, R = 0.0035;
  double previous = 1e9;
  for (double mu_r : {0.05, 0.078, 0.11}) {
    INFO("mu_r = " << mu_r);
    Config cfg = paper_config("roll.toml");
    cfg.set("contact.stem-steel.rolling_friction", mu_r);
    const RigResult r = run_roll(cfg, context(1));
    const double foot_speed =
        std::sqrt(2 * kG * (S - R * std::tan(beta)) * (std::sin(beta) - mu_r * std::cos(beta)) / 1.5);
    CHECK(r.info.at("speed_at_foot_m_s").get<double>() == Approx(foot_speed).epsilon(0.01));
    const double bound_mm = (S * std::sin(beta) / mu_r - S * std::cos(beta)) * 1e3;
    CHECK(r.info.at("energy_bound_mm").get<double>() == Approx(bound_mm).epsilon(1e-9));
    const double distance = r.observables.at("rolling_distance_mm");
    CHECK(distance < bound_mm);
    CHECK(distance > 0.6 * bound_mm);
    CHECK(distance < previous);
    previous = distance;
  }
}

TEST_CASE("roll: a piece whose rolling resistance beats the slope stays on the incline", "[rig][roll]") {
  // Rolling needs tan(beta) > mu_r; tan(20 deg) = 0.36.
  Config cfg = paper_config("roll.toml");
  cfg.set("contact.stem-steel.rolling_friction", 0.5);
  const RigResult r = run_roll(cfg, context(1));
  CHECK(r.observables.at("rolling_distance_mm") == 0.0);
  CHECK(r.info.at("stopped_on_incline").get<bool>());
}

TEST_CASE("single-piece rigs register by name and run through the replicate harness", "[rig]") {
  register_drop_rig();
  register_slide_rig();
  register_roll_rig();
  register_drop_rig();  // a second call is harmless
  for (const char* name : {"drop", "slide", "roll"}) CHECK_NOTHROW(find_rig(name));
  Config cfg = paper_config("drop.toml");
  cfg.set("rig.shape", "sphere");
  const ReplicateSummary s = run_replicates(cfg, 1, 2, 1);
  REQUIRE(s.observables.count("rebound_height_mm") == 1);
  CHECK(s.observables.at("rebound_height_mm").n == 2);
}

TEST_CASE("single-piece rigs reject misspelt keys and unknown materials", "[rig]") {
  Config misspelt = paper_config("drop.toml");
  misspelt.set("rig.drop_hieght", 0.1);
  CHECK_THROWS_AS(run_drop(misspelt, context(1)), ConfigError);
  Config material = paper_config("roll.toml");
  material.set("rig.plate_material", "glass");
  CHECK_THROWS_WITH(run_roll(material, context(1)), Catch::Contains("rig.plate_material"));
  Config rate = paper_config("slide.toml");
  rate.set("rig.tilt_rate_deg_s", -1.0);
  CHECK_THROWS_WITH(run_slide(rate, context(1)), Catch::Contains("rig.tilt_rate_deg_s"));
}
