#include "optimizers/report/report_markdown.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "demcal/version.hpp"
#include "optimizers/report/comparison.hpp"
#include "optimizers/report/results_json.hpp"

namespace demcal::optimizers {

namespace {

std::string fmt(double v, const char* format = "%.4g") {
  if (!std::isfinite(v)) return "n/a";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, format, v);
  return buffer;
}

std::string fmt(const std::optional<double>& v, const char* format = "%.4g") {
  return v ? fmt(*v, format) : "";
}

std::string percent(double fraction) {
  return std::isfinite(fraction) ? fmt(100.0 * fraction, "%+.2f") + " %" : "n/a";
}

std::string row(const std::vector<std::string>& cells) {
  std::string out = "|";
  for (const auto& c : cells) out += " " + c + " |";
  return out + "\n";
}

std::string table(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows) {
  std::string out = row(header);
  out += "|";
  for (std::size_t i = 0; i < header.size(); ++i) out += i == 0 ? " --- |" : " ---: |";
  out += "\n";
  for (const auto& r : rows) out += row(r);
  return out;
}

std::string image(const PlotOutput& plot, const std::string& alt) {
  if (plot.rendered) return "![" + alt + "](" + plot.png + ")\n";
  return "*Plot not rendered: " + plot.message + ".*\n";
}

void summary_section(const SessionResult& s, std::ostringstream& md) {
  const auto& space = s.study.space;
  md << "## Comparison\n\n";
  for (const auto& line : compare_strategies(s)) md << "- " << line << "\n";
  md << "\n";
  std::vector<std::string> header{"strategy", "rig runs",    "simulated / reused",
                                  "per rig",  "rig-seconds", "error"};
  for (const auto& p : space.parameters()) header.push_back(p.name);
  std::vector<std::vector<std::string>> rows;
  if (s.twin) {
    std::vector<std::string> truth{"**truth**", "", "", "", "", ""};
    for (const auto& p : space.parameters()) truth.push_back(fmt(s.twin->truth.at(p.name)));
    rows.push_back(truth);
  }
  for (const auto& r : s.strategies) {
    std::string per_rig;
    for (const auto& [rig, n] : r.runs_per_rig)
      per_rig += (per_rig.empty() ? "" : ", ") + rig + " " + std::to_string(n);
    std::vector<std::string> cells{r.strategy,
                                   std::to_string(r.rig_runs),
                                   std::to_string(r.simulated_runs) + " / " + std::to_string(r.reused_runs),
                                   per_rig,
                                   fmt(r.rig_seconds, "%.3g"),
                                   fmt(r.error)};
    for (const auto& p : space.parameters()) {
      std::string cell = fmt(r.parameters.at(p.name));
      const auto u = r.uncertainty.find(p.name);
      if (u != r.uncertainty.end() && std::isfinite(u->second)) cell += " ± " + fmt(u->second, "%.2g");
      if (s.twin && !p.fixed)
        cell += " (" +
                percent((r.parameters.at(p.name) - s.twin->truth.at(p.name)) / s.twin->truth.at(p.name)) +
                ")";
      cells.push_back(cell);
    }
    rows.push_back(cells);
  }
  md << table(header, rows) << "\n";
  md << "Rig runs count the distinct simulations a strategy needed (its cost, the same on a fresh and on a "
        "resumed study); *simulated / reused* says how many this session ran and how many it found in the "
        "evaluation store. Uncertainties are one standard deviation"
     << (s.twin ? "; in brackets the relative error against the truth" : "") << ".\n\n";

  md << "### Measurements\n\n";
  std::vector<std::string> mh{"measurement", s.twin ? "synthetic measured" : "measured"};
  for (const auto& r : s.strategies) mh.push_back(r.strategy + " (rel. error)");
  std::vector<std::vector<std::string>> mrows;
  for (std::size_t k = 0; k < s.study.measurements.size(); ++k) {
    const auto& m = s.study.measurements[k];
    std::vector<std::string> cells{m.label(),
                                   fmt(m.value) + (m.spread > 0 ? " ± " + fmt(m.spread, "%.3g") : "")};
    for (const auto& r : s.strategies)
      cells.push_back(k < r.observables.size()
                          ? fmt(r.observables[k].simulated) + " (" + percent(r.observables[k].rel_error) + ")"
                          : "not run");
    mrows.push_back(cells);
  }
  md << table(mh, mrows) << "\n";
}

void twin_section(const SessionResult& s, std::ostringstream& md) {
  if (!s.twin) return;
  md << "## Twin study\n\nThe measurements are synthetic: every rig ran at the true parameters with seeds of "
        "its own "
        "(twin seed "
     << s.definition.twin->seed << ", " << s.twin->rig_runs
     << " rig runs, not charged to any strategy), and each replicate mean got Gaussian noise of the bench's "
        "spread "
        "(scale "
     << fmt(s.definition.twin->noise_scale) << "). The strategies saw only the synthetic values.\n\n";
  std::vector<std::vector<std::string>> rows;
  for (std::size_t k = 0; k < s.study.measurements.size(); ++k)
    rows.push_back({s.study.measurements[k].label(), fmt(s.twin->simulated[k]),
                    fmt(s.twin->noise_std[k], "%.3g"), fmt(s.twin->measured[k])});
  md << table({"measurement", "noise-free at truth", "noise std", "synthetic measured"}, rows) << "\n";
  if (!s.floor_paper || !s.floor_direct) return;
  md << "**Noise floor.** The truth itself does not fit the synthetic measurements exactly: the bench noise "
        "and the rigs' own scatter (with the strategies' seeds) leave an error at the true parameters. "
        "Below it, parameter sets cannot be told apart from the truth by these measurements; a strategy "
        "whose error is at or below the floor of its own objective has reached the noise floor ("
     << s.floor_paper->rig_runs << " rig runs, not charged to any strategy).\n\n";
  std::vector<std::vector<std::string>> floor_rows;
  for (std::size_t k = 0; k < s.study.measurements.size(); ++k)
    floor_rows.push_back({s.study.measurements[k].label(), fmt(s.twin->measured[k]),
                          fmt(s.floor_paper->simulated[k]), fmt(s.floor_direct->simulated[k])});
  floor_rows.push_back(
      {"**error at the truth**", "", fmt(s.floor_paper->error, "%.4g"), fmt(s.floor_direct->error, "%.4g")});
  md << table({"measurement", "synthetic measured", "at truth, paper objective (rigs' replicates)",
               "at truth, direct objective ([direct] replicates)"},
              floor_rows)
     << "\n";
}

void convergence_section(const SessionResult& s, const std::filesystem::path& dir, const PlotSettings& plots,
                         std::ostringstream& md) {
  md << "## Convergence\n\n"
     << image(plot_convergence(s, dir, plots), "error against rig runs")
     << "\nThe error is the study objective (weighted sum of squared residuals over all measurements). The "
        "paper "
        "path has a comparable error only once its final pick is verified on every rig, so it appears as one "
        "point at its total cost.\n\n";
}

void paper_section(const PaperDetails& p, const std::filesystem::path& dir, const PlotSettings& plots,
                   std::ostringstream& md) {
  md << "## Paper path\n\n### Single-factor sweeps (stem-steel)\n\n";
  const auto sweep_plots = plot_sweeps(p, dir, plots);
  for (std::size_t i = 0; i < p.sweeps.size(); ++i) {
    const auto& s = p.sweeps[i];
    md << "**" << s.settings.parameter << "** on rig `" << s.settings.rig << "` (" << s.settings.observable
       << "), " << s.settings.replicates << " replicates per point";
    if (!s.held.empty()) {
      md << "; held:";
      for (const auto& [name, v] : s.held) md << " " << name << " = " << fmt(v);
    }
    md << ".\n\n";
    std::vector<std::vector<std::string>> rows;
    for (const auto& pt : s.points)
      rows.push_back(
          {fmt(pt.x), fmt(pt.mean), fmt(pt.std, "%.3g"),
           std::to_string(pt.n) + (pt.invalid ? " (+" + std::to_string(pt.invalid) + " invalid)" : "")});
    md << table({s.settings.parameter, s.settings.observable + " mean", "std", "n"}, rows) << "\n";
    md << "Fit: " << s.fit.equation(s.settings.parameter, s.settings.observable) << " (R² = " << fmt(s.fit.r2)
       << "). Measured " << fmt(s.measured) << ": " << s.inversion.message << " → **" << s.settings.parameter
       << " = " << fmt(s.calibrated) << "**"
       << (std::isfinite(s.uncertainty) ? " ± " + fmt(s.uncertainty, "%.2g") : "") << ".\n\n"
       << image(sweep_plots[i], "sweep of " + s.settings.parameter) << "\n";
  }

  md << "### Steepest ascent (" << p.rig << "." << p.observable << ", target " << fmt(p.target) << ")\n\n";
  std::vector<std::string> header{"step"};
  for (const auto& f : p.factor_parameters) header.push_back(f);
  header.push_back(p.observable);
  header.push_back("rel. error");
  std::vector<std::vector<std::string>> rows;
  for (const auto& step : p.steepest_ascent.path) {
    std::vector<std::string> cells{
        std::to_string(step.number) +
        (&step == &p.steepest_ascent.path[p.steepest_ascent.best] ? " (best)" : "")};
    for (Eigen::Index j = 0; j < step.parameters.size(); ++j) cells.push_back(fmt(step.parameters[j]));
    cells.push_back(fmt(step.response));
    cells.push_back(fmt(100.0 * step.relative_error, "%.2f") + " %");
    rows.push_back(cells);
  }
  md << table(header, rows) << "\n";

  md << "### Central composite design\n\nRotatable design with axial distance " << fmt(p.alpha, "%.5g")
     << ", centred on the best step, the neighbouring steps at the axial levels. Coding:";
  for (std::size_t j = 0; j < p.coding.size(); ++j)
    md << " " << p.factor_letters[j] << " = (" << p.factor_parameters[j] << " − " << fmt(p.coding[j].centre)
       << ") / " << fmt(p.coding[j].step);
  md << ".\n\n";
  header = {"run"};
  for (const auto& l : p.factor_letters) header.push_back(l);
  for (const auto& f : p.factor_parameters) header.push_back(f);
  header.push_back(p.observable);
  rows.clear();
  for (std::size_t r = 0; r < p.design.size(); ++r) {
    std::vector<std::string> cells{std::to_string(r + 1)};
    for (Eigen::Index j = 0; j < p.design[r].coded.size(); ++j)
      cells.push_back(fmt(p.design[r].coded[j], "%.4g"));
    for (Eigen::Index j = 0; j < p.design[r].natural.size(); ++j)
      cells.push_back(fmt(p.design[r].natural[j]));
    cells.push_back(fmt(p.design[r].mean));
    rows.push_back(cells);
  }
  md << table(header, rows) << "\n";

  md << "### Response surface and ANOVA\n\n" << p.rsm.surface.equation() << "\n\n";
  rows.clear();
  for (const auto& a : p.rsm.anova.rows())
    rows.push_back({a.source, fmt(a.ss), std::to_string(a.df), fmt(a.ms), fmt(a.f), fmt(a.p)});
  md << table({"source", "sum of squares", "df", "mean square", "F", "p"}, rows) << "\n";
  md << "R² = " << fmt(p.rsm.anova.r2) << ", adjusted R² = " << fmt(p.rsm.anova.r2_adj)
     << ", predicted R² = " << fmt(p.rsm.anova.r2_pred) << ", CV = " << fmt(p.rsm.anova.cv_percent)
     << " %, adequate precision " << fmt(p.rsm.anova.adequate_precision) << ".\n\n";

  md << "### Solution set (eq. 17)\n\n";
  if (p.solutions.empty()) {
    md << "No setting inside the design's range has a predicted " << p.observable << " of " << fmt(p.target)
       << ".\n\n";
  } else {
    md << p.solutions.points.size() << " points of the iso-surface " << p.observable << " = " << fmt(p.target)
       << " inside the design's range; the set is "
       << (p.solutions.unique ? "a single point" : "**not unique**") << ". Extent:\n\n";
    rows.clear();
    for (std::size_t j = 0; j < p.factor_parameters.size(); ++j)
      rows.push_back({p.factor_parameters[j], fmt(p.extent_min_natural[static_cast<Eigen::Index>(j)]),
                      fmt(p.extent_max_natural[static_cast<Eigen::Index>(j)]),
                      fmt(p.pick_natural[static_cast<Eigen::Index>(j)])});
    md << table({"parameter", "min", "max", "pick (closest to the design centre)"}, rows) << "\n";
  }
  md << image(plot_response_surface(p, dir, plots), "response surface") << "\n";
}

void identifiability_section(const SessionResult& s, std::ostringstream& md) {
  md << "## Identifiability\n\n";
  for (const auto& r : s.strategies) {
    md << "**" << r.strategy
       << "**: " << (r.identifiability.statement.empty() ? "not assessed." : r.identifiability.statement)
       << "\n";
    if (!r.identifiability.suggestions.empty()) {
      md << "\nObservables that would pin down what is missing:\n\n";
      for (const auto& sug : r.identifiability.suggestions) md << "- " << sug << "\n";
    }
    if (r.identifiability.singular_values.size() > 0) {
      md << "\nSingular values of the Jacobian (unit box):";
      for (Eigen::Index i = 0; i < r.identifiability.singular_values.size(); ++i)
        md << " " << fmt(r.identifiability.singular_values[i], "%.3g");
      md << ".\n";
    }
    md << "\n";
  }
}

void notes_section(const SessionResult& s, std::ostringstream& md) {
  md << "## Notes and warnings\n\n";
  bool any = false;
  for (const auto& r : s.strategies) {
    md << "- " << r.strategy << ": " << r.stop_reason << ". Uncertainty: " << r.uncertainty_note << "\n";
    if (r.details.contains("start")) {
      const auto& start = r.details["start"];
      md << "  - start (" << start.value("kind", "?") << "):";
      for (const auto& [name, v] : start["parameters"].items())
        md << " " << name << " = " << fmt(v.value("value", 0.0), "%.4g") << " (" << v.value("source", "")
           << ");";
      md << "\n";
    }
    if (r.details.contains("replicates")) {
      md << "  - replicates per point:";
      for (const auto& [rig, n] : r.details["replicates"].items())
        md << " " << rig << " " << n.get<int>() << ";";
      md << "\n";
    }
    for (const auto& w : r.warnings) {
      md << "  - warning: " << w << "\n";
      any = true;
    }
  }
  if (!any) md << "- no warnings.\n";
  md << "\n";
}

}  // namespace

std::string report_markdown(const SessionResult& s, const std::filesystem::path& dir,
                            const PlotSettings& plots) {
  std::ostringstream md;
  const auto& def = s.definition;
  md << "# Calibration report: " << def.name << "\n\n"
     << "Study file `" << def.file.string() << "`, seed " << def.study.seed << " ("
     << objectives::to_string(def.study.seed_policy) << " seeds), " << s.threads
     << " concurrent rig runs; demcal " << kVersion << " (" << kGitDescribe << ", " << kBuildType
     << "). Evaluation store: " << s.store_records_loaded << " runs loaded, " << s.store_new_runs
     << " simulated in this session"
     << (s.store_records_stale > 0
             ? ", " + std::to_string(s.store_records_stale) + " runs of another engine revision left unused"
             : std::string())
     << (def.is_twin() ? ". **Twin study** (synthetic measurements from known true parameters)" : "")
     << ".\n\n";
  summary_section(s, md);
  twin_section(s, md);
  convergence_section(s, dir, plots, md);
  for (const auto& r : s.strategies)
    if (r.paper) paper_section(*r.paper, dir, plots, md);
  identifiability_section(s, md);
  notes_section(s, md);
  return md.str();
}

std::filesystem::path write_report(const SessionResult& session, const std::filesystem::path& dir,
                                   const PlotSettings& plots) {
  std::filesystem::create_directories(dir);
  write_text_file(dir, "report.md", report_markdown(session, dir, plots));
  return dir / "report.md";
}

void write_session_outputs(const SessionResult& session, const std::filesystem::path& dir,
                           const PlotSettings& plots) {
  write_results_json(session, dir);
  write_report(session, dir, plots);
}

}  // namespace demcal::optimizers
