#include <catch2/catch.hpp>
#include <cmath>
#include <map>
#include <memory>
#include <random>
#include <regex>
#include <stdexcept>
#include <string>

#include "objectives/objective.hpp"
#include "optimizers/direct/ceres_fit.hpp"
#include "optimizers/direct/jacobian_rank.hpp"
#include "optimizers/direct/nlopt_minimizer.hpp"
#include "optimizers/strategies/direct_strategy.hpp"

using namespace demcal::objectives;
using namespace demcal::optimizers;

namespace {

constexpr double kTrueE = 0.55;
constexpr double kTrueMu = 0.42;
constexpr double kDeg = 180.0 / M_PI;

double rebound(double e) { return 200.0 * e * e; }
double angle(double mu) { return std::atan(mu) * kDeg; }

// Noise-free analytic rigs: a drop test (rebound height 200 e^2) and a tilting plate (atan(mu) in degrees).
Observables analytic_rigs(const RunRequest& r) {
  if (r.rig == "drop") return {{"rebound", rebound(r.parameters.at("contact.e"))}};
  if (r.rig == "tilt") return {{"angle", angle(r.parameters.at("contact.mu"))}};
  throw std::runtime_error("no rig " + r.rig);
}

ParameterSpace e_and_mu() {
  ParameterSpace s;
  s.add({"e", "contact.e", 0.1, 0.9, std::nullopt, std::nullopt, std::nullopt});
  s.add({"mu", "contact.mu", 0.1, 1.0, std::nullopt, std::nullopt, std::nullopt});
  return s;
}

// Measurements generated at the true parameters.
Study exact_study() {
  Study s;
  s.space = e_and_mu();
  s.rigs = {{"drop", 1, {}}, {"tilt", 1, {}}};
  s.measurements = {{"drop", "rebound", rebound(kTrueE), 0.0, ErrorKind::relative, 1.0},
                    {"tilt", "angle", angle(kTrueMu), 0.0, ErrorKind::relative, 1.0}};
  return s;
}

// The analytic rigs cost nothing, so one thread avoids waking a pool for every point; the
// noise-free Ceres test keeps the default pool to cover parallel Jacobian batches.
ObjectiveOptions one_thread() {
  ObjectiveOptions o;
  o.threads = 1;
  return o;
}

void require_near_truth(const Eigen::VectorXd& x, double tolerance) {
  REQUIRE(x.size() == 2);
  CHECK(std::abs(x[0] - kTrueE) < tolerance);
  CHECK(std::abs(x[1] - kTrueMu) < tolerance);
}

}  // namespace

TEST_CASE("local NLopt algorithms find the minimum of the analytic two-rig problem", "[nlopt]") {
  for (const std::string algorithm : {"LN_BOBYQA", "LN_NELDERMEAD"}) {
    INFO(algorithm);
    StudyObjective objective(exact_study(), analytic_rigs, one_thread());
    NloptOptions options;
    options.algorithm = algorithm;
    options.max_evaluations = 2000;
    const NloptResult r = minimize_nlopt(objective, options);
    require_near_truth(r.x, 1e-4);
    CHECK(r.success);
    CHECK(r.f < 1e-8);
    CHECK(r.parameters.at("e") == r.x[0]);
    CHECK(r.evaluations == objective.evaluations());
    CHECK(r.history.size() == r.evaluations);
    CHECK(r.rig_runs <= 2 * r.evaluations);
    for (std::size_t i = 1; i < r.history.size(); ++i)
      CHECK(r.history[i].rig_runs >= r.history[i - 1].rig_runs);
  }
}

TEST_CASE("GN_DIRECT_L gets close on a bounded budget", "[nlopt]") {
  StudyObjective objective(exact_study(), analytic_rigs, one_thread());
  NloptOptions options;
  options.algorithm = "GN_DIRECT_L";
  options.max_evaluations = 300;
  const NloptResult r = minimize_nlopt(objective, options);
  require_near_truth(r.x, 1e-2);
  CHECK(r.evaluations <= 300);
  CHECK(r.result_code == "MAXEVAL_REACHED");
}

TEST_CASE("the rig-run budget stops NLopt", "[nlopt]") {
  StudyObjective objective(exact_study(), analytic_rigs, one_thread());
  NloptOptions options;
  options.algorithm = "LN_NELDERMEAD";
  options.max_evaluations = 1000;
  options.max_rig_runs = 10;
  const NloptResult r = minimize_nlopt(objective, options);
  CHECK(r.result_code == "MAXRUNS_REACHED");
  CHECK(r.rig_runs >= 10);
  CHECK(r.rig_runs < 12);  // one evaluation costs at most two runs
}

TEST_CASE("unknown or unusable NLopt algorithm names list the valid ones", "[nlopt]") {
  const auto names = nlopt_algorithm_names();
  CHECK(std::find(names.begin(), names.end(), "LN_BOBYQA") != names.end());
  CHECK(std::find(names.begin(), names.end(), "LD_LBFGS") == names.end());
  StudyObjective objective(exact_study(), analytic_rigs, one_thread());
  for (const std::string bad : {"LN_BOBYQUA", "LD_LBFGS"}) {
    NloptOptions options;
    options.algorithm = bad;
    try {
      minimize_nlopt(objective, options);
      FAIL("accepted algorithm " + bad);
    } catch (const std::invalid_argument& e) {
      const std::string what = e.what();
      CHECK(what.find(bad) != std::string::npos);
      CHECK(what.find("LN_BOBYQA") != std::string::npos);
      CHECK(what.find("GN_DIRECT_L") != std::string::npos);
    }
  }
  CHECK(objective.evaluations() == 0);
}

TEST_CASE("Ceres recovers the true parameters without noise", "[ceres]") {
  for (const auto region : {TrustRegion::levenberg_marquardt, TrustRegion::dogleg})
    for (const auto scheme : {DifferenceScheme::forward, DifferenceScheme::central}) {
      INFO("trust region " << static_cast<int>(region) << ", scheme " << static_cast<int>(scheme));
      StudyObjective objective(exact_study(), analytic_rigs);
      CeresFitOptions options;
      options.trust_region = region;
      options.differences.scheme = scheme;
      const CeresFitResult r = fit_ceres(objective, options);
      require_near_truth(r.x, 1e-6);
      CHECK(r.sum_of_squares < 1e-16);
      CHECK(r.identifiable);
      CHECK(r.rank == 2);
      CHECK(r.evaluations == objective.evaluations());
      CHECK(r.rig_runs == objective.rig_runs());
      CHECK(!r.iterations.empty());
      CHECK(!r.summary.empty());
    }
}

TEST_CASE("Ceres' standard deviations follow from the Jacobian of standardised residuals", "[ceres]") {
  const double sigma_h = 1.5, sigma_a = 0.4;
  Study s = exact_study();
  s.measurements[0].kind = s.measurements[1].kind = ErrorKind::standardised;
  s.measurements[0].spread = sigma_h;
  s.measurements[1].spread = sigma_a;
  StudyObjective objective(s, analytic_rigs, one_thread());
  CeresFitOptions options;
  options.differences.scheme = DifferenceScheme::central;  // exact for the quadratic rebound
  const CeresFitResult r = fit_ceres(objective, options);
  REQUIRE(r.covariance_available);
  CHECK_FALSE(r.scaled_by_residual_variance);
  // Linearised propagation: std(e) = sigma_h / (d rebound / d e), std(mu) = sigma_a / (d angle / d mu).
  CHECK(r.std[0] == Approx(sigma_h / (400.0 * kTrueE)).epsilon(1e-6));
  CHECK(r.std[1] == Approx(sigma_a * (1.0 + kTrueMu * kTrueMu) / kDeg).epsilon(1e-2));
  CHECK(std::abs(r.correlation(0, 1)) < 1e-12);  // each rig sees one parameter
  CHECK(r.correlation(0, 0) == Approx(1.0));
}

TEST_CASE("Ceres' reported std matches the scatter of estimates over noise seeds", "[ceres]") {
  const int seeds = 20;
  SECTION("standardised residuals, one measurement per observable") {
    const double sigma_h = 1.5, sigma_a = 0.4;
    Eigen::Vector2d squared_error = Eigen::Vector2d::Zero(), reported = Eigen::Vector2d::Zero();
    for (int k = 0; k < seeds; ++k) {
      std::mt19937_64 rng(1000 + k);
      std::normal_distribution<double> normal;
      Study s = exact_study();
      s.measurements = {
          {"drop", "rebound", rebound(kTrueE) + sigma_h * normal(rng), sigma_h, ErrorKind::standardised, 1.0},
          {"tilt", "angle", angle(kTrueMu) + sigma_a * normal(rng), sigma_a, ErrorKind::standardised, 1.0}};
      StudyObjective objective(s, analytic_rigs, one_thread());
      const CeresFitResult r = fit_ceres(objective);
      REQUIRE(r.covariance_available);
      squared_error += (r.x - Eigen::Vector2d(kTrueE, kTrueMu)).cwiseAbs2();
      reported += r.std;
    }
    const Eigen::Vector2d scatter = (squared_error / seeds).cwiseSqrt();
    const Eigen::Vector2d mean_std = reported / seeds;
    for (int i = 0; i < 2; ++i) {
      INFO("parameter " << i << ": scatter " << scatter[i] << ", reported " << mean_std[i]);
      CHECK(scatter[i] / mean_std[i] > 0.5);
      CHECK(scatter[i] / mean_std[i] < 2.0);
    }
  }
  SECTION("relative residuals, three bench trials per observable (scaled by the residual variance)") {
    const double relative_noise = 0.03;
    Eigen::Vector2d squared_error = Eigen::Vector2d::Zero(), reported = Eigen::Vector2d::Zero();
    for (int k = 0; k < seeds; ++k) {
      std::mt19937_64 rng(5000 + k);
      std::normal_distribution<double> normal;
      Study s = exact_study();
      s.measurements.clear();
      for (int trial = 0; trial < 3; ++trial) {
        s.measurements.push_back({"drop", "rebound", rebound(kTrueE) * (1.0 + relative_noise * normal(rng)),
                                  0.0, ErrorKind::relative, 1.0});
        s.measurements.push_back({"tilt", "angle", angle(kTrueMu) * (1.0 + relative_noise * normal(rng)), 0.0,
                                  ErrorKind::relative, 1.0});
      }
      StudyObjective objective(s, analytic_rigs, one_thread());
      const CeresFitResult r = fit_ceres(objective);
      REQUIRE(r.covariance_available);
      CHECK(r.scaled_by_residual_variance);
      CHECK(r.residual_variance == Approx(r.sum_of_squares / 4.0));
      squared_error += (r.x - Eigen::Vector2d(kTrueE, kTrueMu)).cwiseAbs2();
      reported += r.std;
    }
    const Eigen::Vector2d scatter = (squared_error / seeds).cwiseSqrt();
    const Eigen::Vector2d mean_std = reported / seeds;
    for (int i = 0; i < 2; ++i) {
      INFO("parameter " << i << ": scatter " << scatter[i] << ", reported " << mean_std[i]);
      CHECK(scatter[i] / mean_std[i] > 0.5);
      CHECK(scatter[i] / mean_std[i] < 2.0);
    }
  }
}

TEST_CASE("a parameter no rig depends on is reported as not identifiable", "[ceres]") {
  Study s = exact_study();
  s.space.add({"mur", "contact.mur", 0.01, 0.2, std::nullopt, std::nullopt, std::nullopt});
  s.measurements[0].kind = s.measurements[1].kind = ErrorKind::standardised;
  s.measurements[0].spread = s.measurements[1].spread = 1.0;
  StudyObjective objective(s, analytic_rigs, one_thread());
  const CeresFitResult r = fit_ceres(objective);
  CHECK_FALSE(r.identifiable);
  CHECK(r.rank == 2);
  REQUIRE(r.null_directions.cols() == 1);
  CHECK(std::abs(r.null_directions(2, 0)) == Approx(1.0));
  CHECK(std::abs(r.null_directions(0, 0)) < 1e-12);
  REQUIRE(r.covariance_available);  // pseudo-inverse
  CHECK(std::isfinite(r.std[0]));
  CHECK(r.covariance_note.find("Not identifiable") != std::string::npos);
  require_near_truth(r.x.head(2), 1e-6);
}

TEST_CASE("the SVD rank check finds the unseen direction of a product", "[ceres]") {
  // Residuals that depend on a * b only: the direction (b, -a) at (a, b) changes nothing to first order.
  Eigen::MatrixXd J(2, 2);
  const double a = 0.3, b = 0.7;
  J << b, a, 2.0 * b, 2.0 * a;
  const JacobianRank rank = analyse_jacobian(J, 1e-10);
  CHECK(rank.rank == 1);
  REQUIRE(rank.null_directions.cols() == 1);
  const Eigen::Vector2d expected = Eigen::Vector2d(a, -b).normalized();
  CHECK(std::abs(rank.null_directions.col(0).dot(expected)) == Approx(1.0).epsilon(1e-12));
}

namespace {

// Three rigs of two parameters: "ra" sees only a, "rb" only b, "rab" both (it declares no keys).
// Each rig counts its runs.
struct CountingRigs {
  std::map<std::string, int> runs;
  Observables operator()(const RunRequest& r) {
    ++runs[r.rig];
    const double a = r.parameters.count("k.a") ? r.parameters.at("k.a") : 0.0;
    const double b = r.parameters.count("k.b") ? r.parameters.at("k.b") : 0.0;
    if (r.rig == "ra") return {{"y", 3.0 * a}};
    if (r.rig == "rb") return {{"y", -2.0 * b}};
    return {{"y", a + 5.0 * b}};
  }
};

Study sparse_study() {
  Study s;
  s.space.add({"a", "k.a", 0.0, 1.0, std::nullopt, std::nullopt, std::nullopt});
  s.space.add({"b", "k.b", 0.0, 2.0, std::nullopt, std::nullopt, std::nullopt});
  s.rigs = {{"ra", 2, {"k.a"}}, {"rb", 3, {"k.b"}}, {"rab", 1, {}}};
  s.measurements = {{"ra", "y", 1.0, 0.0, ErrorKind::absolute, 1.0},
                    {"rb", "y", 1.0, 0.0, ErrorKind::absolute, 1.0},
                    {"rab", "y", 1.0, 0.0, ErrorKind::absolute, 1.0}};
  return s;
}

}  // namespace

TEST_CASE("a finite-difference Jacobian reruns only the rigs that depend on the moved parameter", "[ceres]") {
  auto rigs = std::make_shared<CountingRigs>();
  StudyObjective objective(
      sparse_study(), [rigs](const RunRequest& r) { return (*rigs)(r); }, one_thread());
  FiniteDifferenceResiduals fd(objective, {});
  Eigen::VectorXd r;
  Eigen::MatrixXd J;
  fd.residuals_and_jacobian(Eigen::Vector2d(0.3, 0.4), r, J);

  // Base point: 2 + 3 + 1 runs. Moving a reruns ra (2) and rab (1); moving b reruns rb (3) and rab (1).
  // A dense count would be 3 points x 6 runs = 18.
  CHECK(rigs->runs["ra"] == 4);
  CHECK(rigs->runs["rb"] == 6);
  CHECK(rigs->runs["rab"] == 3);
  CHECK(objective.rig_runs() == 13);
  // The structural zeros are exact (the reused runs are the same runs), the rest the slopes in the unit
  // box (b spans 2).
  CHECK(J(0, 1) == 0.0);
  CHECK(J(1, 0) == 0.0);
  CHECK(J(0, 0) == Approx(3.0));
  CHECK(J(1, 1) == Approx(-4.0));
  CHECK(J(2, 0) == Approx(1.0));
  CHECK(J(2, 1) == Approx(10.0));

  // A second Jacobian at the same point runs nothing.
  fd.residuals_and_jacobian(Eigen::Vector2d(0.3, 0.4), r, J);
  CHECK(objective.rig_runs() == 13);
}

TEST_CASE("a parameter can have a finite-difference step of its own", "[ceres]") {
  auto rigs = std::make_shared<CountingRigs>();
  StudyObjective objective(
      sparse_study(), [rigs](const RunRequest& r) { return (*rigs)(r); }, one_thread());
  FiniteDifferenceOptions options;
  options.step_fraction_per_parameter = {0.25, std::nan("")};
  FiniteDifferenceResiduals fd(objective, options);
  const Eigen::Vector2d u(0.3, 0.4);
  CHECK(fd.step(0, u) == 0.25);
  CHECK(fd.step(1, u) == options.step_fraction_of_range);
  // The slopes of the linear rigs do not depend on the step.
  Eigen::VectorXd r;
  Eigen::MatrixXd J;
  fd.residuals_and_jacobian(u, r, J);
  CHECK(J(0, 0) == Approx(3.0));
  CHECK(J(1, 1) == Approx(-4.0));
}

TEST_CASE("the planned rig runs of the direct strategies count only the rigs a Jacobian column reruns",
          "[ceres]") {
  StudyDefinition def;
  def.study = sparse_study();
  def.direct.replicates["rb"] = 1;  // the direct strategies' own replicate count
  def.ceres.options.max_iterations = 1;
  // A point: 2 + 1 + 1 = 4 runs; a Jacobian: a reruns ra and rab (3), b reruns rb and rab (2). The
  // start and its Jacobian, then one trial point and its Jacobian.
  CHECK(ceres_planned_runs(def) == 4 + 5 + (4 + 5));
  def.nlopt.options.max_evaluations = 10;
  def.nlopt.local_uncertainty = false;
  CHECK(nlopt_planned_runs(def) == 40);
  def.nlopt.local_uncertainty = true;
  CHECK(nlopt_planned_runs(def) == 40 + 4 + 5);
}

TEST_CASE("Ceres never overruns its rig-run budget", "[ceres]") {
  // A point costs 2 runs, a Jacobian 4 (both rigs depend on both parameters). Budget 9: the start and
  // its Jacobian (6), one trial point (8); the Jacobian there would take 12, so the start's stands in,
  // and no further trial point fits.
  StudyObjective objective(exact_study(), analytic_rigs, one_thread());
  CeresFitOptions options;
  options.max_iterations = 50;
  options.max_rig_runs = 9;
  options.x0 = Eigen::Vector2d(0.3, 0.8);
  const CeresFitResult r = fit_ceres(objective, options);
  CHECK(r.rig_runs == 8);
  CHECK(objective.rig_runs() == 8);
  CHECK(r.termination.find("budget") != std::string::npos);
  CHECK(r.covariance_note.find("previous iterate") != std::string::npos);
  // The one step it could afford still moved towards the truth.
  CHECK(std::abs(r.x[0] - kTrueE) < std::abs(0.3 - kTrueE));
}

TEST_CASE("Ceres takes no line-search steps, which would each cost a point of rig runs", "[ceres]") {
  // From far off the bounded problem needs rejected and accepted steps; Ceres' projected line search
  // (on by default for bounded problems) would add points between them.
  StudyObjective objective(exact_study(), analytic_rigs, one_thread());
  CeresFitOptions options;
  options.max_iterations = 50;
  options.x0 = Eigen::Vector2d(0.1, 0.1);
  const CeresFitResult r = fit_ceres(objective, options);
  require_near_truth(r.x, 1e-3);
  CHECK(std::regex_search(r.summary, std::regex("Line search steps +0\\n")));
  std::smatch successful, unsuccessful;
  REQUIRE(std::regex_search(r.summary, successful, std::regex("Successful steps +([0-9]+)")));
  REQUIRE(std::regex_search(r.summary, unsuccessful, std::regex("Unsuccessful steps +([0-9]+)")));
  // Every iteration evaluates one candidate; the start and every accepted point one Jacobian batch of
  // three points (the point and two differences); the result's Jacobian and the covariance at most
  // two more batches (their runs are reused). A line search would add points beyond this.
  const std::size_t accepted = std::stoul(successful[1]), rejected = std::stoul(unsuccessful[1]);
  CHECK(accepted > 3);
  CHECK(rejected > 0);
  CHECK(objective.evaluations() <= 3 * (accepted + 1) + (accepted + rejected) + 3 + 3);
}
