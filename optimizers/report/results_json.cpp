#include "optimizers/report/results_json.hpp"

#include <cmath>
#include <fstream>
#include <stdexcept>

#include "dem/results_revision.hpp"
#include "experiments/result_json.hpp"

namespace demcal::optimizers {

namespace {

using Json = nlohmann::ordered_json;

Json number(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }
Json number(const std::optional<double>& v) { return v ? number(*v) : Json(nullptr); }

Json vector_json(const Eigen::VectorXd& v) {
  Json a = Json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(number(v[i]));
  return a;
}

Json named_vector(const std::vector<std::string>& names, const Eigen::VectorXd& v) {
  Json o = Json::object();
  for (std::size_t i = 0; i < names.size() && static_cast<Eigen::Index>(i) < v.size(); ++i)
    o[names[i]] = number(v[static_cast<Eigen::Index>(i)]);
  return o;
}

Json map_json(const std::map<std::string, double>& m) {
  Json o = Json::object();
  for (const auto& [k, v] : m) o[k] = number(v);
  return o;
}

Json identifiability_json(const Identifiability& id) {
  Json j;
  j["assessed"] = id.assessed;
  j["identifiable"] = id.identifiable;
  j["rank"] = id.rank;
  j["parameters"] = id.parameters;
  j["singular_values"] = vector_json(id.singular_values);
  Json directions = Json::array();
  for (Eigen::Index k = 0; k < id.null_directions.cols(); ++k)
    directions.push_back(named_vector(id.parameters, id.null_directions.col(k)));
  j["null_directions"] = directions;
  j["unidentified"] = id.unidentified;
  j["statement"] = id.statement;
  j["suggested_observables"] = id.suggestions;
  return j;
}

Json anova_row_json(const AnovaRow& row) {
  return {{"source", row.source}, {"ss", number(row.ss)}, {"df", row.df},
          {"ms", number(row.ms)}, {"f", number(row.f)},   {"p", number(row.p)}};
}

Json rsm_json(const RsmFit& fit) {
  Json j;
  Json coefficients = Json::object();
  for (std::size_t t = 0; t < fit.surface.terms.size(); ++t)
    coefficients[fit.surface.terms[t].name] = number(fit.surface.coefficients[static_cast<Eigen::Index>(t)]);
  j["model"] = to_string(fit.surface.kind);
  j["coefficients"] = coefficients;
  j["equation"] = fit.surface.equation();
  Json rows = Json::array();
  for (const auto& row : fit.anova.rows()) rows.push_back(anova_row_json(row));
  j["anova"] = rows;
  j["r2"] = number(fit.anova.r2);
  j["r2_adj"] = number(fit.anova.r2_adj);
  j["r2_pred"] = number(fit.anova.r2_pred);
  j["cv_percent"] = number(fit.anova.cv_percent);
  j["adequate_precision"] = number(fit.anova.adequate_precision);
  return j;
}

std::string inversion_status(InversionStatus s) {
  switch (s) {
    case InversionStatus::unique_root:
      return "unique_root";
    case InversionStatus::no_root_in_range:
      return "no_root_in_range";
    case InversionStatus::several_roots:
      return "several_roots";
  }
  return "?";
}

Json sweep_json(const SweepOutcome& s) {
  Json j;
  j["parameter"] = s.settings.parameter;
  j["rig"] = s.settings.rig;
  j["observable"] = s.settings.observable;
  j["range"] = {s.settings.from, s.settings.to};
  j["step"] = s.settings.step;
  j["replicates"] = s.settings.replicates;
  j["held"] = map_json(s.held);
  Json points = Json::array();
  for (const auto& p : s.points)
    points.push_back(
        {{"x", p.x}, {"mean", number(p.mean)}, {"std", number(p.std)}, {"n", p.n}, {"invalid", p.invalid}});
  j["points"] = points;
  Json coefficients = Json::array();
  for (double c : s.fit.coefficients) coefficients.push_back(number(c));
  j["fit"] = {{"coefficients_ascending", coefficients},
              {"equation", s.fit.equation(s.settings.parameter, s.settings.observable)},
              {"r2", number(s.fit.r2)}};
  j["measured"] = number(s.measured);
  j["inversion"] = {{"status", inversion_status(s.inversion.status)},
                    {"roots", s.inversion.roots},
                    {"message", s.inversion.message}};
  j["calibrated"] = number(s.calibrated);
  j["uncertainty"] = number(s.uncertainty);
  return j;
}

}  // namespace

Json paper_details_json(const PaperDetails& d) {
  Json j;
  Json sweeps = Json::array();
  for (const auto& s : d.sweeps) sweeps.push_back(sweep_json(s));
  j["sweeps"] = sweeps;

  Json factors = Json::array();
  for (std::size_t i = 0; i < d.factor_parameters.size(); ++i)
    factors.push_back({{"letter", d.factor_letters[i]},
                       {"parameter", d.factor_parameters[i]},
                       {"centre", i < d.coding.size() ? number(d.coding[i].centre) : Json(nullptr)},
                       {"coded_step", i < d.coding.size() ? number(d.coding[i].step) : Json(nullptr)}});
  j["factors"] = factors;
  j["rig"] = d.rig;
  j["observable"] = d.observable;
  j["target"] = number(d.target);
  j["held"] = map_json(d.held);

  Json path = Json::array();
  for (const auto& step : d.steepest_ascent.path)
    path.push_back({{"step", step.number},
                    {"parameters", named_vector(d.factor_parameters, step.parameters)},
                    {"response", number(step.response)},
                    {"relative_error", number(step.relative_error)}});
  j["steepest_ascent"] = {
      {"path", path},
      {"best_step",
       d.steepest_ascent.path.empty() ? 0 : d.steepest_ascent.path[d.steepest_ascent.best].number},
      {"best_at_path_end", d.steepest_ascent.best_at_path_end}};

  Json runs = Json::array();
  for (std::size_t r = 0; r < d.design.size(); ++r)
    runs.push_back({{"run", r + 1},
                    {"coded", vector_json(d.design[r].coded)},
                    {"natural", named_vector(d.factor_parameters, d.design[r].natural)},
                    {"response", number(d.design[r].mean)},
                    {"std", number(d.design[r].std)},
                    {"n", d.design[r].n}});
  j["ccd"] = {{"alpha", d.alpha}, {"runs", runs}};
  j["response_surface"] = rsm_json(d.rsm);

  Json set;
  set["count"] = d.solutions.points.size();
  set["unique"] = d.solutions.unique;
  set["coded_bounds"] = {{"lower", vector_json(d.coded_lower)}, {"upper", vector_json(d.coded_upper)}};
  set["extent"] = Json::object();
  for (std::size_t i = 0; i < d.factor_parameters.size() && d.extent_min_natural.size() > 0; ++i)
    set["extent"][d.factor_parameters[i]] = {number(d.extent_min_natural[static_cast<Eigen::Index>(i)]),
                                             number(d.extent_max_natural[static_cast<Eigen::Index>(i)])};
  Json points = Json::array();
  for (const auto& p : d.solutions.points) {
    Json row = vector_json(natural_point(p.x, d.coding));
    row.push_back(number(p.predicted));
    points.push_back(row);
  }
  set["points_columns"] = d.factor_parameters;
  set["points_columns"].push_back("predicted");
  set["points"] = points;  // natural units
  j["solution_set"] = set;
  j["pick"] = {{"coded", vector_json(d.pick_coded)},
               {"natural", named_vector(d.factor_parameters, d.pick_natural)}};
  return j;
}

Json parameter_error_json(const StrategyResult& result, const SessionResult& session) {
  Json j = Json::object();
  if (!session.twin) return j;
  for (std::size_t i = 0; i < session.study.space.free_size(); ++i) {
    const std::string& name = session.study.space.free_parameter(i).name;
    const double truth = session.twin->truth.at(name);
    const double error = std::abs(result.parameters.at(name) - truth);
    j[name] = {{"abs", number(error)},
               {"rel", truth != 0.0 ? number(error / std::abs(truth)) : Json(nullptr)}};
  }
  return j;
}

Json strategy_json(const StrategyResult& r, const SessionResult& session) {
  Json j;
  j["strategy"] = r.strategy;
  j["evaluations"] = r.rig_runs;
  j["wall_s"] = number(r.wall_s);
  j["parameters"] = map_json(r.parameters);
  j["uncertainty"] = map_json(r.uncertainty);
  j["uncertainty_note"] = r.uncertainty_note;
  Json observables = Json::object();
  for (const auto& o : r.observables)
    observables[o.label()] = {{"sim", number(o.simulated)},
                              {"measured", number(o.measured)},
                              {"rel_error", number(o.rel_error)},
                              {"sim_std", number(o.simulated_std)}};
  j["observables"] = observables;
  if (session.twin) {
    j["parameter_error"] = parameter_error_json(r, session);
    j["noise_floor"] = number(r.noise_floor);
    j["at_noise_floor"] = std::isfinite(r.error) && std::isfinite(r.noise_floor) && r.error <= r.noise_floor;
  }
  j["error"] = number(r.error);
  j["rig_runs"] = r.rig_runs;
  j["simulated_runs"] = r.simulated_runs;
  j["reused_runs"] = r.reused_runs;
  j["runs_per_rig"] = r.runs_per_rig;
  j["rig_seconds"] = number(r.rig_seconds);
  Json history = Json::array();
  for (const auto& h : r.history) history.push_back({h.rig_runs, number(h.error)});
  j["history_columns"] = {"rig_runs", "error"};
  j["history"] = history;
  j["identifiability"] = identifiability_json(r.identifiability);
  j["stop_reason"] = r.stop_reason;
  j["warnings"] = r.warnings;
  j["details"] = r.details;
  if (r.paper) j["paper"] = paper_details_json(*r.paper);
  return j;
}

Json results_json(const SessionResult& s) {
  Json j;
  const auto& def = s.definition;
  j["study"] = {{"file", def.file.string()},
                {"name", def.name},
                {"seed", def.study.seed},
                {"seed_policy", objectives::to_string(def.study.seed_policy)},
                {"twin", def.is_twin()}};
  j["demcal"] = experiments::build_identity_json();
  j["threads"] = s.threads;
  j["wall_s"] = number(s.wall_s);
  j["store"] = {{"records_loaded", s.store_records_loaded},
                {"records_stale", s.store_records_stale},
                {"new_runs", s.store_new_runs},
                {"engine_revision", dem::kResultsRevision}};
  Json measurements = Json::array();
  for (std::size_t k = 0; k < s.study.measurements.size(); ++k) {
    const auto& m = s.study.measurements[k];
    measurements.push_back({{"label", m.label()},
                            {"value", number(m.value)},
                            {"spread", number(m.spread)},
                            {"error", objectives::to_string(m.kind)},
                            {"weight", m.weight}});
  }
  j["measurements"] = measurements;
  if (s.twin) {
    Json truth;
    truth["parameters"] = map_json(s.twin->truth);
    truth["seed"] = def.twin->seed;
    truth["noise_scale"] = def.twin->noise_scale;
    truth["rig_runs"] = s.twin->rig_runs;
    Json synthetic = Json::object();
    for (std::size_t k = 0; k < s.study.measurements.size(); ++k)
      synthetic[s.study.measurements[k].label()] = {{"noise_free", number(s.twin->simulated[k])},
                                                    {"noise_std", number(s.twin->noise_std[k])},
                                                    {"measured", number(s.twin->measured[k])}};
    truth["measurements"] = synthetic;
    const auto floor_json = [&](const std::optional<NoiseFloor>& floor) {
      if (!floor) return Json(nullptr);
      Json simulated = Json::object();
      for (std::size_t k = 0; k < s.study.measurements.size() && k < floor->simulated.size(); ++k)
        simulated[s.study.measurements[k].label()] = number(floor->simulated[k]);
      return Json{{"error", number(floor->error)}, {"simulated", simulated}, {"rig_runs", floor->rig_runs}};
    };
    truth["noise_floor"] = {{"paper", floor_json(s.floor_paper)}, {"direct", floor_json(s.floor_direct)}};
    j["truth"] = truth;
  }
  Json strategies = Json::array();
  for (const auto& r : s.strategies) strategies.push_back(strategy_json(r, s));
  j["strategies"] = strategies;
  return j;
}

void write_results_json(const SessionResult& session, const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir);
  const auto file = dir / "results.json";
  std::ofstream out(file);
  if (!out) throw std::runtime_error("cannot write '" + file.string() + "'");
  out << results_json(session).dump(2) << "\n";
  if (!out) throw std::runtime_error("writing '" + file.string() + "' failed");
}

}  // namespace demcal::optimizers
