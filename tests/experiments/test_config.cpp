#include <unistd.h>

#include <atomic>
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <string>

#include "experiments/config.hpp"
#include "tests/support/temp_dir.hpp"

using demcal::experiments::Config;
using demcal::experiments::ConfigError;
using demcal::experiments::fnv1a64;
using demcal::experiments::Range;

namespace {

// A scratch directory removed at scope exit.
struct TempDir : demcal::testing::TempDir {
  TempDir() : demcal::testing::TempDir("demcal-config-test") {}
};

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "<no ConfigError>";
}

}  // namespace

TEST_CASE("parse errors name the file, line and column", "[config]") {
  const std::string text = "a = 1\n[table]\nb = = 2\n";
  const std::string msg = message_of([&] { Config::parse(text, "bad.toml"); });
  CHECK_THAT(msg, Catch::StartsWith("bad.toml:3:"));

  TempDir dir;
  const auto file = dir.write("broken.toml", "x = 1\ny = 2\nz = [1, 2\n");
  const std::string file_msg = message_of([&] { Config::load(file); });
  CHECK_THAT(file_msg, Catch::StartsWith(file.string() + ":3:") || Catch::StartsWith(file.string() + ":4:"));

  CHECK_THAT(message_of([&] { Config::load(dir.path / "absent.toml"); }), Catch::Contains("absent.toml"));
}

TEST_CASE("typed getters read dotted keys with '-' in segments", "[config]") {
  const Config cfg = Config::parse(R"(
rig = "drop"
steps = 3
[contact.stem-steel]
restitution = 0.35
static_friction = 1
[gravity]
vector = [0, 0, -9.81]
enabled = true
sizes = [10, 15, 20.5]
[[walls]]
height = 1.0
[[walls]]
height = 2.5
)",
                                   "cfg.toml");
  CHECK(cfg.get_double("contact.stem-steel.restitution") == 0.35);
  CHECK(cfg.get_double("contact.stem-steel.static_friction") == 1.0);  // integer accepted as number
  CHECK(cfg.get_int("steps") == 3);
  CHECK(cfg.get_string("rig") == "drop");
  CHECK(cfg.get_choice("rig", {"drop", "slide"}) == "drop");
  CHECK(cfg.get_bool("gravity.enabled"));
  CHECK(cfg.get_double_array("gravity.sizes") == std::vector<double>{10, 15, 20.5});
  CHECK(cfg.get_vec3("gravity.vector") == demcal::dem::Vec3(0, 0, -9.81));
  CHECK(cfg.get_double("walls.1.height") == 2.5);
  CHECK(cfg.get_double("absent.key", 7.5) == 7.5);
  CHECK(cfg.get_int("absent.count", 4) == 4);
  CHECK(cfg.has("contact.stem-steel"));
  CHECK_FALSE(cfg.has("contact.stem-stem"));
  CHECK(cfg.children("contact.stem-steel") == std::vector<std::string>{"restitution", "static_friction"});
  CHECK(cfg.children("") == std::vector<std::string>{"contact", "gravity", "rig", "steps", "walls"});
  CHECK(cfg.subtable_keys("") == std::vector<std::string>{"contact", "gravity"});
  CHECK(cfg.children("walls") == std::vector<std::string>{"0", "1"});
  CHECK(cfg.children("nothing.here").empty());
}

TEST_CASE("missing, mistyped and out-of-range values are reported with key and expectation", "[config]") {
  const Config cfg = Config::parse(
      "[contact.stem-steel]\nrestitution = -0.2\nmodel = \"hertz\"\nsteps = 2.5\nv = [1, 2]\n", "f.toml");
  const Range unit{0, 1, "a restitution coefficient"};
  CHECK(message_of([&] { cfg.get_double("contact.stem-steel.restitution", unit); }) ==
        "f.toml:2: key 'contact.stem-steel.restitution': expected a restitution coefficient in [0, 1], got "
        "-0.2");
  CHECK(message_of([&] { cfg.get_double("contact.stem-steel.restitution", 0.5, unit); }) ==
        "f.toml:2: key 'contact.stem-steel.restitution': expected a restitution coefficient in [0, 1], got "
        "-0.2");
  CHECK(message_of([&] { cfg.get_double("contact.stem-steel.friction"); }) ==
        "f.toml: missing key 'contact.stem-steel.friction' (expected a number)");
  CHECK(message_of([&] { cfg.get_double("contact.stem-steel.model"); }) ==
        "f.toml:3: key 'contact.stem-steel.model': expected a number, got \"hertz\"");
  CHECK(message_of([&] { cfg.get_int("contact.stem-steel.steps"); }) ==
        "f.toml:4: key 'contact.stem-steel.steps': expected an integer, got 2.5");
  CHECK(message_of([&] {
          cfg.get_choice("contact.stem-steel.model", {"hooke", "hm"});
        }) == "f.toml:3: key 'contact.stem-steel.model': expected one of \"hooke\", \"hm\", got \"hertz\"");
  CHECK(message_of([&] { cfg.get_vec3("contact.stem-steel.v"); }) ==
        "f.toml:5: key 'contact.stem-steel.v': expected an array of three numbers [x, y, z], got [1, 2]");
  CHECK(message_of([&] {
          cfg.get_int("contact.stem-steel.steps", Range{0, 10, "a step count"});
        }) == "f.toml:4: key 'contact.stem-steel.steps': expected a step count in [0, 10], got 2.5");
}

TEST_CASE("require_all_used reports every unread key with its line", "[config]") {
  const std::string text =
      "rig = \"drop\"\n"        // 1
      "[drop]\n"                // 2
      "drop_heigth = 0.5\n"     // 3
      "replicates = 5\n"        // 4
      "[contact.stem-steel]\n"  // 5
      "restitution = 0.3\n"     // 6
      "rolling = 0.1\n";        // 7
  const Config cfg = Config::parse(text, "drop.toml");
  cfg.get_string("rig");
  cfg.get_double("drop.drop_height", 0.3);  // the intended spelling, absent: the default is used
  cfg.get_int("drop.replicates");
  CHECK(cfg.children("contact.stem-steel").size() == 2);  // listing a table does not use its keys
  cfg.get_double("contact.stem-steel.restitution");

  const std::string msg = message_of([&] { cfg.require_all_used(); });
  CHECK(msg ==
        "drop.toml:3: unknown key 'drop.drop_heigth' (did you mean 'drop.drop_height'?)\n"
        "drop.toml:7: unknown key 'contact.stem-steel.rolling'");

  cfg.get_double("contact.stem-steel.rolling");
  cfg.mark_used("drop");  // a table handled elsewhere
  CHECK_NOTHROW(cfg.require_all_used());
}

TEST_CASE("copies keep their own record of used keys", "[config]") {
  const Config original = Config::parse("a = 1\nb = 2\n", "o.toml");
  original.get_double("a");
  const Config copy = original;
  copy.get_double("b");
  CHECK_NOTHROW(copy.require_all_used());
  CHECK(original.unused_keys() == std::vector<std::string>{"o.toml:2: unknown key 'b'"});
}

TEST_CASE("set() parses --set values as TOML, creates and replaces keys", "[config]") {
  Config cfg = Config::parse("[contact.stem-steel]\nrestitution = 0.5\n", "s.toml");
  cfg.set("contact.stem-steel.restitution", "0.3");
  cfg.set("new.deep.flag", "true");
  cfg.set("new.deep.name", "abc");
  cfg.set("new.deep.quoted", "\"two words\"");
  cfg.set("new.deep.list", "[1,2]");
  cfg.set("new.deep.count", "12");
  cfg.set("new.deep.value", 0.25);
  cfg.set("new.deep.version", "1.2.3");  // not a number: a bare word

  CHECK(cfg.get_double("contact.stem-steel.restitution") == 0.3);
  CHECK(cfg.get_bool("new.deep.flag"));
  CHECK(cfg.get_string("new.deep.name") == "abc");
  CHECK(cfg.get_string("new.deep.quoted") == "two words");
  CHECK(cfg.get_double_array("new.deep.list") == std::vector<double>{1, 2});
  CHECK(cfg.get_int("new.deep.count") == 12);
  CHECK(cfg.get_double("new.deep.value") == 0.25);
  CHECK(cfg.get_string("new.deep.version") == "1.2.3");
  CHECK(cfg.children("new.deep").size() == 7);

  // Errors about overridden values name the override, not the file.
  cfg.set("contact.stem-steel.restitution", "1.5");
  CHECK(message_of([&] {
          cfg.get_double("contact.stem-steel.restitution", Range{0, 1, "a number"});
        }) ==
        "--set contact.stem-steel.restitution: key 'contact.stem-steel.restitution': expected a number in "
        "[0, 1], got 1.5");
  cfg.set("typo.key", "1");
  CHECK(cfg.unused_keys() == std::vector<std::string>{"--set typo.key: unknown key 'typo.key'"});

  CHECK_THROWS_AS(cfg.set("new.deep.bad", "[1, 2"), ConfigError);
  CHECK_THROWS_WITH(cfg.set("contact", "1"), Catch::Contains("is a table"));
  CHECK_THROWS_WITH(cfg.set("new.deep.count.sub", "1"), Catch::Contains("not a table"));

  // "key=value" text: split at the first '=', the value may hold '=' itself.
  CHECK(cfg.set_assignment("new.deep.count=7"));
  CHECK(cfg.get_int("new.deep.count") == 7);
  CHECK(cfg.set_assignment("new.deep.name=a=b"));
  CHECK(cfg.get_string("new.deep.name") == "a=b");
  CHECK_FALSE(cfg.set_assignment("new.deep.count"));
  CHECK_FALSE(cfg.set_assignment("=3"));
  CHECK(cfg.get_int("new.deep.count") == 7);
}

TEST_CASE("included files are defaults that the including file overrides", "[config]") {
  TempDir dir;
  dir.write("materials.toml",
            "[material.stem]\n"
            "density = 1000\n"
            "youngs_modulus = 1e6\n"
            "[contact.stem-steel]\n"
            "restitution = 0.4\n"
            "static_friction = 0.6\n"
            "unread = 1\n");  // line 7
  dir.write("steel.toml", "[contact.stem-steel]\nstatic_friction = 0.5\n");
  std::filesystem::create_directories(dir.path / "rigs");
  const auto main_file = dir.write("rigs/drop.toml",
                                   "include = [\"../materials.toml\", \"../steel.toml\"]\n"
                                   "[material.stem]\n"
                                   "density = 1200\n");
  const Config cfg = Config::load(main_file);
  CHECK(cfg.get_double("material.stem.density") == 1200);        // including file wins
  CHECK(cfg.get_double("material.stem.youngs_modulus") == 1e6);  // merged from the include
  CHECK(cfg.get_double("contact.stem-steel.restitution") == 0.4);
  CHECK(cfg.get_double("contact.stem-steel.static_friction") == 0.5);  // later include wins
  CHECK_FALSE(cfg.has("include"));
  // Unknown keys from an included file name that file and its line.
  CHECK(cfg.unused_keys() == std::vector<std::string>{(dir.path / "materials.toml").string() +
                                                      ":7: unknown key 'contact.stem-steel.unread'"});

  dir.write("loop-a.toml", "include = [\"loop-b.toml\"]\n");
  dir.write("loop-b.toml", "include = \"loop-a.toml\"\n");
  CHECK_THROWS_WITH(Config::load(dir.path / "loop-a.toml"), Catch::Contains("include cycle"));
  const auto dangling = dir.write("dangling.toml", "x = 1\ninclude = [\"nope.toml\"]\n");
  CHECK_THROWS_WITH(
      Config::load(dangling),
      Catch::StartsWith(dangling.string() + ":2: include 'nope.toml'") && Catch::Contains("cannot read"));
}

TEST_CASE("canonical text ignores source order and formatting and tracks values", "[config]") {
  const Config a = Config::parse(
      "b = 2\na = 0.1\n[t.z]\nq = \"x\"\n[t]\nlist = [1, 2.5]\n[[t.walls]]\nh = 1\nw = 2\n", "a.toml");
  const Config b = Config::parse(
      "a = 0.1   # same value\n[t]\nz = { q = \"x\" }\nwalls = [{ w = 2, h = 1 }]\nlist = [ 1 , 2.5 ]\n"
      "[root]\n",
      "b.toml");
  Config b_without_empty =
      Config::parse("[t]\nwalls = [{ w = 2, h = 1 }]\nlist = [1, 2.5]\nz.q = \"x\"\n", "c.toml");
  b_without_empty.set("a", 0.1);
  b_without_empty.set("b", "2");

  CHECK(a.canonical() ==
        "a = 0.10000000000000001\n"
        "b = 2\n"
        "t.list = [1, 2.5]\n"
        "t.walls = [{h = 1, w = 2}]\n"
        "t.z.q = \"x\"\n");
  CHECK(b_without_empty.canonical() == a.canonical());
  CHECK(b_without_empty.hash() == a.hash());
  CHECK(b.canonical() != a.canonical());  // b has no key 'b' and an extra empty table
  CHECK(a.hash() == fnv1a64(a.canonical()));

  Config changed = a;
  changed.set("t.list", "[1, 2.5000000000000004]");  // one ulp away
  CHECK(changed.canonical() != a.canonical());
  CHECK(changed.hash() != a.hash());
  Config float_for_int = a;
  float_for_int.set("b", 2.0);
  CHECK(float_for_int.canonical() != a.canonical());  // an integer and a float are different settings

  // The canonical text is itself TOML that reads back to the same config.
  CHECK(Config::parse(a.canonical(), "canon").canonical() == a.canonical());
}

TEST_CASE("fnv1a64 matches the published test vectors", "[config]") {
  CHECK(fnv1a64("") == 0xcbf29ce484222325ULL);
  CHECK(fnv1a64("a") == 0xaf63dc4c8601ec8cULL);
  CHECK(fnv1a64("foobar") == 0x85944171f73967e8ULL);
}

TEST_CASE("to_json gives the resolved config as nested objects", "[config]") {
  Config cfg =
      Config::parse("rig = \"drop\"\n[contact.stem-steel]\nrestitution = 0.5\nn = 3\nv = [1, 2]\n", "j");
  cfg.set("contact.stem-steel.restitution", 0.25);
  const nlohmann::json j = cfg.to_json();
  CHECK(j["rig"] == "drop");
  CHECK(j["contact"]["stem-steel"]["restitution"].get<double>() == 0.25);
  CHECK(j["contact"]["stem-steel"]["n"].is_number_integer());
  CHECK(j["contact"]["stem-steel"]["v"] == nlohmann::json::array({1, 2}));
}
