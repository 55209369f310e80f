#include "optimizers/strategies/paper_strategy.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "optimizers/doe/designs.hpp"
#include "optimizers/strategies/design_runner.hpp"
#include "optimizers/strategies/identifiability.hpp"
#include "optimizers/strategies/strategy_common.hpp"

namespace demcal::optimizers {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<double> sweep_values(const SweepSettings& s) {
  const int n = static_cast<int>(std::floor((s.to - s.from) / s.step + 1e-9)) + 1;
  std::vector<double> xs;
  xs.reserve(static_cast<size_t>(std::max(n, 0)));
  for (int i = 0; i < n; ++i) xs.push_back(std::min(s.to, s.from + i * s.step));
  return xs;
}

int design_run_count(int factors, int centre_points) { return (1 << factors) + 2 * factors + centre_points; }

void progress_stage(const StrategyContext& ctx, const std::string& stage) {
  if (ctx.progress) ctx.progress->set_stage(stage);
}

// Values of the sweep's other parameters: earlier sweeps calibrated, later ones at the study's 0.
objectives::ParameterMap sweep_held_values(const std::vector<SweepSettings>& sweeps, std::size_t k,
                                           const objectives::ParameterMap& calibrated) {
  objectives::ParameterMap held;
  for (std::size_t j = 0; j < sweeps.size(); ++j) {
    const std::string& q = sweeps[j].parameter;
    if (q == sweeps[k].parameter) continue;
    const auto it = calibrated.find(q);
    held[q] = it != calibrated.end() ? it->second : sweeps[k].uncalibrated_value;
  }
  for (const auto& [name, value] : sweeps[k].hold) held[name] = value;
  return held;
}

SweepOutcome run_sweep(const StrategyContext& ctx, std::size_t k, const objectives::ParameterMap& calibrated,
                       std::vector<std::string>& warnings) {
  const auto& s = ctx.definition.paper.sweeps[k];
  progress_stage(ctx, "sweep of " + s.parameter + " on " + s.rig);
  SweepOutcome out;
  out.settings = s;
  out.held = sweep_held_values(ctx.definition.paper.sweeps, k, calibrated);
  std::vector<DesignPoint> points;
  const std::vector<double> xs = sweep_values(s);
  for (double x : xs) {
    DesignPoint p{out.held, s.replicates};
    p.values[s.parameter] = x;
    points.push_back(std::move(p));
  }
  const auto stats = run_design(ctx, s.rig, points, s.observable);
  std::vector<double> fit_x, fit_y;
  for (std::size_t i = 0; i < xs.size(); ++i) {
    out.points.push_back({xs[i], stats[i].mean, stats[i].std, stats[i].n, stats[i].invalid});
    if (std::isfinite(stats[i].mean)) {
      fit_x.push_back(xs[i]);
      fit_y.push_back(stats[i].mean);
    }
  }
  if (static_cast<int>(fit_x.size()) <= s.degree)
    throw std::runtime_error("sweep of '" + s.parameter + "' on rig '" + s.rig + "': only " +
                             std::to_string(fit_x.size()) + " of " + std::to_string(xs.size()) +
                             " points gave a '" + s.observable + "', too few for a degree-" +
                             std::to_string(s.degree) + " fit");
  out.fit = fit_polynomial(Eigen::Map<Eigen::VectorXd>(fit_x.data(), static_cast<Eigen::Index>(fit_x.size())),
                           Eigen::Map<Eigen::VectorXd>(fit_y.data(), static_cast<Eigen::Index>(fit_y.size())),
                           s.degree);
  const auto& m = find_measurement(ctx.study, s.rig, s.observable);
  out.measured = m.value;
  out.inversion = invert_polynomial(out.fit, m.value);
  const std::string what = "sweep of " + s.parameter + ": ";
  switch (out.inversion.status) {
    case InversionStatus::unique_root:
      out.calibrated = out.inversion.roots.front();
      break;
    case InversionStatus::several_roots: {
      // The root nearest the middle of the sweep is the one the sweep brackets best.
      const double middle = 0.5 * (s.from + s.to);
      out.calibrated = out.inversion.roots.front();
      for (double r : out.inversion.roots)
        if (std::abs(r - middle) < std::abs(out.calibrated - middle)) out.calibrated = r;
      warnings.push_back(what + out.inversion.message + "; took the root nearest the middle of the sweep");
      break;
    }
    case InversionStatus::no_root_in_range:
      out.calibrated = out.inversion.nearest_end;
      warnings.push_back(what + out.inversion.message +
                         "; took the end of the range nearest the measurement");
      break;
  }
  if (out.fit.r2 < 0.9)
    warnings.push_back(what + "the fit explains only R^2 = " + std::to_string(out.fit.r2) + " of the sweep");
  const double slope = std::abs(out.fit.derivative(out.calibrated));
  out.uncertainty = m.spread > 0.0 && slope > 0.0 ? m.spread / slope : kNaN;
  return out;
}

// Shrinks a factor's coded step so that the axial points stay inside the parameter's bounds.
void fit_design_into_bounds(const objectives::ParameterSpace& space, const std::vector<std::string>& names,
                            double alpha, std::vector<CodedFactor>& coding,
                            std::vector<std::string>& warnings) {
  for (std::size_t j = 0; j < coding.size(); ++j) {
    const auto& p = space.parameter(names[j]);
    auto& f = coding[j];
    if (!(f.step > 0.0))
      throw std::runtime_error("paper strategy: the steepest-ascent path does not move '" + names[j] +
                               "', so the design has no range for it");
    const double room = std::min(f.centre - p.lower, p.upper - f.centre);
    if (!(room > 0.0))
      throw std::runtime_error("paper strategy: the best steepest-ascent step puts '" + names[j] +
                               "' on its bound; widen the bounds or move the path");
    if (alpha * f.step > room) {
      warnings.push_back("design: the axial points of '" + names[j] +
                         "' would leave its bounds; coded step cut from " + std::to_string(f.step) + " to " +
                         std::to_string(room / alpha));
      f.step = room / alpha;
    }
  }
}

}  // namespace

std::size_t paper_planned_runs(const StudyDefinition& def) {
  std::size_t n = 0;
  for (const auto& s : def.paper.sweeps) n += sweep_values(s).size() * static_cast<std::size_t>(s.replicates);
  const auto& sa = def.paper.steepest_ascent;
  n += static_cast<std::size_t>(sa.steps) * static_cast<std::size_t>(sa.replicates);
  const int k = static_cast<int>(sa.parameters.size());
  if (k > 0)
    n += static_cast<std::size_t>(design_run_count(k, def.paper.ccd.centre_points)) *
         static_cast<std::size_t>(def.paper.ccd.replicates);
  if (def.paper.verify)
    for (const auto& r : def.study.rigs) n += static_cast<std::size_t>(r.replicates);
  return n;
}

StrategyResult run_paper_strategy(const StrategyContext& ctx) {
  const auto started = std::chrono::steady_clock::now();
  const auto& def = ctx.definition;
  const auto& space = ctx.study.space;
  const auto& sa_settings = def.paper.steepest_ascent;
  if (sa_settings.rig.empty() || sa_settings.parameters.empty())
    throw std::invalid_argument(
        def.file.string() +
        ": the paper strategy needs [paper.steepest_ascent] with a rig and parameters (the "
        "default needs a rig 'repose' and the three contact.stem-stem parameters)");
  if (ctx.progress) ctx.progress->set_planned(paper_planned_runs(def), true);

  StrategyResult result;
  result.strategy = "paper";
  PaperDetails details;

  // Parameters that no stage calibrates stay at their fixed value or the centre of their bounds.
  objectives::ParameterMap values = space.named(space.centre());
  objectives::ParameterMap calibrated;
  for (std::size_t k = 0; k < def.paper.sweeps.size(); ++k) {
    SweepOutcome sweep = run_sweep(ctx, k, calibrated, result.warnings);
    calibrated[sweep.settings.parameter] = sweep.calibrated;
    result.uncertainty[sweep.settings.parameter] = sweep.uncertainty;
    details.sweeps.push_back(std::move(sweep));
  }
  for (const auto& [name, v] : calibrated) values[name] = v;

  // ---- stem-stem stage: steepest ascent --------------------------------------------------------
  const auto k = static_cast<Eigen::Index>(sa_settings.parameters.size());
  details.factor_parameters = sa_settings.parameters;
  for (Eigen::Index j = 0; j < k; ++j)
    details.factor_letters.push_back(std::string(1, static_cast<char>('A' + j)));
  details.rig = sa_settings.rig;
  details.observable = sa_settings.observable;
  const auto& target_measurement = find_measurement(ctx.study, sa_settings.rig, sa_settings.observable);
  details.target = target_measurement.value;
  details.held = values;
  for (const auto& name : sa_settings.parameters) details.held.erase(name);

  progress_stage(ctx, "steepest ascent on " + sa_settings.rig);
  std::vector<DesignPoint> path_points;
  std::vector<Eigen::VectorXd> path;
  for (int i = 0; i < sa_settings.steps; ++i) {
    Eigen::VectorXd x(k);
    DesignPoint p{details.held, sa_settings.replicates};
    for (Eigen::Index j = 0; j < k; ++j) {
      x[j] =
          sa_settings.start[static_cast<std::size_t>(j)] + i * sa_settings.step[static_cast<std::size_t>(j)];
      p.values[sa_settings.parameters[static_cast<std::size_t>(j)]] = x[j];
    }
    path.push_back(x);
    path_points.push_back(std::move(p));
  }
  const auto path_stats = run_design(ctx, sa_settings.rig, path_points, sa_settings.observable);
  std::vector<double> responses;
  responses.reserve(path_stats.size());
  for (const auto& s : path_stats)
    responses.push_back(std::isfinite(s.mean) ? s.mean : std::numeric_limits<double>::max());
  // An unmeasurable step takes part as infinitely far from the target and is recorded as NaN.
  details.steepest_ascent = choose_steepest_ascent_step(path, responses, details.target);
  for (std::size_t i = 0; i < path_stats.size(); ++i)
    if (!std::isfinite(path_stats[i].mean)) {
      details.steepest_ascent.path[i].response = kNaN;
      details.steepest_ascent.path[i].relative_error = kNaN;
      result.warnings.push_back("steepest ascent: step " + std::to_string(i + 1) + " gave no measurable " +
                                sa_settings.observable);
    }
  if (details.steepest_ascent.best_at_path_end)
    result.warnings.push_back(
        "steepest ascent: the best step is at an end of the path, so the response may improve "
        "beyond it; the design is centred on it all the same");

  // ---- central composite design and response surface -------------------------------------------
  const auto& ccd = def.paper.ccd;
  details.alpha = ccd.alpha ? *ccd.alpha : rotatable_alpha(static_cast<int>(k));
  details.coding = details.steepest_ascent.coded_factors(details.factor_letters, details.alpha);
  fit_design_into_bounds(space, sa_settings.parameters, details.alpha, details.coding, result.warnings);
  const Eigen::MatrixXd coded = central_composite(static_cast<int>(k), details.alpha, ccd.centre_points);
  const Eigen::MatrixXd natural = to_natural(coded, details.coding);

  progress_stage(ctx, "central composite design on " + sa_settings.rig);
  std::vector<DesignPoint> design_points;
  for (Eigen::Index r = 0; r < coded.rows(); ++r) {
    DesignPoint p{details.held, ccd.replicates};
    for (Eigen::Index j = 0; j < k; ++j)
      p.values[sa_settings.parameters[static_cast<std::size_t>(j)]] = natural(r, j);
    design_points.push_back(std::move(p));
  }
  const auto design_stats = run_design(ctx, sa_settings.rig, design_points, sa_settings.observable);
  Eigen::VectorXd y(coded.rows());
  for (Eigen::Index r = 0; r < coded.rows(); ++r) {
    const auto& s = design_stats[static_cast<std::size_t>(r)];
    if (!std::isfinite(s.mean))
      throw std::runtime_error("central composite design: run " + std::to_string(r + 1) + " on rig '" +
                               sa_settings.rig + "' gave no measurable " + sa_settings.observable);
    y[r] = s.mean;
    details.design.push_back({coded.row(r).transpose(), natural.row(r).transpose(), s.mean, s.std, s.n});
  }
  details.rsm = fit_response_surface(coded, y, details.factor_letters, ccd.model, sa_settings.observable);

  // ---- solution set (eq. 17) inside the design's range and the bounds ---------------------------
  details.coded_lower.resize(k);
  details.coded_upper.resize(k);
  for (Eigen::Index j = 0; j < k; ++j) {
    const auto& p = space.parameter(sa_settings.parameters[static_cast<std::size_t>(j)]);
    const auto& f = details.coding[static_cast<std::size_t>(j)];
    details.coded_lower[j] = std::max(-details.alpha, f.to_coded(p.lower));
    details.coded_upper[j] = std::min(details.alpha, f.to_coded(p.upper));
  }
  TargetSetOptions target_options;
  target_options.grid_points = ccd.grid_points;
  target_options.centre = Eigen::VectorXd::Zero(k);
  target_options.scale = Eigen::VectorXd::Ones(k);
  details.solutions = solve_target_set(details.rsm.surface, details.coded_lower, details.coded_upper,
                                       details.target, target_options);
  if (details.solutions.closest_to_centre) {
    details.pick_coded = details.solutions.closest_to_centre->x;
    details.extent_min_natural = natural_point(details.solutions.extent_min, details.coding);
    details.extent_max_natural = natural_point(details.solutions.extent_max, details.coding);
  } else {
    Eigen::Index best = 0;
    for (Eigen::Index r = 1; r < y.size(); ++r)
      if (std::abs(y[r] - details.target) < std::abs(y[best] - details.target)) best = r;
    details.pick_coded = coded.row(best).transpose();
    result.warnings.push_back("response surface: no setting in the design's range predicts " +
                              sa_settings.observable + " = " + std::to_string(details.target) +
                              "; took design run " + std::to_string(best + 1) + ", the closest to it");
  }
  details.pick_natural = natural_point(details.pick_coded, details.coding);
  for (Eigen::Index j = 0; j < k; ++j) {
    const std::string& name = sa_settings.parameters[static_cast<std::size_t>(j)];
    values[name] = details.pick_natural[j];
    result.uncertainty[name] = kNaN;  // a member of a set, not an estimate with an error bar
  }
  result.parameters = values;
  result.identifiability = identifiability_from_solution_set(
      space, sa_settings.parameters, details.solutions.unique, details.solutions.empty(),
      details.extent_min_natural, details.extent_max_natural, sa_settings.rig + "." + sa_settings.observable,
      details.target);
  result.uncertainty_note =
      "stem-steel: bench spread divided by the slope of the sweep fit at the calibrated value; the stem-stem "
      "parameters have no error bar because they are one pick from the solution set (see its extent).";

  // ---- verification ------------------------------------------------------------------------------
  if (def.paper.verify) {
    progress_stage(ctx, "verification");
    objectives::StudyObjective objective(ctx.study, ctx.ledger.run_function(),
                                         ctx.ledger.objective_options(ctx.threads));
    const Eigen::VectorXd x = space.clamp(space.free_vector(values));
    const auto evaluation = objective.evaluate(x);
    record_evaluation(ctx.study, evaluation, result);
    if (ctx.progress) ctx.progress->set_best_error(evaluation.scalar);
  } else {
    result.error = kNaN;
  }
  record_cost(ctx.ledger, result);
  result.history.push_back({result.rig_runs, result.error});
  result.stop_reason = "path completed";
  result.paper = std::move(details);
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return result;
}

}  // namespace demcal::optimizers
