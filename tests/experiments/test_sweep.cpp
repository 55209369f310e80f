// Single-factor sweeps: value lists, error messages, and a drop sweep of a sphere whose rebound follows
// e^2 h and whose fitted quadratic inverts back to e.
#include <Eigen/Dense>
#include <catch2/catch.hpp>
#include <cmath>
#include <string>

#include "experiments/config.hpp"
#include "experiments/sweep.hpp"
#include "optimizers/doe/polynomial_sweep.hpp"

using namespace demcal::experiments;

namespace {

Config paper_config(const std::string& name) {
  return Config::load(std::string(DEMCAL_SOURCE_DIR) + "/experiments/paper/" + name);
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("sweep values: ranges land on the grid, lists keep their order", "[sweep]") {
  const auto a = parse_sweep_values("0.1:0.9:0.1", "k");
  REQUIRE(a.size() == 9);
  CHECK(a.front() == 0.1);
  CHECK(a[2] == 0.3);  // not 0.30000000000000004
  CHECK(a.back() == 0.9);
  const auto b = parse_sweep_values("0.05:0.15:0.01", "k");
  REQUIRE(b.size() == 11);
  CHECK(b[7] == 0.12);
  CHECK(b.back() == 0.15);
  CHECK(parse_sweep_values("1:2:0.3", "k") == std::vector<double>{1.0, 1.3, 1.6, 1.9});
  CHECK(parse_sweep_values("0.5", "k") == std::vector<double>{0.5});
  CHECK(parse_sweep_values("0.7, 0.2,-1e-3", "k") == std::vector<double>{0.7, 0.2, -1e-3});
  CHECK(parse_sweep_values("2:2:1", "k") == std::vector<double>{2.0});
}

TEST_CASE("sweep values: bad lists name the key and what was expected", "[sweep]") {
  const std::string key = "contact.stem-steel.restitution";
  auto msg = [&](const std::string& list) { return error_of([&] { parse_sweep_values(list, key); }); };
  for (const std::string list : {"", "0.1:0.9", "0.1:0.9:0.1:2", "a,b", "0.1,,0.3", "0.1,", "0.1:x:0.1",
                                 "0.1:0.9:0", "0.9:0.1:0.1", "0.1:0.9:"}) {
    INFO("list '" << list << "'");
    const std::string m = msg(list);
    CHECK(m.find(key) != std::string::npos);
  }
  CHECK(msg("0.1:0.9").find("start:stop:step") != std::string::npos);
  CHECK(msg("a,b").find("'a' is not a number") != std::string::npos);
  CHECK(msg("0.1:0.9:0").find("step must be > 0") != std::string::npos);
  CHECK(msg("0.9:0.1:0.1").find("stop is below start") != std::string::npos);
}

TEST_CASE("sweep: main observables of the paper rigs", "[sweep]") {
  CHECK(main_observable("drop") == "rebound_height_mm");
  CHECK(main_observable("slide") == "sliding_angle_deg");
  CHECK(main_observable("roll") == "rolling_distance_mm");
  CHECK(main_observable("repose") == "repose_angle_deg");
  CHECK(main_observable("screw") == "mass_flow_kg_s");
  CHECK(main_observable("unknown").empty());
}

TEST_CASE("sweep: a key missing from the config and an unknown observable are errors", "[sweep]") {
  Config cfg = paper_config("drop.toml");
  cfg.set("rig.shape", "sphere");
  SweepSettings s;
  s.key = "contact.stem-steel.restitutoin";
  s.values = {0.3, 0.5};
  const std::string missing = error_of([&] { run_sweep(cfg, s); });
  CHECK(missing.find("'contact.stem-steel.restitutoin' is not in the config") != std::string::npos);
  CHECK(missing.find("drop.toml") != std::string::npos);

  s.key = "rig.shape";
  CHECK(error_of([&] { run_sweep(cfg, s); }).find("'rig.shape': expected a number") != std::string::npos);

  s.key = "contact.stem-steel.restitution";
  s.values = {0.5};
  s.observable = "rebound_mm";
  const std::string unknown = error_of([&] { run_sweep(cfg, s); });
  CHECK(unknown.find("unknown observable 'rebound_mm'") != std::string::npos);
  CHECK(unknown.find("rebound_height_mm") != std::string::npos);

  s.observable.clear();
  s.values.clear();
  CHECK(error_of([&] { run_sweep(cfg, s); }).find("no values") != std::string::npos);
}

TEST_CASE("sweep: a sphere's rebound follows e^2 h and the fit inverts back to e", "[sweep][drop]") {
  Config cfg = paper_config("drop.toml");
  cfg.set("rig.shape", "sphere");
  cfg.set("contact.stem-steel.static_friction", 0.0);  // the study's protocol: only restitution
  cfg.set("contact.stem-steel.rolling_friction", 0.0);
  cfg.set("engine.timestep", 1e-6);  // a resolved impact: restitution exact to well under 1 %
  SweepSettings s;
  s.key = "contact.stem-steel.restitution";
  s.values = parse_sweep_values("0.2:0.8:0.2", s.key);
  s.replicates = 2;
  s.seed = 3;
  s.threads = 2;
  int calls = 0;
  const SweepResult r = run_sweep(cfg, s, [&](int done, int total) {
    ++calls;
    CHECK(total == 8);
    CHECK(done <= total);
  });
  CHECK(calls == 8);
  CHECK(r.rig == "drop");
  CHECK(r.observable == "rebound_height_mm");
  REQUIRE(r.points.size() == 4);
  REQUIRE(r.seeds.size() == 2);
  CHECK(r.seeds[0] != r.seeds[1]);
  const double h_mm = 200.0;
  Eigen::VectorXd x(4), y(4);
  for (int i = 0; i < 4; ++i) {
    const auto& p = r.points[i];
    INFO("e = " << p.value);
    CHECK(p.summary.n == 2);
    CHECK(p.summary.mean == Approx(p.value * p.value * h_mm).epsilon(0.02));
    CHECK(p.cpu_s > 0);
    x(i) = p.value;
    y(i) = p.summary.mean;
  }
  const auto fit = demcal::optimizers::fit_polynomial(x, y, 2);
  CHECK(fit.r2 > 0.999);
  const double e_true = 0.5;
  const auto inv = demcal::optimizers::invert_polynomial(fit, e_true * e_true * h_mm);
  REQUIRE(inv.status == demcal::optimizers::InversionStatus::unique_root);
  CHECK(inv.roots.front() == Approx(e_true).epsilon(0.01));

  const nlohmann::json j = sweep_json(r);
  CHECK(j["key"] == s.key);
  CHECK(j["points"].size() == 4);
  CHECK(j["points"][1]["values"].size() == 2);
  CHECK(j["seeds"].size() == 2);
  CHECK(j["values"][2].get<double>() == 0.6);
  CHECK(j.contains("demcal"));
  CHECK(j["config"]["rig"]["shape"] == "sphere");
}
