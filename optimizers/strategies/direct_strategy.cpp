#include "optimizers/strategies/direct_strategy.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "optimizers/direct/ceres_fit.hpp"
#include "optimizers/direct/finite_difference_residuals.hpp"
#include "optimizers/direct/nlopt_minimizer.hpp"
#include "optimizers/strategies/identifiability.hpp"
#include "optimizers/strategies/physics_start.hpp"
#include "optimizers/strategies/strategy_common.hpp"

namespace demcal::optimizers {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kRankTolerance = 1e-6;

std::size_t runs_per_point(const objectives::Study& study) {
  std::size_t n = 0;
  for (const auto& r : study.rigs) n += static_cast<std::size_t>(r.replicates);
  return n;
}

// New runs of a point that moves free parameter i alone: only the rigs that depend on it rerun, the
// others' runs are the same requests as at the base point and come from the store.
std::size_t runs_moving(const objectives::Study& study, std::size_t i) {
  const std::string& key = study.space.free_parameter(i).key;
  std::size_t n = 0;
  for (const auto& r : study.rigs) {
    const auto& keys = r.parameter_keys;
    if (keys.empty() || std::find(keys.begin(), keys.end(), key) != keys.end())
      n += static_cast<std::size_t>(r.replicates);
  }
  return n;
}

// New runs of a finite-difference Jacobian at a point whose own runs are made (one or two points per
// parameter).
std::size_t runs_per_jacobian(const objectives::Study& study, bool central) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < study.space.free_size(); ++i) n += (central ? 2 : 1) * runs_moving(study, i);
  return n;
}

void record_start(const objectives::Study& study, const StartKind kind, const StartPoint& start,
                  StrategyResult& result) {
  nlohmann::json values = nlohmann::json::object();
  for (std::size_t i = 0; i < study.space.free_size(); ++i)
    values[study.space.free_parameter(i).name] = {{"value", start.x[static_cast<Eigen::Index>(i)]},
                                                  {"source", start.sources[i]}};
  result.details["start"] = {{"kind", to_string(kind)}, {"parameters", values}};
  nlohmann::json replicates = nlohmann::json::object();
  for (const auto& r : study.rigs) replicates[r.id] = r.replicates;
  result.details["replicates"] = replicates;
}

bool all_standardised(const objectives::Study& study) {
  for (const auto& m : study.measurements)
    if (m.kind != objectives::ErrorKind::standardised) return false;
  return true;
}

std::vector<ConvergencePoint> history_of(const objectives::StudyObjective& objective) {
  std::vector<ConvergencePoint> h;
  for (const auto& e : objective.history()) h.push_back({e.rig_runs, e.scalar});
  return h;
}

// Standard deviations from a unit-box Jacobian: (J'J)^+ scaled to the residual noise, NaN for the
// parameters that move along an unseen direction (there the pseudo-inverse would claim certainty).
std::string jacobian_uncertainty(const objectives::Study& study, const Eigen::MatrixXd& J_unit,
                                 const Eigen::VectorXd& r, const Identifiability& id,
                                 std::map<std::string, double>& uncertainty) {
  const auto& space = study.space;
  const auto n = J_unit.cols(), m = J_unit.rows();
  std::string note;
  double scale = 1.0;
  if (!all_standardised(study)) {
    if (m <= n) {
      for (std::size_t i = 0; i < space.free_size(); ++i) uncertainty[space.free_parameter(i).name] = kNaN;
      return "no uncertainty: " + std::to_string(m) + " residuals for " + std::to_string(n) +
             " parameters leave no degrees of freedom to estimate the noise; standardise the measurements by "
             "their bench spreads to get one.";
    }
    scale = r.squaredNorm() / static_cast<double>(m - n);
    note = "scaled by the residual variance SSR/(m - n). ";
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(J_unit, Eigen::ComputeFullV);
  const Eigen::VectorXd& s = svd.singularValues();
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(n, n);
  for (Eigen::Index k = 0; k < s.size(); ++k)
    if (s[k] > kRankTolerance * s[0])
      c += svd.matrixV().col(k) * svd.matrixV().col(k).transpose() / (s[k] * s[k]);
  c *= scale;
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto& p = space.free_parameter(static_cast<std::size_t>(i));
    const bool unseen =
        std::find(id.unidentified.begin(), id.unidentified.end(), p.name) != id.unidentified.end();
    uncertainty[p.name] = unseen ? kNaN : std::sqrt(c(i, i)) * (p.upper - p.lower);
  }
  if (!id.unidentified.empty())
    note += "No standard deviation for the parameters the measurements cannot fix. ";
  return note + "Linearised at the optimum from a finite-difference Jacobian.";
}

void attach_progress(const StrategyContext& ctx, const objectives::StudyObjective& objective,
                     std::size_t planned) {
  if (!ctx.progress) return;
  ctx.progress->set_planned(planned, false);
  ctx.progress->set_best_error_source([&objective] { return best_error(objective); });
}

void detach_progress(const StrategyContext& ctx) {
  if (ctx.progress) ctx.progress->set_best_error_source({});
}

}  // namespace

objectives::Study with_direct_replicates(const StudyDefinition& def, objectives::Study study) {
  for (auto& rig : study.rigs)
    if (auto it = def.direct.replicates.find(rig.id); it != def.direct.replicates.end())
      rig.replicates = it->second;
  return study;
}

std::size_t nlopt_planned_runs(const StudyDefinition& def) {
  const auto& o = def.nlopt.options;
  const objectives::Study study = with_direct_replicates(def, def.study);
  const std::size_t per_point = runs_per_point(study);
  const std::size_t extra = def.nlopt.local_uncertainty ? per_point + runs_per_jacobian(study, false) : 0;
  std::size_t bound = static_cast<std::size_t>(o.max_evaluations) * per_point;
  // The rig-run budget is checked after each point, so it may be overrun by one point.
  if (o.max_rig_runs > 0) bound = std::min(bound, o.max_rig_runs + per_point);
  return bound + extra;
}

std::size_t ceres_planned_runs(const StudyDefinition& def) {
  const auto& o = def.ceres.options;
  const objectives::Study study = with_direct_replicates(def, def.study);
  const std::size_t per_point = runs_per_point(study);
  const std::size_t per_jacobian =
      runs_per_jacobian(study, o.differences.scheme == DifferenceScheme::central);
  // The start and its Jacobian, then a trial point and a Jacobian per iteration.
  std::size_t bound =
      per_point + per_jacobian + static_cast<std::size_t>(o.max_iterations) * (per_jacobian + per_point);
  if (o.max_rig_runs > 0) bound = std::min(bound, o.max_rig_runs);  // fit_ceres never overruns it
  return bound;
}

StrategyResult run_nlopt_strategy(const StrategyContext& ctx, const std::string& algorithm) {
  const auto started = std::chrono::steady_clock::now();
  const objectives::Study study = with_direct_replicates(ctx.definition, ctx.study);
  const StartKind start_kind = ctx.definition.nlopt.start.value_or(ctx.definition.direct.start);
  const StartPoint start = direct_start(ctx.definition, study, start_kind, ctx.definition.nlopt.start_values);
  objectives::StudyObjective objective(study, ctx.ledger.run_function(),
                                       ctx.ledger.objective_options(ctx.threads));
  attach_progress(ctx, objective, nlopt_planned_runs(ctx.definition));
  if (ctx.progress) ctx.progress->set_stage("minimising");

  NloptOptions options = ctx.definition.nlopt.options;
  options.algorithm = algorithm;
  options.x0 = start.x;
  const NloptResult r = minimize_nlopt(objective, options);

  StrategyResult result;
  result.strategy = "nlopt:" + algorithm;
  result.parameters = r.parameters;
  result.stop_reason = r.stop_reason;
  result.details = {
      {"result_code", r.result_code}, {"objective_evaluations", r.evaluations}, {"success", r.success}};
  record_start(study, start_kind, start, result);
  const auto& space = study.space;

  if (ctx.definition.nlopt.local_uncertainty) {
    if (ctx.progress) ctx.progress->set_stage("Jacobian at the optimum");
    FiniteDifferenceOptions differences;
    differences.step_fraction_of_range = ctx.definition.nlopt.fd_step;
    FiniteDifferenceResiduals fd(objective, differences);
    Eigen::VectorXd residuals;
    Eigen::MatrixXd J_unit;
    fd.residuals_and_jacobian(space.to_unit(r.x), residuals, J_unit);
    result.identifiability = assess_identifiability(J_unit, space, kRankTolerance);
    result.uncertainty_note =
        jacobian_uncertainty(study, J_unit, residuals, result.identifiability, result.uncertainty);
  } else {
    for (std::size_t i = 0; i < space.free_size(); ++i)
      result.uncertainty[space.free_parameter(i).name] = kNaN;
    result.uncertainty_note = "not estimated (nlopt.local_uncertainty = false)";
    result.identifiability.statement =
        "Identifiability was not assessed (nlopt.local_uncertainty = false: no Jacobian at the optimum).";
  }
  result.history = history_of(objective);
  detach_progress(ctx);
  record_evaluation(study, objective.evaluate(r.x), result);  // stored: costs no run
  record_cost(ctx.ledger, result);
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return result;
}

StrategyResult run_ceres_strategy(const StrategyContext& ctx) {
  const auto started = std::chrono::steady_clock::now();
  const objectives::Study study = with_direct_replicates(ctx.definition, ctx.study);
  const StartKind start_kind = ctx.definition.ceres.start.value_or(ctx.definition.direct.start);
  const StartPoint start = direct_start(ctx.definition, study, start_kind, ctx.definition.ceres.start_values);
  objectives::StudyObjective objective(study, ctx.ledger.run_function(),
                                       ctx.ledger.objective_options(ctx.threads));
  attach_progress(ctx, objective, ceres_planned_runs(ctx.definition));
  if (ctx.progress) ctx.progress->set_stage("least squares");

  CeresFitOptions options = ctx.definition.ceres.options;
  options.rank_tolerance = kRankTolerance;
  options.x0 = start.x;
  const CeresFitResult r = fit_ceres(objective, options);
  const auto& space = study.space;

  StrategyResult result;
  result.strategy = "ceres";
  result.parameters = r.parameters;
  result.stop_reason = r.termination;
  const Eigen::VectorXd range = space.upper() - space.lower();
  const Eigen::MatrixXd J_unit = r.jacobian * range.asDiagonal();
  result.identifiability = assess_identifiability(J_unit, space, kRankTolerance);
  for (std::size_t i = 0; i < space.free_size(); ++i) {
    const auto& name = space.free_parameter(i).name;
    const auto& unseen = result.identifiability.unidentified;
    const bool fixed_by_data = std::find(unseen.begin(), unseen.end(), name) == unseen.end();
    result.uncertainty[name] =
        r.covariance_available && fixed_by_data ? r.std[static_cast<Eigen::Index>(i)] : kNaN;
  }
  result.uncertainty_note =
      r.covariance_available ? "Ceres covariance at the optimum. " + r.covariance_note : r.covariance_note;
  if (!result.identifiability.unidentified.empty())
    result.uncertainty_note += " No standard deviation for the parameters the measurements cannot fix.";
  nlohmann::json iterations = nlohmann::json::array();
  for (const auto& it : r.iterations) iterations.push_back({{"rig_runs", it.rig_runs}, {"error", it.scalar}});
  result.details = {{"converged", r.converged},
                    {"objective_evaluations", r.evaluations},
                    {"iterations", iterations},
                    {"summary", r.termination}};
  record_start(study, start_kind, start, result);
  result.history = history_of(objective);
  detach_progress(ctx);
  record_evaluation(study, objective.evaluate(r.x), result);  // stored: costs no run
  record_cost(ctx.ledger, result);
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return result;
}

}  // namespace demcal::optimizers
