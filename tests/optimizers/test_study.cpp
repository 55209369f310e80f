// Study files: what they define, the protocol defaults of the paper path, and errors that name the
// file, the line and the key.
#include <unistd.h>

#include <atomic>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "experiments/config.hpp"
#include "optimizers/study/study_loader.hpp"
#include "tests/support/reference_files.hpp"
#include "tests/support/temp_dir.hpp"

using namespace demcal::optimizers;
using demcal::experiments::Config;
using demcal::experiments::ConfigError;

namespace {

using demcal::testing::reference_file;

struct TempDir : demcal::testing::TempDir {
  TempDir() : demcal::testing::TempDir("demcal-study-test") {}
};

const char* kRigConfig = "[rig]\nname = \"none\"\n[contact.stem-steel]\nrestitution = 0.5\n";

// A complete study; line numbers of the keys the error tests break are noted.
std::string study_text() {
  return R"(name = "unit"
seed = 3
[rigs.drop]
config = "rig.toml"
replicates = 4
parameters = ["e1", "mu1", "mur1"]
set = ["contact.stem-steel.restitution=0.4"]
[rigs.slide]
config = "rig.toml"
[rigs.roll]
config = "rig.toml"
[rigs.repose]
config = "rig.toml"
replicates = 2

[[parameters]]
name = "e1"
key = "contact.stem-steel.restitution"
bounds = [0.1, 0.9]
[[parameters]]
name = "mu1"
key = "contact.stem-steel.static_friction"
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
value = 20.23
spread = 2.0
error = "standardised"
[[measurements]]
rig = "slide"
observable = "sliding_angle_deg"
value = 30.15
spread = 1.5
[[measurements]]
rig = "roll"
observable = "rolling_distance_mm"
value = 161.32
spread = 16.0
[[measurements]]
rig = "repose"
observable = "repose_angle_deg"
value = 27.24
cv = 0.0313
)";
}

std::string message_of(const std::filesystem::path& file) {
  try {
    load_study(file);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "<no ConfigError>";
}

// The study text with the first occurrence of `from` replaced.
std::string with(const std::string& from, const std::string& to) {
  std::string text = study_text();
  const auto at = text.find(from);
  REQUIRE(at != std::string::npos);
  return text.replace(at, from.size(), to);
}

}  // namespace

TEST_CASE("a study file defines rigs, parameters, measurements and the paper path's protocol", "[study]") {
  TempDir dir;
  dir.write("rig.toml", kRigConfig);
  const StudyDefinition def = load_study(dir.write("study.toml", study_text()));
  CHECK(def.name == "unit");
  CHECK(def.study.seed == 3);
  REQUIRE(def.study.rigs.size() == 4);
  CHECK(def.study.rigs[0].id == "drop");  // rigs are ordered by id
  CHECK(def.study.rigs[0].replicates == 4);
  CHECK(def.study.rigs[0].parameter_keys == std::vector<std::string>{"contact.stem-steel.restitution",
                                                                     "contact.stem-steel.static_friction",
                                                                     "contact.stem-steel.rolling_friction"});
  CHECK(def.study.rigs[1].id == "repose");
  CHECK(def.study.rigs[1].parameter_keys.empty());
  // --set overrides are applied to the rig's base config.
  CHECK(def.rig_configs.at("drop").get_double("contact.stem-steel.restitution") == 0.4);
  CHECK(def.rig_configs.at("slide").get_double("contact.stem-steel.restitution") == 0.5);

  REQUIRE(def.study.space.size() == 6);
  CHECK(def.study.space.parameter("mur2").lower == 0.005);
  REQUIRE(def.study.measurements.size() == 4);
  CHECK(def.study.measurements[0].kind == demcal::objectives::ErrorKind::standardised);
  CHECK(def.study.measurements[1].kind == demcal::objectives::ErrorKind::relative);
  CHECK(def.study.measurements[3].spread == Approx(0.0313 * 27.24).epsilon(1e-15));
  CHECK(std::isnan(def.measurement_cv[0]));
  CHECK(def.measurement_cv[3] == 0.0313);
  CHECK_FALSE(def.is_twin());
  CHECK(def.strategies == std::vector<std::string>{"paper", "nlopt:LN_BOBYQA", "ceres"});

  // Without [paper] settings the path is the study's: sweeps of drop, slide and roll at 0.1 (0.01)
  // steps, 15 replicates, and Table 1's steepest-ascent path with a 6-centre-point CCD.
  REQUIRE(def.paper.sweeps.size() == 3);
  CHECK(def.paper.sweeps[0].parameter == "e1");
  CHECK(def.paper.sweeps[0].rig == "drop");
  CHECK(def.paper.sweeps[0].observable == "rebound_height_mm");
  CHECK(def.paper.sweeps[1].from == 0.1);
  CHECK(def.paper.sweeps[1].to == 0.9);
  CHECK(def.paper.sweeps[2].from == 0.05);
  CHECK(def.paper.sweeps[2].to == 0.15);
  CHECK(def.paper.sweeps[2].step == 0.01);
  CHECK(def.paper.sweeps[2].replicates == 15);
  CHECK(def.paper.sweeps[0].uncalibrated_value == 0.0);
  const auto& sa = def.paper.steepest_ascent;
  CHECK(sa.rig == "repose");
  CHECK(sa.parameters == std::vector<std::string>{"e2", "mu2", "mur2"});
  CHECK(sa.start == std::vector<double>{0.15, 0.20, 0.01});
  CHECK(sa.step == std::vector<double>{0.10, 0.10, 0.02});
  CHECK(sa.steps == 6);
  CHECK(def.paper.ccd.centre_points == 6);
  CHECK_FALSE(def.paper.ccd.alpha.has_value());
}

TEST_CASE("a [truth] table makes a twin study", "[study]") {
  TempDir dir;
  dir.write("rig.toml", kRigConfig);
  const auto file = dir.write("twin.toml", study_text() + R"(
[truth]
e1 = 0.321
mu1 = 0.589
mur1 = 0.078
e2 = 0.21
mu2 = 0.24
mur2 = 0.03
[twin]
seed = 99
noise_scale = 0.5
)");
  const StudyDefinition def = load_study(file);
  REQUIRE(def.is_twin());
  CHECK(def.twin->truth.at("mur1") == 0.078);
  CHECK(def.twin->seed == 99);
  CHECK(def.twin->noise_scale == 0.5);
  // A twin study needs a noise size for every measurement.
  std::string text = study_text();
  const std::string roll_spread = "spread = 16.0\n";
  text.erase(text.find(roll_spread), roll_spread.size());
  dir.write("twin2.toml",
            text + "[truth]\ne1 = 0.3\nmu1 = 0.5\nmur1 = 0.05\ne2 = 0.2\nmu2 = 0.3\nmur2 = 0.03\n");
  CHECK_THAT(message_of(dir.path / "twin2.toml"),
             Catch::Contains("measurements.2.spread") && Catch::Contains("twin study adds bench-like noise"));
}

TEST_CASE("rig configs resolve next to the file that names them, also through an include", "[study]") {
  TempDir dir;
  dir.write("rig.toml", kRigConfig);
  dir.write("study.toml", study_text());
  // A variant elsewhere that only changes a setting: the included study's rig paths stay its own.
  const auto variant =
      dir.write("variants/ceres.toml", "include = [\"../study.toml\"]\n[ceres]\nfd_step = 0.15\n");
  const StudyDefinition def = load_study(variant);
  REQUIRE_FALSE(def.rig_specs.empty());
  for (const auto& spec : def.rig_specs)
    CHECK(std::filesystem::equivalent(spec.config_file, dir.path / "rig.toml"));
  // A rig the variant adds itself resolves next to the variant.
  dir.write("variants/rig.toml", kRigConfig);
  const auto extra =
      dir.write("variants/extra.toml", "include = [\"../study.toml\"]\n[rigs.drop]\nconfig = \"rig.toml\"\n");
  const StudyDefinition with_extra = load_study(extra);
  for (const auto& spec : with_extra.rig_specs)
    if (spec.id == "drop")
      CHECK(std::filesystem::equivalent(spec.config_file, dir.path / "variants" / "rig.toml"));
}

TEST_CASE("[ceres] fd_steps gives parameters steps of their own", "[study]") {
  TempDir dir;
  dir.write("rig.toml", kRigConfig);
  const auto file =
      dir.write("study.toml", study_text() + "[ceres]\nfd_step = 0.05\nfd_steps = {mu2 = 0.2}\n");
  const StudyDefinition def = load_study(file);
  const auto names = def.study.space.free_names();
  const auto& steps = def.ceres.options.differences.step_fraction_per_parameter;
  REQUIRE(steps.size() == names.size());
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == "mu2")
      CHECK(steps[i] == 0.2);
    else
      CHECK(std::isnan(steps[i]));
  dir.write("bad.toml", study_text() + "[ceres]\nfd_steps = {mu9 = 0.2}\n");
  CHECK_THAT(message_of(dir.path / "bad.toml"),
             Catch::Contains("ceres.fd_steps.mu9") && Catch::Contains("not a free parameter"));
  dir.write("big.toml", study_text() + "[ceres]\nfd_steps = {mu2 = 0.9}\n");
  CHECK_THAT(message_of(dir.path / "big.toml"), Catch::Contains("ceres.fd_steps.mu2"));
}

TEST_CASE("study errors name the file, the line and the key", "[study]") {
  TempDir dir;
  dir.write("rig.toml", kRigConfig);
  const std::string file = (dir.path / "study.toml").string();
  const auto write = [&](const std::string& text) { return dir.write("study.toml", text); };

  SECTION("a misspelt key") {
    write(with("replicates = 4", "replicatez = 4"));
    CHECK_THAT(message_of(file), Catch::Contains(file + ":5: unknown key 'rigs.drop.replicatez'"));
  }
  SECTION("a value out of range") {
    write(with("replicates = 4", "replicates = 0"));
    CHECK_THAT(message_of(file), Catch::StartsWith(file + ":5: key 'rigs.drop.replicates'") &&
                                     Catch::Contains("replicate count in [1, 999], got 0"));
  }
  SECTION("a measurement on a rig the study does not have") {
    write(with("rig = \"slide\"", "rig = \"tilt\""));
    CHECK_THAT(message_of(file),
               Catch::StartsWith(file + ":48: key 'measurements.1.rig'") && Catch::Contains("\"tilt\""));
  }
  SECTION("bounds in the wrong order") {
    write(with("bounds = [0.1, 0.9]", "bounds = [0.9, 0.1]"));
    CHECK_THAT(message_of(file), Catch::StartsWith(file + ":19: key 'parameters.0.bounds.1'") &&
                                     Catch::Contains("upper bound above the lower bound"));
  }
  SECTION("a standardised error without a spread") {
    write(with("spread = 2.0\n", ""));
    CHECK_THAT(message_of(file), Catch::StartsWith(file + ": key 'measurements.0.spread'") &&
                                     Catch::Contains("standardised error divides by the bench spread"));
  }
  SECTION("an unknown error kind") {
    write(with("error = \"standardised\"", "error = \"squared\""));
    CHECK_THAT(message_of(file), Catch::StartsWith(file + ":46: key 'measurements.0.error'"));
  }
  SECTION("a rig that depends on an unknown parameter") {
    write(with("\"mur1\"]", "\"mu_r1\"]"));
    CHECK_THAT(message_of(file),
               Catch::StartsWith(file + ":6: key 'rigs.drop.parameters.2'") && Catch::Contains("\"mu_r1\""));
  }
  SECTION("a true value outside the bounds") {
    write(study_text() + "[truth]\ne1 = 0.95\nmu1 = 0.5\nmur1 = 0.05\ne2 = 0.2\nmu2 = 0.3\nmur2 = 0.03\n");
    CHECK_THAT(message_of(file), Catch::Contains(file + ":") && Catch::Contains("key 'truth.e1'") &&
                                     Catch::Contains("true value inside the bounds of 'e1'"));
  }
  SECTION("a steepest-ascent path that leaves the bounds") {
    write(study_text() + "[paper.steepest_ascent]\nsteps = 8\n");
    CHECK_THAT(message_of(file),
               Catch::Contains("key 'paper.steepest_ascent.steps'") && Catch::Contains("outside its bounds"));
  }
  SECTION("an unknown strategy") {
    write("strategies = [\"paper\", \"nlopt:LN_BOBYQUA\"]\n" + study_text());
    CHECK_THAT(message_of(file), Catch::Contains("key 'strategies.1'") && Catch::Contains("LN_BOBYQUA"));
  }
  SECTION("a rig config that cannot be read") {
    write(with("config = \"rig.toml\"", "config = \"absent.toml\""));
    CHECK_THAT(message_of(file), Catch::Contains("key 'rigs.drop.config'") && Catch::Contains("absent.toml"));
  }
  SECTION("a sweep over a name that is not a parameter") {
    write(study_text() +
          "[[paper.sweeps]]\nparameter = \"e3\"\nrig = \"drop\"\nrange = [0.1, 0.9]\nstep = 0.1\n");
    CHECK_THAT(message_of(file), Catch::StartsWith(file + ":63: key 'paper.sweeps.0.parameter'"));
  }
}

TEST_CASE("the shipped paper studies hold the study's numbers", "[study]") {
  const std::string dir = std::string(DEMCAL_SOURCE_DIR) + "/experiments/paper/";
  StudyLoadOptions no_rigs;
  no_rigs.load_rig_configs = false;
  const StudyDefinition def = load_study(dir + "study.toml", no_rigs);
  const Config facts = Config::load(reference_file("paper-facts.toml"));
  const auto value_of = [&](const std::string& observable) {
    for (const auto& m : def.study.measurements)
      if (m.observable == observable) return m.value;
    FAIL("no measurement of " << observable);
    return 0.0;
  };
  CHECK(value_of("rebound_height_mm") ==
        Approx(1000.0 * facts.get_double("rig.drop.measured_rebound_height")));
  CHECK(value_of("sliding_angle_deg") == facts.get_double("rig.slide.measured_sliding_angle_deg"));
  CHECK(value_of("rolling_distance_mm") ==
        Approx(1000.0 * facts.get_double("rig.roll.measured_rolling_distance")));
  CHECK(value_of("repose_angle_deg") == facts.get_double("rig.repose.measured_repose_angle_deg"));
  const auto repose = std::find_if(def.study.measurements.begin(), def.study.measurements.end(),
                                   [](const auto& m) { return m.observable == "repose_angle_deg"; });
  CHECK(def.measurement_cv[static_cast<std::size_t>(repose - def.study.measurements.begin())] == 0.0313);

  const auto& space = def.study.space;
  const auto bounds = [&](const std::string& key) {
    for (const auto& p : space.parameters())
      if (p.key == key) return std::pair{p.lower, p.upper};
    FAIL("no parameter with key " << key);
    return std::pair{0.0, 0.0};
  };
  CHECK(bounds("contact.stem-steel.restitution") == std::pair{0.1, 0.9});
  CHECK(bounds("contact.stem-steel.static_friction") == std::pair{0.1, 0.9});
  CHECK(bounds("contact.stem-steel.rolling_friction") == std::pair{0.01, 0.15});
  CHECK(bounds("contact.stem-stem.restitution") == std::pair{0.1, 0.7});
  CHECK(bounds("contact.stem-stem.static_friction") == std::pair{0.1, 0.8});
  CHECK(bounds("contact.stem-stem.rolling_friction") == std::pair{0.005, 0.12});

  // The twin's truth is the study's Table 5.
  const StudyDefinition twin = load_study(dir + "twin-study.toml", no_rigs);
  REQUIRE(twin.is_twin());
  const auto truth_of = [&](const std::string& key) {
    for (const auto& p : twin.study.space.parameters())
      if (p.key == key) return twin.twin->truth.at(p.name);
    return -1.0;
  };
  CHECK(truth_of("contact.stem-steel.restitution") == facts.get_double("rig.drop.calibrated_restitution"));
  CHECK(truth_of("contact.stem-steel.static_friction") ==
        facts.get_double("rig.slide.calibrated_static_friction"));
  CHECK(truth_of("contact.stem-steel.rolling_friction") ==
        facts.get_double("rig.roll.calibrated_rolling_friction"));
  CHECK(truth_of("contact.stem-stem.restitution") == facts.get_double("rig.repose.calibrated.restitution"));
  CHECK(truth_of("contact.stem-stem.static_friction") ==
        facts.get_double("rig.repose.calibrated.static_friction"));
  CHECK(truth_of("contact.stem-stem.rolling_friction") ==
        facts.get_double("rig.repose.calibrated.rolling_friction"));
}
