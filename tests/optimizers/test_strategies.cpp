// Calibration strategies on a fake bench: analytic rigs of the contact parameters with seeded noise,
// registered like real rigs and run through the study files, the evaluation store and the ledgers.
//   drop:   rebound_height_mm = 200 e^2                        (free fall, e = sqrt(h'/h))
//   slide:  sliding_angle_deg = atan(mu_s)                      (mu_s = tan(alpha))
//   roll:   rolling_distance_mm = S sin(b)/mu_r - S cos(b)     (energy balance, S = 30 mm, b = 20 deg),
//           times a hop factor that grows with the stem-steel restitution
//   repose: repose_angle_deg = 10 + 30 (1 - exp(-(2 mu_s + 12 mu_r))) (1 - 0.3 a e) + 2 (mu_s,steel - 0.589):
//           rises with both frictions and saturates, falls with restitution, and a = lift speed / 0.05 (a
//           faster lift throws the pieces harder, so restitution weighs more)
//   shear:  internal_friction_deg = atan(mu_s2 + 1.5 mu_r2)    (a test that loads stem-stem sliding)
// Every observable gets relative noise noise * z(seed), z standard normal.
#include <unistd.h>

#include <atomic>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "experiments/rig.hpp"
#include "optimizers/report/report_markdown.hpp"
#include "optimizers/report/results_json.hpp"
#include "optimizers/strategies/study_session.hpp"
#include "optimizers/study/study_loader.hpp"
#include "tests/support/temp_dir.hpp"

using namespace demcal::optimizers;
namespace ex = demcal::experiments;

namespace {

constexpr double kDeg = 180.0 / M_PI;
std::atomic<long> g_fake_runs{0};

double noisy(const ex::Config& cfg, const ex::RunContext& context, double value) {
  ++g_fake_runs;
  return value * (1.0 + cfg.get_double("noise") * standard_normal(context.seed, 0));
}

ex::RigResult result_of(const std::string& name, double value) {
  ex::RigResult r;
  r.observables[name] = value;
  return r;
}

ex::RigResult fake_drop(const ex::Config& cfg, const ex::RunContext& c) {
  const double e = cfg.get_double("contact.stem-steel.restitution");
  return result_of("rebound_height_mm", noisy(cfg, c, 200.0 * e * e));
}

ex::RigResult fake_slide(const ex::Config& cfg, const ex::RunContext& c) {
  return result_of("sliding_angle_deg",
                   noisy(cfg, c, std::atan(cfg.get_double("contact.stem-steel.static_friction")) * kDeg));
}

ex::RigResult fake_roll(const ex::Config& cfg, const ex::RunContext& c) {
  const double mu_r = cfg.get_double("contact.stem-steel.rolling_friction");
  const double e = cfg.get_double("contact.stem-steel.restitution");
  const double S = 30.0, beta = 20.0 / kDeg;
  const double hop = 1.0 + 0.5 * (e - 0.3);
  return result_of("rolling_distance_mm",
                   noisy(cfg, c, (S * std::sin(beta) / mu_r - S * std::cos(beta)) * hop));
}

double repose_angle(double e, double mu, double mur, double speed_factor, double steel_mu) {
  return 10.0 + 30.0 * (1.0 - std::exp(-(2.0 * mu + 12.0 * mur))) * (1.0 - 0.3 * speed_factor * e) +
         2.0 * (steel_mu - 0.589);
}

ex::RigResult fake_repose(const ex::Config& cfg, const ex::RunContext& c) {
  const double angle = repose_angle(
      cfg.get_double("contact.stem-stem.restitution"), cfg.get_double("contact.stem-stem.static_friction"),
      cfg.get_double("contact.stem-stem.rolling_friction"), cfg.get_double("lift_speed") / 0.05,
      cfg.get_double("contact.stem-steel.static_friction"));
  return result_of("repose_angle_deg", noisy(cfg, c, angle));
}

ex::RigResult fake_shear(const ex::Config& cfg, const ex::RunContext& c) {
  const double mu = cfg.get_double("contact.stem-stem.static_friction");
  const double mur = cfg.get_double("contact.stem-stem.rolling_friction");
  return result_of("internal_friction_deg", noisy(cfg, c, std::atan(mu + 1.5 * mur) * kDeg));
}

const ex::RigRegistration kDrop{"cal-fake-drop", fake_drop};
const ex::RigRegistration kSlide{"cal-fake-slide", fake_slide};
const ex::RigRegistration kRoll{"cal-fake-roll", fake_roll};
const ex::RigRegistration kRepose{"cal-fake-repose", fake_repose};
const ex::RigRegistration kShear{"cal-fake-shear", fake_shear};

struct TempDir : demcal::testing::TempDir {
  TempDir() : demcal::testing::TempDir("demcal-strategy-test") {}
};

const char* kContacts = R"(
[contact.stem-steel]
restitution = 0.5
static_friction = 0.5
rolling_friction = 0.05
[contact.stem-stem]
restitution = 0.5
static_friction = 0.5
rolling_friction = 0.05
)";

const char* kTruth = R"(
[truth]
e1 = 0.321
mu1 = 0.589
mur1 = 0.078
e2 = 0.21
mu2 = 0.24
mur2 = 0.03
)";

// The paper's four rigs as a twin study (Table 5 as the truth), with bench-like rig replicates, the
// study's protocol for the paper path (15 replicates per sweep point) and the direct strategies'
// settings of experiments/paper/study.toml.
std::string twin_study(const std::string& extra = "", int nlopt_evaluations = 60) {
  return R"(name = "fake twin"
seed = 11
threads = 2
[rigs.drop]
config = "drop.toml"
replicates = 5
parameters = ["e1", "mu1", "mur1"]
[rigs.slide]
config = "slide.toml"
replicates = 5
parameters = ["e1", "mu1", "mur1"]
[rigs.roll]
config = "roll.toml"
replicates = 5
parameters = ["e1", "mu1", "mur1"]
[rigs.repose]
config = "repose.toml"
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
spread = 2.0
error = "standardised"
[[measurements]]
rig = "slide"
observable = "sliding_angle_deg"
spread = 1.5
error = "standardised"
[[measurements]]
rig = "roll"
observable = "rolling_distance_mm"
cv = 0.1
error = "standardised"
[[measurements]]
rig = "repose"
observable = "repose_angle_deg"
cv = 0.0313
error = "standardised"
[nlopt]
max_evaluations = )" +
         std::to_string(nlopt_evaluations) + R"(
xtol_abs = 2e-3
initial_step = 0.15
[ceres]
max_iterations = 8
[twin]
seed = 5
noise_scale = 0.25
)" + std::string(kTruth) +
         extra;
}

// The rig files of the fake bench; `noise` is each replicate's relative noise.
void write_rigs(const TempDir& dir, double noise) {
  const std::string n = "noise = " + std::to_string(noise) + "\n";
  dir.write("drop.toml", "rig = \"cal-fake-drop\"\n" + n + kContacts);
  dir.write("slide.toml", "rig = \"cal-fake-slide\"\n" + n + kContacts);
  dir.write("roll.toml", "rig = \"cal-fake-roll\"\n" + n + kContacts);
  dir.write("repose.toml", "rig = \"cal-fake-repose\"\nlift_speed = 0.05\n" + n + kContacts);
  dir.write("repose_fast.toml", "rig = \"cal-fake-repose\"\nlift_speed = 0.2\n" + n + kContacts);
  dir.write("shear.toml", "rig = \"cal-fake-shear\"\n" + n + kContacts);
}

// Two more stem-stem tests: a heap lifted four times faster and a shear test.
const char* kExtraObservables = R"(
[rigs.repose_fast]
config = "repose_fast.toml"
replicates = 2
[rigs.shear]
config = "shear.toml"
replicates = 2
parameters = ["mu2", "mur2"]
[[measurements]]
rig = "repose_fast"
observable = "repose_angle_deg"
cv = 0.0313
error = "standardised"
[[measurements]]
rig = "shear"
observable = "internal_friction_deg"
spread = 0.5
error = "standardised"
)";

StudyDefinition load(const TempDir& dir, const std::string& text) {
  dir.write("study.toml", text);
  return load_study(dir.path / "study.toml");
}

SessionResult run(const StudyDefinition& def, const std::string& strategies,
                  const std::filesystem::path& out = {}) {
  SessionOptions options;
  options.out_dir = out;
  return run_session(def, parse_strategy_list(strategies, def), options);
}

const StrategyResult& strategy(const SessionResult& s, const std::string& name) {
  for (const auto& r : s.strategies)
    if (r.strategy == name) return r;
  FAIL("no strategy " << name);
  return s.strategies.front();
}

// How far an estimate of x may honestly be from the truth: the noise on its measurement (bench-like
// noise plus the replicate noise of the truth and of the simulation, both means of R replicates)
// carried through the response's slope, times 4.
double noise_tolerance(const SessionResult& s, std::size_t measurement, double slope, double rig_noise,
                       int replicates) {
  const double value = s.twin->simulated[measurement];
  const double replicate_sd = rig_noise * std::abs(value) * std::sqrt(2.0 / replicates);
  const double sd = std::hypot(s.twin->noise_std[measurement], replicate_sd);
  return 4.0 * sd / std::abs(slope);
}

double slope_drop(double e) { return 400.0 * e; }
double slope_slide(double mu) { return kDeg / (1.0 + mu * mu); }
double slope_roll(double mur, double e) {
  return -30.0 * std::sin(20.0 / kDeg) / (mur * mur) * (1.0 + 0.5 * (e - 0.3));
}

nlohmann::json read_json(const std::filesystem::path& file) {
  std::ifstream in(file);
  return nlohmann::json::parse(in);
}

// results.json without what legitimately differs between a fresh and a resumed session.
// Rig seconds are the recorded times of the runs, which differ where a run had to be made again.
nlohmann::json comparable(nlohmann::json j) {
  j.erase("wall_s");
  j.erase("store");
  for (auto& s : j["strategies"]) {
    s.erase("wall_s");
    s.erase("simulated_runs");
    s.erase("reused_runs");
    s.erase("rig_seconds");
  }
  return j;
}

}  // namespace

TEST_CASE("the paper path recovers the stem-steel truth and shows the stem-stem solution set",
          "[strategies][paper]") {
  TempDir dir;
  write_rigs(dir, 0.01);
  const StudyDefinition def = load(dir, twin_study());
  const SessionResult s = run(def, "paper");
  const StrategyResult& r = strategy(s, "paper");
  REQUIRE(r.paper);
  const PaperDetails& p = *r.paper;

  // Stem-steel: each sweep's inversion lands on the truth within half a sweep step.
  REQUIRE(p.sweeps.size() == 3);
  CHECK(std::abs(r.parameters.at("e1") - 0.321) < 0.05);
  CHECK(std::abs(r.parameters.at("mu1") - 0.589) < 0.05);
  CHECK(std::abs(r.parameters.at("mur1") - 0.078) < 0.005);
  for (const auto& sweep : p.sweeps) {
    INFO(sweep.settings.parameter << ": " << sweep.inversion.message);
    CHECK(sweep.inversion.status == InversionStatus::unique_root);
    CHECK(sweep.fit.r2 > 0.99);
    CHECK(sweep.points.size() == (sweep.settings.parameter == "mur1" ? 11u : 9u));
  }
  // The study's protocol: the drop sweep holds the frictions at 0, the roll sweep holds e and mu_s at
  // their calibrated values.
  CHECK(p.sweeps[0].held.at("mu1") == 0.0);
  CHECK(p.sweeps[0].held.at("mur1") == 0.0);
  CHECK(p.sweeps[1].held.at("e1") == p.sweeps[0].calibrated);
  CHECK(p.sweeps[1].held.at("mur1") == 0.0);
  CHECK(p.sweeps[2].held.at("e1") == p.sweeps[0].calibrated);
  CHECK(p.sweeps[2].held.at("mu1") == p.sweeps[1].calibrated);

  // Stem-stem: Table 1's path picks its second step, the CCD is centred there with steps 1 and 3 at
  // the axial levels (Table 2: coded step 0.1 / 1.682 for e and mu_s).
  CHECK(p.steepest_ascent.path[p.steepest_ascent.best].number == 2);
  CHECK(p.coding[0].centre == Approx(0.25));
  CHECK(p.coding[0].step == Approx(0.1 / std::pow(8.0, 0.25)));
  CHECK(p.coding[2].step == Approx(0.02 / std::pow(8.0, 0.25)));
  CHECK(p.design.size() == 20u);
  // The six centre points carry independent seeds, so the ANOVA has pure error.
  REQUIRE(p.rsm.anova.pure_error);
  CHECK(p.rsm.anova.pure_error->df == 5);
  CHECK(p.rsm.anova.pure_error->ss > 0.0);

  // One response, three parameters: a whole surface of solutions, and the truth lies on it.
  CHECK_FALSE(p.solutions.unique);
  REQUIRE(p.solutions.points.size() > 20u);
  double nearest = INFINITY;
  for (const auto& point : p.solutions.points) {
    const Eigen::VectorXd x = natural_point(point.x, p.coding);
    const Eigen::Vector3d scaled((x[0] - 0.21) / 0.6, (x[1] - 0.24) / 0.7, (x[2] - 0.03) / 0.115);
    nearest = std::min(nearest, scaled.norm());
  }
  CHECK(nearest < 0.03);  // 3 % of the box, about the spacing of the set's grid lines
  CHECK_FALSE(r.identifiability.identifiable);
  CHECK(r.identifiability.unidentified == std::vector<std::string>{"e2", "mu2", "mur2"});
  CHECK_THAT(r.identifiability.suggestions.front(), Catch::Contains("repose") && Catch::Contains("screw"));

  // The pick reproduces the target on the surface and the verification runs every rig there.
  CHECK(p.rsm.surface.predict(p.pick_coded) == Approx(p.target).margin(1e-6));
  REQUIRE(r.observables.size() == 4u);
  CHECK(std::abs(r.observables[3].rel_error) < 0.03);
  const std::size_t planned = 9 * 15 + 9 * 15 + 11 * 15 + 6 * 1 + 20 * 1 + (5 + 5 + 5 + 2);
  CHECK(r.rig_runs <= planned);
  CHECK(r.rig_runs >= planned - 10);  // only points that coincide are shared
}

TEST_CASE("direct strategies recover the identifiable truth within noise and say what they cannot fix",
          "[strategies][direct]") {
  TempDir dir;
  const double rig_noise = 0.01;
  write_rigs(dir, rig_noise);
  const StudyDefinition def = load(dir, twin_study());
  const SessionResult s = run(def, "nlopt:LN_BOBYQA,ceres,paper");
  for (const std::string name : {"nlopt:LN_BOBYQA", "ceres"}) {
    INFO(name);
    const StrategyResult& r = strategy(s, name);
    const double e = r.parameters.at("e1"), mu = r.parameters.at("mu1"), mur = r.parameters.at("mur1");
    CHECK(std::abs(e - 0.321) < noise_tolerance(s, 0, slope_drop(0.321), rig_noise, 5));
    CHECK(std::abs(mu - 0.589) < noise_tolerance(s, 1, slope_slide(0.589), rig_noise, 5));
    CHECK(std::abs(mur - 0.078) < noise_tolerance(s, 2, slope_roll(0.078, 0.321), rig_noise, 5));
    // The heap is matched although its three parameters are not determined.
    CHECK(std::abs(r.observables[3].rel_error) < 0.02);
    CHECK(r.error < 1.0);  // within a bench spread on every measurement
    // Six parameters and four measurements: the fit reaches the misfit the truth itself leaves.
    CHECK(r.noise_floor == s.floor_direct->error);
    CHECK(r.error <= r.noise_floor);

    const Identifiability& id = r.identifiability;
    CHECK(id.assessed);
    CHECK_FALSE(id.identifiable);
    CHECK(id.rank == 4);  // four measurements
    CHECK(id.null_directions.cols() == 2);
    for (const auto& u : id.unidentified) CHECK((u == "e2" || u == "mu2" || u == "mur2"));
    CHECK_FALSE(id.unidentified.empty());
    CHECK_THAT(id.statement, Catch::Contains("Not identifiable"));
    CHECK_THAT(id.suggestions.front(), Catch::Contains("second repose condition"));
    // Uncertainty: the stem-steel ones have one, the unidentified ones do not pretend to.
    CHECK(std::isfinite(r.uncertainty.at("e1")));
    for (const auto& u : id.unidentified) CHECK(std::isnan(r.uncertainty.at(u)));
    // Convergence history: one entry per objective point, rig runs never decreasing.
    REQUIRE(r.history.size() > 5);
    for (std::size_t i = 1; i < r.history.size(); ++i)
      CHECK(r.history[i].rig_runs >= r.history[i - 1].rig_runs);
    CHECK(r.history.back().rig_runs == r.rig_runs);
  }
  // The least-squares fit spends fewer rig runs than the paper path.
  CHECK(strategy(s, "ceres").rig_runs < strategy(s, "paper").rig_runs);

  // The noise floor is the study objective at the truth: the standardised residuals of what the rigs
  // give there (with the strategies' seeds) against the synthetic measurements.
  for (const auto* floor : {&*s.floor_paper, &*s.floor_direct}) {
    double sum = 0.0;
    for (std::size_t k = 0; k < s.study.measurements.size(); ++k) {
      const auto& m = s.study.measurements[k];
      CHECK(floor->simulated[k] != s.twin->simulated[k]);  // other seeds than the truth's runs
      sum += std::pow((floor->simulated[k] - m.value) / m.spread, 2);
    }
    CHECK(floor->error == Approx(sum).epsilon(1e-12));
    CHECK(floor->error > 0.0);
  }
  CHECK(strategy(s, "paper").noise_floor == s.floor_paper->error);
}

TEST_CASE("with a second repose condition and a shear test all six parameters are recovered",
          "[strategies][direct]") {
  TempDir dir;
  const double rig_noise = 0.002;
  write_rigs(dir, rig_noise);
  // BOBYQA needs more than the main study's 60 points to settle six parameters tightly.
  const StudyDefinition def = load(dir, twin_study(kExtraObservables, 300));
  const SessionResult s = run(def, "ceres,nlopt:LN_BOBYQA");
  for (const std::string name : {"ceres", "nlopt:LN_BOBYQA"}) {
    INFO(name);
    const StrategyResult& r = strategy(s, name);
    CHECK(r.identifiability.identifiable);
    CHECK(r.identifiability.rank == 6);
    CHECK(r.identifiability.unidentified.empty());
    const auto truth = s.twin->truth;
    for (const auto& [p, value] : truth) {
      INFO(p << " = " << r.parameters.at(p) << ", truth " << value << ", std " << r.uncertainty.at(p));
      CHECK(std::isfinite(r.uncertainty.at(p)));
      // The estimate is within four of its own standard deviations of the truth.
      CHECK(std::abs(r.parameters.at(p) - value) < 4.0 * r.uncertainty.at(p));
    }
  }
}

TEST_CASE("results.json has the agreed keys and a resumed session repeats nothing", "[strategies][report]") {
  TempDir dir;
  write_rigs(dir, 0.01);
  const StudyDefinition def = load(dir, twin_study());
  const auto out = dir.path / "out";
  const std::string strategies = "paper,nlopt:LN_BOBYQA,ceres";

  const long before = g_fake_runs;
  const SessionResult first = run(def, strategies, out);
  PlotSettings no_render;
  no_render.render = false;
  write_session_outputs(first, out, no_render);
  const long simulated_first = g_fake_runs - before;
  CHECK(static_cast<std::size_t>(simulated_first) == first.store_new_runs);
  const nlohmann::json j = read_json(out / "results.json");

  CHECK(j["study"]["file"] == (dir.path / "study.toml").string());
  CHECK(j["study"]["seed"] == 11);
  CHECK(j["demcal"].contains("version"));
  CHECK(j["demcal"].contains("git"));
  REQUIRE(j["strategies"].size() == 3);
  for (const auto& r : j["strategies"]) {
    for (const char* key : {"strategy", "evaluations", "wall_s", "parameters", "uncertainty", "observables",
                            "parameter_error", "history", "identifiability", "noise_floor", "at_noise_floor"})
      CHECK(r.contains(key));
    CHECK(r["parameters"].size() == 6);
    CHECK(r["evaluations"].get<std::size_t>() > 0);
    for (const char* label : {"drop.rebound_height_mm", "slide.sliding_angle_deg", "roll.rolling_distance_mm",
                              "repose.repose_angle_deg"}) {
      REQUIRE(r["observables"].contains(label));
      for (const char* key : {"sim", "measured", "rel_error"}) CHECK(r["observables"][label].contains(key));
    }
    const double e = r["parameters"]["e1"];
    CHECK(r["parameter_error"]["e1"]["abs"].get<double>() == Approx(std::abs(e - 0.321)).margin(1e-15));
    CHECK(r["parameter_error"]["e1"]["rel"].get<double>() ==
          Approx(std::abs(e - 0.321) / 0.321).margin(1e-15));
  }
  CHECK(j["strategies"][0].contains("paper"));
  CHECK(j["truth"]["noise_floor"]["paper"]["error"].get<double>() == first.floor_paper->error);
  CHECK(j["truth"]["noise_floor"]["direct"]["rig_runs"].get<std::size_t>() == 0);  // a subset under CRN
  CHECK(std::filesystem::exists(out / "report.md"));
  CHECK(std::filesystem::exists(out / "convergence.gp"));
  CHECK(std::filesystem::exists(out / "response_surface.gp"));
  CHECK(std::filesystem::exists(out / "sweep_3.gp"));

  SECTION("reopening a finished session runs nothing and gives the same results") {
    const long mark = g_fake_runs;
    const SessionResult again = run(def, strategies, out);
    CHECK(g_fake_runs == mark);
    CHECK(again.store_new_runs == 0);
    CHECK(again.store_records_loaded == first.store_new_runs);
    write_session_outputs(again, out, no_render);
    const nlohmann::json k = read_json(out / "results.json");
    CHECK(comparable(k) == comparable(j));
    for (std::size_t i = 0; i < 3; ++i)
      CHECK(k["strategies"][i]["rig_seconds"] == j["strategies"][i]["rig_seconds"]);
  }
  SECTION("a session killed half way resumes with only the missing runs") {
    // Keep the first half of the journal and a torn last line, as a kill during a write leaves it.
    const auto journal = out / "evaluations.jsonl";
    std::ifstream in(journal);
    std::vector<std::string> lines;
    for (std::string line; std::getline(in, line);) lines.push_back(line);
    in.close();
    const std::size_t kept = lines.size() / 2;
    std::ofstream cut(journal, std::ios::trunc);
    for (std::size_t i = 0; i < kept; ++i) cut << lines[i] << "\n";
    cut << lines[kept].substr(0, lines[kept].size() / 2);
    cut.close();

    const long mark = g_fake_runs;
    const SessionResult resumed = run(def, strategies, out);
    CHECK(static_cast<std::size_t>(g_fake_runs - mark) == lines.size() - kept);
    CHECK(resumed.store_records_loaded == kept);
    write_session_outputs(resumed, out, no_render);
    CHECK(comparable(read_json(out / "results.json")) == comparable(j));
  }
}

TEST_CASE("strategy names", "[strategies]") {
  TempDir dir;
  write_rigs(dir, 0.01);
  const StudyDefinition def = load(dir, twin_study());
  const auto list = parse_strategy_list("paper, nlopt:LN_NELDERMEAD,ceres,nlopt", def);
  REQUIRE(list.size() == 4);
  CHECK(list[1].text() == "nlopt:LN_NELDERMEAD");
  CHECK(list[3].text() == "nlopt:LN_BOBYQA");  // the study's [nlopt] algorithm
  CHECK_THROWS_WITH(parse_strategy_name("nlopt:LD_LBFGS", def), Catch::Contains("LD_LBFGS"));
  CHECK_THROWS_WITH(parse_strategy_name("simplex", def),
                    Catch::Contains("simplex") && Catch::Contains("paper"));
}
