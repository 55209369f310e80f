#include <catch2/catch.hpp>
#include <cmath>
#include <memory>
#include <random>
#include <string>

#include "dem/system.hpp"
#include "experiments/config.hpp"
#include "experiments/rigs/particle_factory.hpp"
#include "experiments/rigs/screw.hpp"
#include "experiments/rigs/screw_feed.hpp"
#include "experiments/rigs/screw_flow.hpp"
#include "experiments/rigs/screw_geometry.hpp"
#include "experiments/scene.hpp"

using namespace demcal::experiments;
using demcal::dem::Vec3;

namespace {

// A fast screw: chain pieces (2 to 5 spheres), a 2-pitch tube (the feed pitch and one conveying
// pitch), half the shipped fill, a coarse auger mesh and a long time step. `extra` adds [rig] lines.
Config fast_screw(double rpm, const std::string& extra) {
  const std::string text =
      "include = [\"materials.toml\"]\n"
      "[rig]\n"
      "name = \"screw\"\n"
      "tube_length = 0.16\n"
      "segments_per_turn = 36\n"
      "radial_segments = 2\n"
      "fill_ratio = 0.15\n"
      "flow_bin_s = 0.25\n"
      "check_interval_s = 0.004\n"
      "speed_rpm = " +
      std::to_string(rpm) + "\n" + extra +
      "[particle]\n"
      "resolution = \"chain\"\n"
      "flat_ends = false\n"
      "[engine]\n"
      "rayleigh_fraction = 0.4\n";
  return Config::parse(text, std::string(DEMCAL_SOURCE_DIR) + "/experiments/paper/test_screw.toml");
}

RigResult run(const Config& cfg, std::uint64_t seed = 11) {
  RunContext ctx;
  ctx.seed = seed;
  return run_screw(cfg, ctx);
}

// One turn at 60 rpm after the prefill has settled, shared by the tests that read it.
const RigResult& run_at_60_rpm() {
  static const RigResult r = run(fast_screw(60.0, "steady_after_s = 0.5\nwindow_turns = 1\n"));
  return r;
}

double info(const RigResult& r, const char* key) { return r.info.at(key).get<double>(); }

// Mass under the flow series: the bins tile (0, t_end], so each length follows from its centre.
double series_mass(const std::vector<std::pair<double, double>>& series) {
  double start = 0, mass = 0;
  for (const auto& [centre, flow] : series) {
    const double length = 2 * (centre - start);
    mass += flow * length;
    start += length;
  }
  return mass;
}

}  // namespace

TEST_CASE("outlet flow meter: bins tile the run and hold every discharged piece", "[screw]") {
  OutletFlowMeter meter(0.5);
  meter.record(0.1, 1.0);
  meter.record(0.5, 2.0);  // on a bin edge: belongs to the bin it closes
  meter.record(0.7, 4.0);
  meter.record(1.6, 8.0);
  CHECK(meter.total_mass() == 15.0);
  CHECK(meter.pieces() == 4);
  CHECK(meter.mass_between(0.5, 1.6) == 12.0);
  CHECK(meter.mean_flow(0.5, 1.5) == Approx(4.0));

  // t_end = 1.7: three full bins, and the 0.2 s remainder (under half a bin) joins the third.
  const auto s = meter.series(1.7);
  REQUIRE(s.size() == 3);
  CHECK(s[0].first == Approx(0.25));
  CHECK(s[0].second == Approx(3.0 / 0.5));
  CHECK(s[1].second == Approx(4.0 / 0.5));
  CHECK(s[2].first == Approx(1.35));
  CHECK(s[2].second == Approx(8.0 / 0.7));
  CHECK(series_mass(s) == Approx(15.0));
  // t_end = 1.8: the 0.3 s remainder is a bin of its own.
  const auto longer = meter.series(1.8);
  REQUIRE(longer.size() == 4);
  CHECK(longer[3].second == Approx(8.0 / 0.3));
  CHECK(series_mass(longer) == Approx(15.0));

  CHECK_THROWS_AS(OutletFlowMeter(0.0), std::invalid_argument);
  CHECK_THROWS_AS(meter.record(1.0, 1.0), std::invalid_argument);  // time went back
}

TEST_CASE("screw geometry: free volume and the conveying turn", "[screw]") {
  ScrewConveyorGeometry g;
  const double pi = demcal::dem::kPi;
  // Tube section minus shaft, minus the blade's annulus times its share of a pitch (3.5 / 80).
  const double per_metre =
      pi / 4 * (0.086 * 0.086 - 0.032 * 0.032) - pi / 4 * (0.080 * 0.080 - 0.032 * 0.032) * 0.0035 / 0.080;
  CHECK(g.free_volume(0.0, 0.08) == Approx(0.08 * per_metre));
  CHECK(g.free_volume(0.2, 0.5) == Approx(0.04 * per_metre));  // clipped at the tube end
  CHECK(g.swept_volume_per_turn() == Approx(pi / 4 * (0.086 * 0.086 - 0.032 * 0.032) * 0.08));

  // A right-handed blade conveys along +x when it turns clockwise seen from the outlet (omega along
  // -x); the left-handed one the other way; the magnitude is 2 pi rpm / 60.
  const Vec3 w = conveying_angular_velocity(g, 60.0);
  CHECK(w.x() == Approx(-2 * pi));
  CHECK(w.y() == Approx(0.0).margin(1e-12));
  CHECK(w.z() == Approx(0.0).margin(1e-12));
  g.auger.right_handed = false;
  CHECK(conveying_angular_velocity(g, 30.0).x() == Approx(pi));

  ScrewConveyorGeometry tight;
  tight.tube_diameter = 0.079;  // blade would cut the tube
  CHECK_THROWS_AS(check_geometry(tight), std::invalid_argument);
}

TEST_CASE("screw feed places pieces clear of each other, the tube and the blade", "[screw]") {
  const Config cfg = fast_screw(0.0, "duration_s = 1.0\n");
  Scene scene = read_scene(cfg, 1);
  demcal::dem::System sys(scene.materials, scene.settings);
  ScrewConveyorGeometry g;
  g.tube_length = 0.16;
  const ScrewWalls walls = add_screw_walls(sys, g, scene.material("steel"), scene.material("steel"));
  const int stem = scene.material("stem");
  ParticleFactory factory(sys, scene.particle, stem);
  ScrewFeedSettings fs;
  fs.x_max = g.inlet_length;
  fs.tube_radius = g.tube_radius();
  fs.z_min = 0.0;
  fs.target_mass = 0.01;  // about 28 pieces
  fs.max_pieces_per_feed = 1000;
  ScrewFeeder feeder(sys, factory, stem, walls.auger, fs);
  std::mt19937_64 rng(5);
  const FeedReport f = feeder.feed(rng);
  REQUIRE(f.placed > 10);
  CHECK(f.mass == Approx(feeder.mass_fed()));
  // Tops up to the target and stops within one piece of it.
  CHECK(feeder.inlet_mass() >= fs.target_mass);
  CHECK(feeder.inlet_mass() < fs.target_mass + 0.5e-3);
  // Before the next interval nothing more is fed.
  CHECK(feeder.feed(rng).placed == 0);

  sys.step(1);
  for (int i = 0; i < sys.num_bodies(); ++i) {
    CHECK(sys.contact_count(i) == 0);
    CHECK(sys.wall_contact_count(i) == 0);
    const Vec3& p = sys.position(i);
    CHECK(p.z() >= 0.0);
    CHECK(p.x() < g.inlet_length);
  }
}

TEST_CASE("screw rig: mass is conserved and what reaches the outlet is what was removed", "[screw][rig]") {
  const RigResult& r = run_at_60_rpm();
  const double fed = info(r, "mass_fed_kg");
  const double discharged = info(r, "mass_discharged_kg");
  REQUIRE(discharged > 0);
  // The prefill brought the whole tube near the inlet's fill within its window.
  CHECK(info(r, "prefill_reached_kg") > 0.9 * info(r, "prefill_target_kg"));
  CHECK(info(r, "mass_removed_kg") == Approx(discharged).epsilon(1e-12));
  CHECK(info(r, "mass_in_conveyor_kg") + discharged == Approx(fed).epsilon(1e-12));
  CHECK(series_mass(r.series.at("mass_flow_kg_s")) == Approx(discharged).epsilon(1e-9));
  // 0.5 s and one turn at 60 rpm.
  CHECK(info(r, "simulated_time_s") == Approx(1.5).epsilon(1e-4));
}

TEST_CASE("screw rig: no mass reaches the outlet with the screw at rest", "[screw][rig]") {
  // Fed at the inlet only (no prefill): the pieces settle in compartments that end before the outlet.
  const RigResult r = run(fast_screw(0.0, "prefill_s = 0\nsteady_after_s = 0.5\nduration_s = 1.0\n"));
  CHECK(info(r, "mass_fed_kg") > 0.005);
  CHECK(info(r, "mass_discharged_kg") == 0.0);
  CHECK(r.observables.at("mass_flow_kg_s") == 0.0);
}

TEST_CASE("screw rig: the flow grows with speed below choking and stays under plug flow", "[screw][rig]") {
  // One whole turn each after the prefill has settled: 3 s at 20 rpm, 1 s at 60 rpm.
  const RigResult slow = run(fast_screw(20.0, "steady_after_s = 0.5\nwindow_turns = 1\n"));
  const RigResult& fast = run_at_60_rpm();
  const double q20 = slow.observables.at("mass_flow_kg_s");
  const double q60 = fast.observables.at("mass_flow_kg_s");
  INFO("flow at 20 rpm " << q20 << " kg/s, at 60 rpm " << q60 << " kg/s");
  CHECK(q20 > 0);
  // Flood-fed below choking the flow is nearly proportional to the speed (3x here).
  CHECK(q60 > 2.0 * q20);
  // Positive displacement: the blade moves the bed at most one pitch a turn, so the flow stays under
  // the mean mass per length of tube times pitch times speed.
  CHECK(q60 < info(fast, "holdup_plug_flow_kg_s"));
  CHECK(q20 < info(slow, "holdup_plug_flow_kg_s"));
}

TEST_CASE("screw rig: piece_length feeds a single length class", "[screw]") {
  const RigResult r =
      run(fast_screw(0.0, "prefill_s = 0\nsteady_after_s = 0\nduration_s = 0.01\npiece_length = 0.010\n"));
  REQUIRE(info(r, "pieces_fed") > 0);
  CHECK(info(r, "members_per_piece") == 2.0);  // a 10 mm chain piece is two 7 mm spheres
}

TEST_CASE("screw rig: config errors name the key", "[screw]") {
  const auto message = [](const Config& cfg) {
    try {
      run(cfg);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  CHECK_THAT(message(fast_screw(0.0, "window_turns = 1\n")), Catch::Contains("rig.duration_s"));
  CHECK_THAT(message(fast_screw(60.0, "duration_s = 1\nwindow_turns = 1\n")), Catch::Contains("not both"));
  CHECK_THAT(message(fast_screw(60.0, "tube_diameter = 0.07\n")), Catch::Contains("rig.tube_diameter"));
  CHECK_THAT(message(fast_screw(60.0, "speed_rmp = 30\n")), Catch::Contains("rig.speed_rmp"));
}
