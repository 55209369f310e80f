#include "optimizers/direct/ceres_fit.hpp"

#include <ceres/ceres.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "optimizers/direct/jacobian_rank.hpp"

namespace demcal::optimizers {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Records one entry per Ceres iteration and stops the fit once the rig-run budget is spent.
class IterationRecorder : public ceres::IterationCallback {
 public:
  IterationRecorder(const objectives::StudyObjective& objective, const FiniteDifferenceResiduals& cost,
                    const double* unit, std::size_t runs_at_start, std::size_t max_rig_runs)
      : objective_(objective),
        cost_(cost),
        unit_(unit),
        runs_at_start_(runs_at_start),
        max_rig_runs_(max_rig_runs) {}

  ceres::CallbackReturnType operator()(const ceres::IterationSummary& summary) override {
    if (cost_.error()) return ceres::SOLVER_ABORT;
    const auto& space = objective_.space();
    const auto n = static_cast<Eigen::Index>(space.free_size());
    const Eigen::VectorXd u = Eigen::Map<const Eigen::VectorXd>(unit_, n);
    const std::size_t spent = objective_.rig_runs() - runs_at_start_;
    const Eigen::VectorXd x = space.clamp(space.from_unit(u));
    iterations.push_back({spent, 2.0 * summary.cost, x});
    // The next iteration's trial point is new and runs every rig: stop before it would overrun.
    const std::size_t next_point = objective_.runs_for(x).size();
    if (max_rig_runs_ > 0 && spent + next_point > max_rig_runs_) {
      budget_hit = true;
      return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
    }
    return ceres::SOLVER_CONTINUE;
  }

  std::vector<objectives::HistoryEntry> iterations;
  bool budget_hit = false;

 private:
  const objectives::StudyObjective& objective_;
  const FiniteDifferenceResiduals& cost_;
  const double* unit_;
  std::size_t runs_at_start_;
  std::size_t max_rig_runs_;
};

bool all_standardised(const objectives::Study& study) {
  for (const auto& m : study.measurements)
    if (m.kind != objectives::ErrorKind::standardised) return false;
  return true;
}

Eigen::MatrixXd correlation_of(const Eigen::MatrixXd& c) {
  Eigen::MatrixXd r(c.rows(), c.cols());
  for (Eigen::Index i = 0; i < c.rows(); ++i)
    for (Eigen::Index j = 0; j < c.cols(); ++j) {
      const double d = std::sqrt(c(i, i) * c(j, j));
      r(i, j) = d > 0.0 ? c(i, j) / d : kNaN;
    }
  return r;
}

}  // namespace

TrustRegion parse_trust_region(const std::string& text) {
  if (text == "lm" || text == "levenberg_marquardt" || text == "LM") return TrustRegion::levenberg_marquardt;
  if (text == "dogleg") return TrustRegion::dogleg;
  throw std::invalid_argument("unknown trust region '" + text +
                              "' (expected levenberg_marquardt (lm) or dogleg)");
}

CeresFitResult fit_ceres(objectives::StudyObjective& objective, const CeresFitOptions& options) {
  const auto& space = objective.space();
  const auto n = static_cast<Eigen::Index>(space.free_size());
  const auto m = static_cast<Eigen::Index>(objective.residual_count());
  if (n == 0) throw std::invalid_argument("Ceres fit: the parameter space has no free parameter");
  if (options.max_iterations <= 0)
    throw std::invalid_argument("Ceres fit option max_iterations: expected a positive count, got " +
                                std::to_string(options.max_iterations));
  if (!(options.rank_tolerance > 0.0 && options.rank_tolerance < 1.0))
    throw std::invalid_argument("Ceres fit option rank_tolerance: expected a value in (0, 1)");

  const Eigen::VectorXd x0 = options.x0 ? *options.x0 : space.centre();
  space.check_inside(x0);
  Eigen::VectorXd u = space.to_unit(x0);

  const std::size_t runs_at_start = objective.rig_runs();
  const std::size_t history_at_start = objective.history().size();
  const std::size_t evaluations_at_start = objective.evaluations();

  FiniteDifferenceResiduals cost(objective, options.differences);
  if (options.max_rig_runs > 0) cost.set_run_limit(runs_at_start + options.max_rig_runs);
  ceres::Problem::Options problem_options;
  problem_options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  problem.AddResidualBlock(&cost, nullptr, u.data());
  for (int i = 0; i < static_cast<int>(n); ++i) {
    problem.SetParameterLowerBound(u.data(), i, 0.0);
    problem.SetParameterUpperBound(u.data(), i, 1.0);
  }

  ceres::Solver::Options solver_options;
  solver_options.minimizer_type = ceres::TRUST_REGION;
  solver_options.trust_region_strategy_type =
      options.trust_region == TrustRegion::dogleg ? ceres::DOGLEG : ceres::LEVENBERG_MARQUARDT;
  solver_options.linear_solver_type = ceres::DENSE_QR;
  solver_options.max_num_iterations = options.max_iterations;
  solver_options.function_tolerance = options.function_tolerance;
  solver_options.gradient_tolerance = options.gradient_tolerance;
  solver_options.parameter_tolerance = options.parameter_tolerance;
  solver_options.num_threads = 1;  // the parallelism is inside each Jacobian batch
  solver_options.logging_type = options.progress_to_stdout ? ceres::PER_MINIMIZER_ITERATION : ceres::SILENT;
  solver_options.minimizer_progress_to_stdout = options.progress_to_stdout;
  solver_options.update_state_every_iteration = true;  // lets the recorder read the current point
  // With bounds, Ceres runs a projected Armijo line search along every step before it evaluates the
  // candidate, and its cubic interpolation asks for gradients: each backtracking point would cost a
  // point of rig runs and a Jacobian. The trust region alone controls the step here.
  solver_options.max_num_line_search_step_size_iterations = 0;
  IterationRecorder recorder(objective, cost, u.data(), runs_at_start, options.max_rig_runs);
  solver_options.callbacks.push_back(&recorder);

  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &problem, &summary);
  if (cost.error()) std::rethrow_exception(cost.error());

  CeresFitResult result;
  result.x = space.clamp(space.from_unit(u));
  result.parameters = space.named(result.x);
  result.converged = summary.termination_type == ceres::CONVERGENCE;
  result.termination = summary.BriefReport();
  result.summary = summary.FullReport();
  if (recorder.budget_hit)
    result.termination += " Stopped: the rig-run budget would not cover another trial point.";
  result.iterations = std::move(recorder.iterations);

  Eigen::VectorXd r;
  Eigen::MatrixXd J_unit;
  cost.residuals_and_jacobian(u, r, J_unit);
  result.residuals = r;
  result.sum_of_squares = r.squaredNorm();
  result.cost = 0.5 * result.sum_of_squares;

  const Eigen::VectorXd range = space.upper() - space.lower();
  result.jacobian = J_unit * range.cwiseInverse().asDiagonal();
  const JacobianRank rank = analyse_jacobian(J_unit, options.rank_tolerance);
  result.singular_values = rank.singular_values;
  result.rank = rank.rank;
  result.identifiable = rank.full_rank();
  result.null_directions.resize(n, rank.null_directions.cols());
  for (Eigen::Index k = 0; k < rank.null_directions.cols(); ++k) {
    const Eigen::VectorXd v = range.asDiagonal() * rank.null_directions.col(k);
    result.null_directions.col(k) = v / v.norm();
  }

  ceres::Covariance::Options covariance_options;
  covariance_options.algorithm_type = ceres::DENSE_SVD;
  covariance_options.min_reciprocal_condition_number = options.rank_tolerance * options.rank_tolerance;
  covariance_options.null_space_rank = result.identifiable ? 0 : -1;  // -1: pseudo-inverse
  covariance_options.num_threads = 1;
  ceres::Covariance covariance(covariance_options);
  const std::vector<std::pair<const double*, const double*>> blocks{{u.data(), u.data()}};
  Eigen::MatrixXd c_unit = Eigen::MatrixXd::Constant(n, n, kNaN);
  bool computed = covariance.Compute(blocks, &problem);
  if (cost.error()) std::rethrow_exception(cost.error());
  if (computed) computed = covariance.GetCovarianceBlock(u.data(), u.data(), c_unit.data());  // symmetric

  result.scaled_by_residual_variance =
      options.scale_by_residual_variance.value_or(!all_standardised(objective.study()));
  result.residual_variance = m > n ? result.sum_of_squares / static_cast<double>(m - n) : kNaN;
  std::string note;
  if (!computed) {
    note = "Ceres could not compute the covariance.";
  } else if (result.scaled_by_residual_variance && !(m > n)) {
    note = "no residual degrees of freedom (" + std::to_string(m) + " residuals, " + std::to_string(n) +
           " parameters) to estimate the residual variance; standardise the measurements by their spreads to "
           "get an uncertainty.";
    computed = false;
  }
  if (computed) {
    if (result.scaled_by_residual_variance) c_unit *= result.residual_variance;
    result.covariance = range.asDiagonal() * c_unit * range.asDiagonal();
    result.covariance_available = true;
  } else {
    result.covariance = Eigen::MatrixXd::Constant(n, n, kNaN);
  }
  result.std = result.covariance.diagonal().cwiseSqrt();
  result.correlation = correlation_of(result.covariance);

  if (!result.identifiable) {
    note += std::string(note.empty() ? "" : " ") + "Not identifiable: the Jacobian has rank " +
            std::to_string(result.rank) + " of " + std::to_string(n) +
            "; the covariance is the pseudo-inverse and null_directions lists the unseen directions.";
  }
  for (Eigen::Index i = 0; i < n; ++i)
    if (u[i] <= 0.0 || u[i] >= 1.0)
      note += std::string(note.empty() ? "" : " ") + "Parameter '" +
              space.free_parameter(static_cast<std::size_t>(i)).name +
              "' is at a bound, where the covariance understates its uncertainty.";
  if (cost.last_jacobian_stale())
    note += std::string(note.empty() ? "" : " ") +
            "The Jacobian is the previous iterate's: the rig-run budget did not cover one at the last point.";
  result.covariance_note = note;

  result.evaluations = objective.evaluations() - evaluations_at_start;
  result.rig_runs = objective.rig_runs() - runs_at_start;
  const auto& history = objective.history();
  for (std::size_t i = history_at_start; i < history.size(); ++i) {
    auto entry = history[i];
    entry.rig_runs -= runs_at_start;
    result.history.push_back(std::move(entry));
  }
  return result;
}

}  // namespace demcal::optimizers
