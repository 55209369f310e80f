#include <atomic>
#include <catch2/catch.hpp>
#include <cmath>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>

#include "experiments/seeds.hpp"
#include "objectives/objective.hpp"

using namespace demcal::objectives;
using demcal::experiments::derive_seed;

namespace {

// Deterministic per-seed noise in [-0.5, 0.5).
double seed_noise(std::uint64_t seed) {
  return static_cast<double>(derive_seed(seed, 99) >> 11) * 0x1.0p-53 - 0.5;
}

// Two analytic rigs: a drop test whose rebound grows with restitution and a tilting plate whose
// sliding angle is atan(mu); both with seed noise of known size.
struct TwoRigs {
  std::shared_ptr<std::atomic<int>> calls = std::make_shared<std::atomic<int>>(0);
  Observables operator()(const RunRequest& r) const {
    ++*calls;
    if (r.rig == "drop")
      return {{"rebound", 200.0 * std::pow(r.parameters.at("contact.e"), 2) + seed_noise(r.seed)}};
    if (r.rig == "tilt")
      return {{"angle", std::atan(r.parameters.at("contact.mu")) * 180.0 / M_PI + 0.1 * seed_noise(r.seed)},
              {"sometimes", r.seed % 2 == 0 ? 1.0 : std::nan("")}};
    throw std::runtime_error("no rig " + r.rig);
  }
};

Study two_rig_study(SeedPolicy policy = SeedPolicy::common_random_numbers) {
  Study s;
  s.space.add({"e", "contact.e", 0.1, 0.9, std::nullopt, std::nullopt, std::nullopt});
  s.space.add({"mu", "contact.mu", 0.1, 1.0, std::nullopt, std::nullopt, std::nullopt});
  s.rigs = {{"drop", 3, {}}, {"tilt", 4, {}}};
  s.measurements = {{"drop", "rebound", 60.5, 4.0, ErrorKind::relative, 2.0},
                    {"tilt", "angle", 22.8, 0.5, ErrorKind::standardised, 1.0},
                    {"tilt", "angle", 22.0, 0.0, ErrorKind::absolute, 0.5}};
  s.seed = 2024;
  s.seed_policy = policy;
  return s;
}

Eigen::VectorXd point(double e, double mu) { return Eigen::Vector2d(e, mu); }

std::vector<std::uint64_t> seeds_of(const std::vector<RunRequest>& runs) {
  std::vector<std::uint64_t> s;
  for (const auto& r : runs) s.push_back(r.seed);
  return s;
}

}  // namespace

TEST_CASE("common random numbers give every point the same replicate seeds", "[objective]") {
  StudyObjective objective(two_rig_study(), TwoRigs{});
  const auto a = objective.runs_for(point(0.3, 0.4));
  const auto b = objective.runs_for(point(0.7, 0.2));
  REQUIRE(a.size() == 7);
  CHECK(seeds_of(a) == seeds_of(b));
  for (int i = 0; i < 3; ++i) {
    CHECK(a[i].rig == "drop");
    CHECK(a[i].seed == derive_seed(2024, static_cast<std::uint64_t>(i)));
  }
  for (int i = 0; i < 4; ++i) {
    CHECK(a[3 + i].rig == "tilt");
    CHECK(a[3 + i].seed == derive_seed(2024, 1000 + static_cast<std::uint64_t>(i)));
  }
  CHECK(a[0].parameters.at("contact.e") == 0.3);
  CHECK(b[0].parameters.at("contact.mu") == 0.2);
}

TEST_CASE("independent seeds differ between points and are repeatable at one point", "[objective]") {
  StudyObjective objective(two_rig_study(SeedPolicy::independent), TwoRigs{});
  const auto a = seeds_of(objective.runs_for(point(0.3, 0.4)));
  const auto b = seeds_of(objective.runs_for(point(0.7, 0.2)));
  CHECK(a == seeds_of(objective.runs_for(point(0.3, 0.4))));
  std::set<std::uint64_t> all(a.begin(), a.end());
  all.insert(b.begin(), b.end());
  CHECK(all.size() == a.size() + b.size());
}

TEST_CASE("replicate means and the residual kinds follow their definitions", "[objective]") {
  StudyObjective objective(two_rig_study(), TwoRigs{});
  const double e = 0.5, mu = 0.3;
  const Evaluation ev = objective.evaluate(point(e, mu));

  double drop_mean = 0.0;
  for (int i = 0; i < 3; ++i) drop_mean += 200.0 * e * e + seed_noise(derive_seed(2024, i));
  drop_mean /= 3.0;
  double tilt_mean = 0.0, tilt_sq = 0.0;
  std::vector<double> tilt_values;
  for (int i = 0; i < 4; ++i)
    tilt_values.push_back(std::atan(mu) * 180.0 / M_PI + 0.1 * seed_noise(derive_seed(2024, 1000 + i)));
  for (double v : tilt_values) tilt_mean += v / 4.0;
  for (double v : tilt_values) tilt_sq += (v - tilt_mean) * (v - tilt_mean);

  const auto& drop = ev.observables.at("drop").at("rebound");
  const auto& tilt = ev.observables.at("tilt").at("angle");
  CHECK(drop.n == 3);
  CHECK(drop.mean == Approx(drop_mean).epsilon(1e-14));
  CHECK(tilt.mean == Approx(tilt_mean).epsilon(1e-14));
  CHECK(tilt.std == Approx(std::sqrt(tilt_sq / 3.0)).epsilon(1e-12));

  REQUIRE(ev.residuals.size() == 3);
  CHECK(ev.residuals[0] == Approx((drop_mean - 60.5) / 60.5 * std::sqrt(2.0)).epsilon(1e-13));
  CHECK(ev.residuals[1] == Approx((tilt_mean - 22.8) / 0.5).epsilon(1e-13));
  CHECK(ev.residuals[2] == Approx((tilt_mean - 22.0) * std::sqrt(0.5)).epsilon(1e-13));
  CHECK(ev.scalar == Approx(ev.residuals.squaredNorm()).epsilon(1e-15));
  CHECK(ev.simulated[1] == ev.simulated[2]);

  // Observables NaN in some replicates average over the measurable ones only.
  int even_seeds = 0;
  for (int i = 0; i < 4; ++i) even_seeds += derive_seed(2024, 1000 + i) % 2 == 0 ? 1 : 0;
  const auto& sometimes = ev.observables.at("tilt").at("sometimes");
  CHECK(sometimes.n == even_seeds);
  CHECK(sometimes.invalid == 4 - even_seeds);
  CHECK((even_seeds > 0 ? sometimes.mean == 1.0 : std::isnan(sometimes.mean)));
}

TEST_CASE("a batch gives the same numbers with one and with two threads", "[objective]") {
  std::vector<Eigen::VectorXd> points{point(0.2, 0.9), point(0.5, 0.5), point(0.8, 0.1), point(0.35, 0.65),
                                      point(0.5, 0.5)};
  ObjectiveOptions one, two;
  one.threads = 1;
  two.threads = 2;
  TwoRigs rigs_one, rigs_two;
  StudyObjective a(two_rig_study(), rigs_one, one);
  StudyObjective b(two_rig_study(), rigs_two, two);
  const auto ra = a.batch(points);
  const auto rb = b.batch(points);
  REQUIRE(ra.size() == points.size());
  for (std::size_t p = 0; p < points.size(); ++p) {
    CHECK(ra[p].residuals == rb[p].residuals);
    CHECK(ra[p].scalar == rb[p].scalar);
    CHECK(ra[p].observables.at("tilt").at("angle").values == rb[p].observables.at("tilt").at("angle").values);
  }
  // The repeated point shares its runs with the earlier one: 4 distinct points x 7 runs.
  CHECK(*rigs_one.calls == 28);
  CHECK(*rigs_two.calls == 28);
  CHECK(ra[1].new_runs == 7);
  CHECK(ra[4].new_runs == 0);
  CHECK(ra[4].residuals == ra[1].residuals);
  CHECK(a.rig_runs() == 28);
  CHECK(a.evaluations() == 5);

  // Evaluating one point at a time reuses the batch's runs and gives the same numbers.
  const Evaluation single = a.evaluate(points[2]);
  CHECK(single.residuals == ra[2].residuals);
  CHECK(single.new_runs == 0);
  REQUIRE(a.history().size() == 6);
  CHECK(a.history().back().rig_runs == 28);
  CHECK(a.history().back().scalar == ra[2].scalar);
}

TEST_CASE("a rig that ignores a parameter reuses its runs when only that parameter moves", "[objective]") {
  Study s = two_rig_study();
  s.rigs[0].parameter_keys = {"contact.e"};
  s.rigs[1].parameter_keys = {"contact.mu"};
  TwoRigs rigs;
  StudyObjective objective(s, rigs);
  objective.evaluate(point(0.4, 0.3));
  const Evaluation moved = objective.evaluate(point(0.4, 0.6));  // only the tilt rig sees mu
  CHECK(moved.new_runs == 4);
  CHECK(*rigs.calls == 11);
}

TEST_CASE("unmeasurable and missing observables", "[objective]") {
  Study s = two_rig_study();
  s.measurements = {{"tilt", "angle", 22.8, 0.5, ErrorKind::relative, 1.0},
                    {"drop", "rebound", 60.5, 0.0, ErrorKind::relative, 4.0}};
  const auto nan_rig = [](const RunRequest& r) -> Observables {
    if (r.rig == "drop") return {{"rebound", std::nan("")}};
    return {{"angle", 20.0}};
  };
  ObjectiveOptions options;
  options.unmeasurable_residual = 3.0;
  StudyObjective objective(s, nan_rig, options);
  const Evaluation ev = objective.evaluate(point(0.5, 0.5));
  CHECK(ev.residuals[1] == Approx(3.0 * 2.0));
  CHECK(std::isnan(ev.simulated[1]));

  const auto missing_rig = [](const RunRequest&) -> Observables { return {{"rebound_height", 1.0}}; };
  StudyObjective missing(two_rig_study(), missing_rig);
  try {
    missing.evaluate(point(0.5, 0.5));
    FAIL("a missing observable was accepted");
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    CHECK(what.find("rebound") != std::string::npos);
    CHECK(what.find("rebound_height") != std::string::npos);
  }
}

TEST_CASE("a failing rig run is reported with its rig and seed", "[objective]") {
  const auto failing = [](const RunRequest& r) -> Observables {
    if (r.rig == "tilt") throw std::runtime_error("plate did not tilt");
    return {{"rebound", 1.0}};
  };
  StudyObjective objective(two_rig_study(), failing);
  try {
    objective.evaluate(point(0.5, 0.5));
    FAIL("a failing run was not reported");
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    CHECK(what.find("tilt") != std::string::npos);
    CHECK(what.find("plate did not tilt") != std::string::npos);
  }
}

TEST_CASE("study definitions are checked with names", "[objective]") {
  const auto expect_error = [](Study s, const std::string& text) {
    try {
      StudyObjective objective(s, TwoRigs{});
      FAIL("accepted a study that should mention " + text);
    } catch (const std::invalid_argument& e) {
      CHECK(std::string(e.what()).find(text) != std::string::npos);
    }
  };
  Study s = two_rig_study();
  s.measurements.push_back({"heap", "angle", 30.0, 1.0, ErrorKind::relative, 1.0});
  expect_error(s, "heap");
  s = two_rig_study();
  s.measurements[1].spread = 0.0;
  expect_error(s, "tilt.angle");
  s = two_rig_study();
  s.rigs[0].replicates = 0;
  expect_error(s, "drop");
  s = two_rig_study();
  s.rigs[1].parameter_keys = {"contact.typo"};
  expect_error(s, "contact.typo");

  StudyObjective objective(two_rig_study(), TwoRigs{});
  CHECK_THROWS_AS(objective.evaluate(point(0.95, 0.5)), std::invalid_argument);
}
