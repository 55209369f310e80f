#include "optimizers/direct/nlopt_minimizer.hpp"

#include <nlopt.h>

#include <cmath>
#include <exception>
#include <memory>
#include <stdexcept>
#include <string_view>
#include <type_traits>

namespace demcal::optimizers {

namespace {

bool starts_with(std::string_view s, std::string_view prefix) { return s.substr(0, prefix.size()) == prefix; }

bool usable(nlopt_algorithm a) {
  const std::string_view name = nlopt_algorithm_to_string(a);
  const std::string_view description = nlopt_algorithm_name(a);
  if (description.find("NOT COMPILED") != std::string_view::npos) return false;
  // Augmented-Lagrangian methods only matter with constraints, which the objective does not have.
  if (name.find("AUGLAG") != std::string_view::npos) return false;
  return starts_with(name, "LN_") || starts_with(name, "GN_") || starts_with(name, "G_MLSL");
}

bool needs_local_search(std::string_view name) { return name.find("MLSL") != std::string_view::npos; }

std::string joined_names() {
  std::string out;
  for (const auto& n : nlopt_algorithm_names()) out += (out.empty() ? "" : ", ") + n;
  return out;
}

struct OptDeleter {
  void operator()(nlopt_opt o) const { nlopt_destroy(o); }
};
using OptHandle = std::unique_ptr<std::remove_pointer_t<nlopt_opt>, OptDeleter>;

struct CallbackState {
  objectives::StudyObjective* objective = nullptr;
  const NloptOptions* options = nullptr;
  nlopt_opt opt = nullptr;
  std::size_t rig_runs_at_start = 0;
  std::size_t history_at_start = 0;
  std::size_t evaluations = 0;
  Eigen::VectorXd best_x;
  double best_f = std::numeric_limits<double>::infinity();
  bool rig_budget_hit = false;
  std::exception_ptr error;
};

double objective_in_unit_box(unsigned n, const double* u, double* gradient, void* data) {
  auto& s = *static_cast<CallbackState*>(data);
  (void)gradient;  // only derivative-free algorithms are accepted
  try {
    const auto& space = s.objective->space();
    Eigen::VectorXd unit = Eigen::Map<const Eigen::VectorXd>(u, n);
    // NLopt keeps iterates in the bounds up to rounding; clamping keeps check_inside from rejecting them.
    const Eigen::VectorXd x = space.clamp(space.from_unit(unit));
    const double f = s.objective->evaluate(x).scalar;
    ++s.evaluations;
    if (f < s.best_f || s.best_x.size() == 0) {
      s.best_f = f;
      s.best_x = x;
    }
    if (s.options->max_rig_runs > 0 &&
        s.objective->rig_runs() - s.rig_runs_at_start >= s.options->max_rig_runs) {
      s.rig_budget_hit = true;
      nlopt_force_stop(s.opt);
    }
    return f;
  } catch (...) {
    s.error = std::current_exception();
    nlopt_force_stop(s.opt);
    return std::numeric_limits<double>::max();
  }
}

void check(nlopt_result r, const char* what) {
  if (r < 0)
    throw std::invalid_argument(std::string("NLopt rejected ") + what + ": " + nlopt_result_to_string(r));
}

std::string describe_stop(nlopt_result r, bool rig_budget_hit) {
  if (rig_budget_hit) return "stopped: rig-run budget spent";
  switch (r) {
    case NLOPT_SUCCESS:
      return "converged";
    case NLOPT_STOPVAL_REACHED:
      return "objective reached stopval";
    case NLOPT_FTOL_REACHED:
      return "converged: objective change below ftol";
    case NLOPT_XTOL_REACHED:
      return "converged: step below xtol";
    case NLOPT_MAXEVAL_REACHED:
      return "stopped: evaluation budget spent";
    case NLOPT_MAXTIME_REACHED:
      return "stopped: time budget spent";
    case NLOPT_ROUNDOFF_LIMITED:
      return "stopped: progress limited by roundoff";
    case NLOPT_FORCED_STOP:
      return "stopped on request";
    default:
      return std::string("failed: ") + nlopt_result_to_string(r);
  }
}

}  // namespace

std::vector<std::string> nlopt_algorithm_names() {
  std::vector<std::string> names;
  for (int a = 0; a < NLOPT_NUM_ALGORITHMS; ++a)
    if (usable(static_cast<nlopt_algorithm>(a)))
      names.emplace_back(nlopt_algorithm_to_string(static_cast<nlopt_algorithm>(a)));
  return names;
}

int nlopt_algorithm_by_name(const std::string& name) {
  const int a = nlopt_algorithm_from_string(name.c_str());
  if (a < 0 || a >= NLOPT_NUM_ALGORITHMS)
    throw std::invalid_argument("unknown NLopt algorithm '" + name + "' (valid: " + joined_names() + ")");
  if (!usable(static_cast<nlopt_algorithm>(a)))
    throw std::invalid_argument(
        "NLopt algorithm '" + name +
        "' cannot be used here: it needs gradients, constraints or was not compiled (valid: " +
        joined_names() + ")");
  return a;
}

NloptResult minimize_nlopt(objectives::StudyObjective& objective, const NloptOptions& options) {
  const auto algorithm = static_cast<nlopt_algorithm>(nlopt_algorithm_by_name(options.algorithm));
  const auto& space = objective.space();
  const auto n = static_cast<unsigned>(space.free_size());
  if (n == 0) throw std::invalid_argument("NLopt: the parameter space has no free parameter");
  if (options.max_evaluations <= 0)
    throw std::invalid_argument("NLopt option max_evaluations: expected a positive count, got " +
                                std::to_string(options.max_evaluations));

  const Eigen::VectorXd x0 = options.x0 ? *options.x0 : space.centre();
  space.check_inside(x0);
  Eigen::VectorXd u = space.to_unit(x0);

  OptHandle opt(nlopt_create(algorithm, n));
  if (!opt) throw std::runtime_error("NLopt could not create algorithm " + options.algorithm);
  OptHandle local;
  if (needs_local_search(options.algorithm)) {
    const auto local_algorithm =
        static_cast<nlopt_algorithm>(nlopt_algorithm_by_name(options.local_algorithm));
    local.reset(nlopt_create(local_algorithm, n));
    check(nlopt_set_xtol_abs1(local.get(), options.xtol_abs), "local xtol_abs");
    check(nlopt_set_xtol_rel(local.get(), options.xtol_rel), "local xtol_rel");
    check(nlopt_set_ftol_abs(local.get(), options.ftol_abs), "local ftol_abs");
    check(nlopt_set_ftol_rel(local.get(), options.ftol_rel), "local ftol_rel");
    check(nlopt_set_local_optimizer(opt.get(), local.get()), "local_algorithm");
  }

  const std::vector<double> lower(n, 0.0), upper(n, 1.0);
  check(nlopt_set_lower_bounds(opt.get(), lower.data()), "lower bounds");
  check(nlopt_set_upper_bounds(opt.get(), upper.data()), "upper bounds");
  check(nlopt_set_maxeval(opt.get(), options.max_evaluations), "max_evaluations");
  check(nlopt_set_xtol_rel(opt.get(), options.xtol_rel), "xtol_rel");
  check(nlopt_set_xtol_abs1(opt.get(), options.xtol_abs), "xtol_abs");
  check(nlopt_set_ftol_rel(opt.get(), options.ftol_rel), "ftol_rel");
  check(nlopt_set_ftol_abs(opt.get(), options.ftol_abs), "ftol_abs");
  check(nlopt_set_stopval(opt.get(), options.stopval), "stopval");
  if (options.initial_step > 0.0)
    check(nlopt_set_initial_step1(opt.get(), options.initial_step), "initial_step");
  if (options.population > 0)
    check(nlopt_set_population(opt.get(), static_cast<unsigned>(options.population)), "population");
  // NLopt's generator is global; seeding it here makes a stochastic run repeatable.
  nlopt_srand(static_cast<unsigned long>(options.random_seed));

  CallbackState state;
  state.objective = &objective;
  state.options = &options;
  state.opt = opt.get();
  state.rig_runs_at_start = objective.rig_runs();
  state.history_at_start = objective.history().size();
  check(nlopt_set_min_objective(opt.get(), objective_in_unit_box, &state), "objective");

  double f = 0.0;
  const nlopt_result r = nlopt_optimize(opt.get(), u.data(), &f);
  if (state.error) std::rethrow_exception(state.error);

  NloptResult result;
  result.algorithm = options.algorithm;
  result.evaluations = state.evaluations;
  result.rig_runs = objective.rig_runs() - state.rig_runs_at_start;
  if (state.best_x.size() > 0) {
    result.x = state.best_x;
    result.f = state.best_f;
  } else {
    result.x = x0;
  }
  result.parameters = space.named(result.x);
  const auto& history = objective.history();
  for (std::size_t i = state.history_at_start; i < history.size(); ++i) {
    auto entry = history[i];
    entry.rig_runs -= state.rig_runs_at_start;
    result.history.push_back(std::move(entry));
  }
  result.result_code = state.rig_budget_hit ? "MAXRUNS_REACHED" : nlopt_result_to_string(r);
  result.stop_reason = describe_stop(r, state.rig_budget_hit);
  result.success = r > 0 || state.rig_budget_hit;
  return result;
}

}  // namespace demcal::optimizers
