// The physics start of the direct strategies: closed-form inverses of the single-piece rigs recover the
// parameters that made synthetic observables, the rig geometry comes from the rig configs, and the
// study keys that choose the start are checked.
#include <unistd.h>

#include <atomic>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <string>

#include "experiments/config.hpp"
#include "optimizers/direct/closed_form_inverses.hpp"
#include "optimizers/strategies/physics_start.hpp"
#include "optimizers/strategies/study_session.hpp"
#include "optimizers/study/study_loader.hpp"
#include "tests/support/temp_dir.hpp"

using namespace demcal::optimizers;
using demcal::experiments::ConfigError;

namespace {

constexpr double kDeg = 180.0 / M_PI;

// Forward models of the idealised tests the inverses assume.
double rebound_mm(double e, double drop_height_m) { return e * e * drop_height_m * 1e3; }
double sliding_deg(double mu) { return std::atan(mu) * kDeg; }
double rolling_mm(double mu_r, double incline_deg, double slope_m) {
  const double b = incline_deg / kDeg;
  return (slope_m * std::sin(b) / mu_r - slope_m * std::cos(b)) * 1e3;
}

struct TempDir : demcal::testing::TempDir {
  TempDir() : demcal::testing::TempDir("demcal-start-test") {}
};

// Rig files with geometry unlike the shipped one, so that the test sees it read from them.
void write_rigs(const TempDir& dir) {
  dir.write("drop.toml", "[rig]\nname = \"drop\"\ndrop_height = 0.5\n");
  dir.write("slide.toml", "[rig]\nname = \"slide\"\n");
  dir.write("roll.toml", "[rig]\nname = \"roll\"\nincline_deg = 25.0\nincline_distance = 0.04\n");
  dir.write("repose.toml", "[rig]\nname = \"repose\"\n");
}

std::string study_text(double rebound, double sliding, double rolling, double repose,
                       const std::string& extra = "") {
  return R"(name = "start"
[rigs.drop]
config = "drop.toml"
[rigs.slide]
config = "slide.toml"
[rigs.roll]
config = "roll.toml"
[rigs.repose]
config = "repose.toml"
[[parameters]]
name = "e1"
key = "contact.stem-steel.restitution"
bounds = [0.1, 0.9]
[[parameters]]
name = "mu1"
key = "contact.steel-stem.static_friction"
bounds = [0.1, 0.9]
[[parameters]]
name = "mur1"
key = "contact.stem-steel.rolling_friction"
bounds = [0.01, 0.15]
[[parameters]]
name = "e2"
key = "contact.stem-stem.restitution"
bounds = [0.1, 0.7]
[[parameters]]
name = "mu2"
key = "contact.stem-stem.static_friction"
bounds = [0.1, 0.8]
[[parameters]]
name = "mur2"
key = "contact.stem-stem.rolling_friction"
bounds = [0.005, 0.12]
[[measurements]]
rig = "drop"
observable = "rebound_height_mm"
value = )" +
         std::to_string(rebound) +
         R"(
spread = 2.0
error = "standardised"
[[measurements]]
rig = "slide"
observable = "sliding_angle_deg"
value = )" +
         std::to_string(sliding) +
         R"(
spread = 1.5
error = "standardised"
[[measurements]]
rig = "roll"
observable = "rolling_distance_mm"
value = )" +
         std::to_string(rolling) +
         R"(
spread = 16.0
error = "standardised"
[[measurements]]
rig = "repose"
observable = "repose_angle_deg"
value = )" +
         std::to_string(repose) +
         R"(
cv = 0.0313
error = "standardised"
)" + extra;
}

std::string message_of(const std::filesystem::path& file) {
  try {
    load_study(file);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "<no ConfigError>";
}

}  // namespace

TEST_CASE("closed-form inverses undo their forward models", "[physics_start]") {
  CHECK(restitution_from_rebound(rebound_mm(0.321, 0.2) * 1e-3, 0.2) == Approx(0.321).epsilon(1e-12));
  CHECK(restitution_from_rebound(0.3, 0.2) == 1.0);  // a rebound above the drop height is clamped
  CHECK(static_friction_from_sliding_angle(sliding_deg(0.589)) == Approx(0.589).epsilon(1e-12));
  CHECK(rolling_friction_from_rolling_distance(rolling_mm(0.078, 20.0, 0.03) * 1e-3, 20.0, 0.03) ==
        Approx(0.078).epsilon(1e-12));
  // The study's puzzle (design notes): L = 161.32 mm on its 30 mm, 20 degree incline gives 0.054.
  CHECK(rolling_friction_from_rolling_distance(0.16132, 20.0, 0.03) == Approx(0.0542).margin(5e-4));
  CHECK(static_friction_from_repose_angle(27.24) == Approx(0.5148).margin(1e-4));
  CHECK_THROWS_AS(restitution_from_rebound(0.01, 0.0), std::invalid_argument);
  CHECK_THROWS_AS(rolling_friction_from_rolling_distance(0.1, 90.0, 0.03), std::invalid_argument);
}

TEST_CASE("the physics start recovers the stem-steel parameters of synthetic observables",
          "[physics_start]") {
  TempDir dir;
  write_rigs(dir);
  const double e = 0.321, mu = 0.589, mur = 0.078, mu2 = 0.35;
  const auto file = dir.write("study.toml", study_text(rebound_mm(e, 0.5), sliding_deg(mu),
                                                       rolling_mm(mur, 25.0, 0.04), sliding_deg(mu2)));
  const StudyDefinition def = load_study(file);
  CHECK(def.direct.start == StartKind::physics);  // the default
  const StartPoint start = physics_start(def, def.study);
  REQUIRE(start.x.size() == 6);
  // The values are written with six decimals, hence the tolerance.
  CHECK(start.x[0] == Approx(e).margin(1e-5));
  CHECK(start.x[1] == Approx(mu).margin(1e-5));  // "steel-stem" names the same pair
  CHECK(start.x[2] == Approx(mur).margin(1e-5));
  CHECK(start.x[3] == Approx(0.4));  // no inverse: the centre of [0.1, 0.7]
  CHECK(start.x[4] == Approx(mu2).margin(1e-5));
  CHECK(start.x[5] == Approx(0.0625));
  CHECK(start.sources[0].find("sqrt(h'/h)") != std::string::npos);
  CHECK(start.sources[3] == "centre of the range");

  // With the shipped geometry instead (20 degrees, 30 mm) the same distance reads as another mu_r:
  // the geometry really comes from roll.toml.
  CHECK(rolling_friction_from_rolling_distance(rolling_mm(mur, 25.0, 0.04) * 1e-3, 20.0, 0.03) !=
        Approx(mur).margin(1e-3));
}

TEST_CASE("physics start values outside the bounds are clamped; named values and centre replace them",
          "[physics_start]") {
  TempDir dir;
  write_rigs(dir);
  // A rebound of 2 mm from 0.5 m is e = 0.063 (below 0.1), a 5 degree slide mu_s = 0.087 (below 0.1),
  // a 2 mm roll mu_r above 0.15.
  const auto file = dir.write("study.toml", study_text(2.0, 5.0, 2.0, 27.24, R"(
[ceres]
start = {e2 = 0.3, mu1 = 0.5}
[nlopt]
start = "centre"
)"));
  const StudyDefinition def = load_study(file);
  const StartPoint start = physics_start(def, def.study);
  CHECK(start.x[0] == 0.1);
  CHECK(start.x[1] == 0.1);
  CHECK(start.x[2] == 0.15);
  CHECK(start.sources[0].find("clamped") != std::string::npos);

  REQUIRE(def.nlopt.start.has_value());
  CHECK(*def.nlopt.start == StartKind::centre);
  CHECK(!def.ceres.start.has_value());
  const StartPoint ceres = direct_start(def, def.study, StartKind::physics, def.ceres.start_values);
  CHECK(ceres.x[3] == 0.3);
  CHECK(ceres.x[1] == 0.5);
  CHECK(ceres.x[4] == Approx(0.5148).margin(1e-4));
  const StartPoint centre = direct_start(def, def.study, StartKind::centre, {});
  CHECK(centre.x[0] == Approx(0.5));
  CHECK(centre.x[4] == Approx(0.45));
}

TEST_CASE("[direct] start and replicates are checked, naming the file and the key", "[physics_start]") {
  TempDir dir;
  write_rigs(dir);
  const auto bad_kind = dir.write("bad.toml", study_text(20, 30, 100, 25, "[direct]\nstart = \"middle\"\n"));
  const std::string m = message_of(bad_kind);
  CHECK(m.find("bad.toml") != std::string::npos);
  CHECK(m.find("direct.start") != std::string::npos);
  CHECK(m.find("physics") != std::string::npos);

  const auto bad_rig =
      dir.write("rig.toml", study_text(20, 30, 100, 25, "[direct]\nreplicates = {drop = 1, heap = 2}\n"));
  const std::string r = message_of(bad_rig);
  CHECK(r.find("direct.replicates.heap") != std::string::npos);
  CHECK(r.find("not a rig") != std::string::npos);

  const auto bad_count =
      dir.write("count.toml", study_text(20, 30, 100, 25, "[direct]\nreplicates = {drop = 0}\n"));
  CHECK(message_of(bad_count).find("direct.replicates.drop") != std::string::npos);

  const auto good = dir.write(
      "good.toml", study_text(20, 30, 100, 25, "[direct]\nstart = \"centre\"\nreplicates = {roll = 1}\n"));
  const StudyDefinition def = load_study(good);
  CHECK(def.direct.start == StartKind::centre);
  CHECK(def.direct.replicates.at("roll") == 1);
}

TEST_CASE("the direct strategies start at the physics start and run their own replicates",
          "[physics_start]") {
  TempDir dir;
  write_rigs(dir);
  const double e = 0.321, mu = 0.589, mur = 0.078;
  // The repose "rig" below gives atan(mu2) + 100 mur2 degrees; the measurement is made at mu2 = 0.3,
  // mur2 = 0.03, so the physics start (mu2 = tan(angle)) overestimates mu2, as a real heap would.
  const double repose = sliding_deg(0.3) + 3.0;
  const auto file = dir.write(
      "study.toml", study_text(rebound_mm(e, 0.5), sliding_deg(mu), rolling_mm(mur, 25.0, 0.04), repose, R"(
[nlopt]
max_evaluations = 1
local_uncertainty = false
[direct]
replicates = {drop = 1}
)"));
  // Three replicates everywhere unless [direct] says otherwise.
  std::string text;
  {
    std::ifstream in(file);
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  for (const char* rig : {"drop", "slide", "roll", "repose"}) {
    const std::string from = std::string("config = \"") + rig + ".toml\"\n";
    text.replace(text.find(from), from.size(), from + "replicates = 3\n");
  }
  dir.write("study.toml", text);
  const StudyDefinition def = load_study(file);

  std::mutex mutex;
  std::map<std::string, std::set<std::uint64_t>> seeds;
  SessionOptions options;
  options.threads = 1;
  options.run = [&](const demcal::objectives::RunRequest& r) -> demcal::objectives::Observables {
    {
      std::lock_guard lock(mutex);
      seeds[r.rig].insert(r.seed);
    }
    const auto& p = r.parameters;
    if (r.rig == "drop")
      return {{"rebound_height_mm", rebound_mm(p.at("contact.stem-steel.restitution"), 0.5)}};
    if (r.rig == "slide")
      return {{"sliding_angle_deg", sliding_deg(p.at("contact.steel-stem.static_friction"))}};
    if (r.rig == "roll")
      return {{"rolling_distance_mm", rolling_mm(p.at("contact.stem-steel.rolling_friction"), 25.0, 0.04)}};
    return {{"repose_angle_deg", sliding_deg(p.at("contact.stem-stem.static_friction")) +
                                     100.0 * p.at("contact.stem-stem.rolling_friction")}};
  };
  const SessionResult s = run_session(def, parse_strategy_list("nlopt:LN_BOBYQA", def), options);
  const StrategyResult& r = s.strategies.at(0);
  // One evaluation: the start itself, with the stem-steel parameters already at the truth.
  CHECK(r.details["start"]["kind"] == "physics");
  CHECK(r.parameters.at("e1") == Approx(e).margin(1e-5));
  CHECK(r.parameters.at("mu1") == Approx(mu).margin(1e-5));
  CHECK(r.parameters.at("mur1") == Approx(mur).margin(1e-5));
  CHECK(r.parameters.at("mu2") == Approx(std::tan(repose / kDeg)).margin(1e-5));
  CHECK(r.observables[0].rel_error == Approx(0.0).margin(1e-6));
  CHECK(r.observables[3].rel_error > 0.05);  // the centre's mur2 = 0.0625 and the high mu2 overshoot
  // The drop ran one replicate per point, the others the three of [rigs].
  CHECK(seeds["drop"].size() == 1);
  CHECK(seeds["slide"].size() == 3);
  CHECK(r.details["replicates"]["drop"] == 1);
  CHECK(r.rig_runs == 1 + 3 + 3 + 3);
}
