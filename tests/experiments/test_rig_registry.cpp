#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <set>

#include "demcal/version.hpp"
#include "experiments/config.hpp"
#include "experiments/result_json.hpp"
#include "experiments/rig.hpp"
#include "experiments/seeds.hpp"

using namespace demcal::experiments;

namespace {

// Uniform in [0, 1) from the top 53 bits of a seed.
double unit_from_seed(std::uint64_t seed) { return static_cast<double>(seed >> 11) * 0x1.0p-53; }

// Replicates that tip over: a seed-dependent subset, so the test knows which ones in advance.
bool tips_over(std::uint64_t seed) { return seed % 3 == 0; }

// A toy rig: rebound = 2 h + noise(seed), slide = NaN when the piece tipped over.
RigResult run_toy_rig(const Config& cfg, const RunContext& context) {
  const double height = cfg.get_double("toy.height", Range{0, 10, "a drop height in m"});
  const double noise = cfg.get_double("toy.noise", 0.0);
  cfg.require_all_used();
  RigResult r;
  r.observables["rebound"] = 2 * height + noise * (unit_from_seed(context.seed) - 0.5);
  r.observables["slide"] = tips_over(context.seed) ? std::numeric_limits<double>::quiet_NaN() : height;
  r.info["threads"] = context.threads;
  r.series["height_m"] = {{0.0, height}, {0.5, 0.5 * height}};
  return r;
}

const RigRegistration toy_registration{"test-toy", run_toy_rig};

const Config toy_config = Config::parse("rig = \"test-toy\"\n[toy]\nheight = 1.5\nnoise = 0.2\n", "toy.toml");

}  // namespace

TEST_CASE("splitmix64 reproduces the reference sequence; derive_seed jumps into it", "[seeds]") {
  std::uint64_t state = 0;
  CHECK(splitmix64_next(state) == 0xE220A8397B1DCDAFULL);
  CHECK(splitmix64_next(state) == 0x6E789E6AA1B965F4ULL);
  CHECK(splitmix64_next(state) == 0x06C45D188009454FULL);

  // derive_seed(base, i) is output i of a generator whose state starts at mix(base), and mix(base) is
  // the first output of a generator one golden-ratio step before base.
  const std::uint64_t base = 12345;
  std::uint64_t before = base - 0x9E3779B97F4A7C15ULL;
  std::uint64_t stream_state = splitmix64_next(before);
  for (std::uint64_t i = 0; i < 5; ++i) CHECK(derive_seed(base, i) == splitmix64_next(stream_state));

  std::set<std::uint64_t> seen;
  for (std::uint64_t b = 0; b < 20; ++b)
    for (std::uint64_t i = 0; i < 50; ++i) seen.insert(derive_seed(b, i));
  CHECK(seen.size() == 1000);  // nearby bases and streams do not collide
}

TEST_CASE("the rig registry finds rigs by name and rejects bad registrations", "[rig]") {
  CHECK(find_rig("test-toy"));
  const auto names = rig_names();
  CHECK(std::find(names.begin(), names.end(), "test-toy") != names.end());
  CHECK_THROWS_WITH(find_rig("no-such-rig"),
                    Catch::Contains("unknown rig 'no-such-rig'") && Catch::Contains("test-toy"));
  CHECK_THROWS_AS(register_rig("test-toy", run_toy_rig), std::invalid_argument);
  CHECK_THROWS_AS(register_rig("", run_toy_rig), std::invalid_argument);
  CHECK_THROWS_AS(register_rig("test-empty", RigFunction{}), std::invalid_argument);
}

TEST_CASE("rig_name accepts a top-level name or a [rig] table", "[rig]") {
  CHECK(rig_name(Config::parse("rig = \"drop\"\n", "a")) == "drop");
  CHECK(rig_name(Config::parse("[rig]\nname = \"slide\"\nangle = 3\n", "b")) == "slide");
  CHECK_THROWS_WITH(rig_name(Config::parse("x = 1\n", "c.toml")),
                    Catch::StartsWith("c.toml: missing key 'rig'"));
}

TEST_CASE("replicates use derived seeds and do not depend on the thread count", "[rig]") {
  const std::uint64_t seed = 42;
  const int replicates = 9;
  const ReplicateSummary one = run_replicates(toy_config, seed, replicates, 1);
  const ReplicateSummary two = run_replicates(toy_config, seed, replicates, 2);

  REQUIRE(one.seeds.size() == replicates);
  REQUIRE(one.replicates.size() == replicates);
  for (int i = 0; i < replicates; ++i) {
    CHECK(one.seeds[i] == derive_seed(seed, i));
    CHECK(one.replicates[i].info["threads"] == 1);
  }
  CHECK(one.seeds == two.seeds);
  for (const char* name : {"rebound", "slide"}) {
    const ObservableSummary& a = one.observables.at(name);
    const ObservableSummary& b = two.observables.at(name);
    REQUIRE(a.values.size() == b.values.size());
    for (std::size_t i = 0; i < a.values.size(); ++i)
      CHECK((a.values[i] == b.values[i] || (std::isnan(a.values[i]) && std::isnan(b.values[i]))));
    CHECK(a.n == b.n);
    CHECK(a.mean == b.mean);
    CHECK(a.std == b.std);
  }

  // Each value follows from its replicate's seed; mean and sample std over the values.
  const ObservableSummary& rebound = one.observables.at("rebound");
  double sum = 0;
  for (int i = 0; i < replicates; ++i) {
    const double expected = 3.0 + 0.2 * (unit_from_seed(derive_seed(seed, i)) - 0.5);
    CHECK(rebound.values[i] == expected);
    sum += expected;
  }
  const double mean = sum / replicates;
  double squares = 0;
  for (const double v : rebound.values) squares += (v - mean) * (v - mean);
  CHECK(rebound.n == replicates);
  CHECK(rebound.invalid == 0);
  CHECK(rebound.mean == Approx(mean).epsilon(1e-15));
  CHECK(rebound.std == Approx(std::sqrt(squares / (replicates - 1))).epsilon(1e-12));
  CHECK(rebound.std > 0);

  const ReplicateSummary other = run_replicates(toy_config, seed + 1, replicates, 2);
  for (int i = 0; i < replicates; ++i) CHECK(other.observables.at("rebound").values[i] != rebound.values[i]);
}

TEST_CASE("NaN observables are excluded from the mean and counted as invalid", "[rig]") {
  // Find a seed whose replicates include tipped and upright pieces.
  std::uint64_t seed = 0;
  int tipped = 0;
  const int replicates = 6;
  for (;; ++seed) {
    tipped = 0;
    for (int i = 0; i < replicates; ++i) tipped += tips_over(derive_seed(seed, i));
    if (tipped >= 1 && tipped <= replicates - 2) break;
  }
  const ObservableSummary slide = run_replicates(toy_config, seed, replicates, 2).observables.at("slide");
  CHECK(slide.invalid == tipped);
  CHECK(slide.n == replicates - tipped);
  CHECK(slide.mean == 1.5);
  CHECK(slide.std == 0.0);
  for (int i = 0; i < replicates; ++i) CHECK(std::isnan(slide.values[i]) == tips_over(derive_seed(seed, i)));

  // A single valid value has no sample spread.
  RigResult lone;
  lone.observables["x"] = 2.0;
  const auto single = summarise({lone, RigResult{}});
  CHECK(single.at("x").n == 1);
  CHECK(single.at("x").invalid == 1);  // not reported by the second replicate
  CHECK(single.at("x").mean == 2.0);
  CHECK(std::isnan(single.at("x").std));
}

TEST_CASE("run_replicates reports progress and passes rig errors on", "[rig]") {
  std::vector<int> done;
  run_replicates(toy_config, 7, 5, 2, [&](int d, int total) {
    CHECK(total == 5);
    done.push_back(d);
  });
  CHECK(done == std::vector<int>{1, 2, 3, 4, 5});

  const Config typo = Config::parse("rig = \"test-toy\"\n[toy]\nheight = 1.5\nnoize = 0.2\n", "typo.toml");
  CHECK_THROWS_WITH(run_replicates(typo, 1, 3, 2),
                    Catch::StartsWith("typo.toml:4: unknown key 'toy.noize' (did you mean 'toy.noise'?)"));
  const Config too_high = Config::parse("rig = \"test-toy\"\n[toy]\nheight = 11\n", "high.toml");
  CHECK_THROWS_WITH(run_replicates(too_high, 1, 2, 2),
                    "high.toml:3: key 'toy.height': expected a drop height in m in [0, 10], got 11");
  CHECK_THROWS_AS(run_replicates(toy_config, 1, 0, 1), std::invalid_argument);
}

TEST_CASE("run_result_json records observables, config, seeds, series, diagnostics and build", "[rig]") {
  const ReplicateSummary summary = run_replicates(toy_config, 3, 4, 1);
  const nlohmann::json j = run_result_json("test-toy", summary, toy_config, 3, 1.25);
  CHECK(j["rig"] == "test-toy");
  CHECK(j["seed"].get<std::uint64_t>() == 3);
  CHECK(j["wall_s"].get<double>() == 1.25);
  CHECK(j["config"] == toy_config.to_json());
  CHECK(j["demcal"]["version"] == demcal::kVersion);
  CHECK(j["demcal"]["git"] == demcal::kGitDescribe);
  CHECK(j["demcal"]["build"] == demcal::kBuildType);
  const auto& rebound = j["observables"]["rebound"];
  CHECK(rebound["mean"].get<double>() == summary.observables.at("rebound").mean);
  CHECK(rebound["std"].get<double>() == summary.observables.at("rebound").std);
  CHECK(rebound["n"] == 4);
  REQUIRE(rebound["values"].size() == 4);
  const auto& slide = j["observables"]["slide"];
  for (int i = 0; i < 4; ++i) {
    const bool tipped = tips_over(summary.seeds[i]);
    CHECK(slide["values"][i].is_null() == tipped);
  }
  // Each replicate's own seed, series and diagnostics.
  REQUIRE(j["replicates"].size() == 4);
  for (int i = 0; i < 4; ++i) {
    const auto& r = j["replicates"][i];
    CHECK(r["index"] == i);
    CHECK(r["seed"].get<std::uint64_t>() == derive_seed(3, static_cast<std::uint64_t>(i)));
    CHECK(r["info"]["threads"] == 1);
    CHECK(r["series"]["height_m"]["t"] == nlohmann::json::array({0.0, 0.5}));
    CHECK(r["series"]["height_m"]["value"] == nlohmann::json::array({1.5, 0.75}));
  }
}
