#include "optimizers/report/comparison.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>

namespace demcal::optimizers {

namespace {

std::string fmt(double v, const char* format = "%.3g") {
  if (!std::isfinite(v)) return "n/a";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, format, v);
  return buffer;
}

std::string cost(const StrategyResult& r) {
  return std::to_string(r.rig_runs) + " rig runs (" + fmt(r.rig_seconds, "%.3g") + " rig-seconds)";
}

}  // namespace

double mean_relative_parameter_error(const StrategyResult& result, const SessionResult& session,
                                     const std::vector<std::string>& parameters) {
  if (!session.twin || parameters.empty()) return std::numeric_limits<double>::quiet_NaN();
  double sum = 0.0;
  int n = 0;
  for (const auto& name : parameters) {
    const double truth = session.twin->truth.at(name);
    if (truth == 0.0) continue;
    sum += std::abs(result.parameters.at(name) - truth) / std::abs(truth);
    ++n;
  }
  return n > 0 ? sum / n : std::numeric_limits<double>::quiet_NaN();
}

std::vector<std::string> compare_strategies(const SessionResult& session) {
  std::vector<std::string> lines;
  const auto& all = session.strategies;
  if (all.empty()) return lines;
  if (all.size() == 1) {
    const auto& r = all.front();
    lines.push_back("Only " + r.strategy + " was run: error " + fmt(r.error, "%.4g") + " at a cost of " +
                    cost(r) + ".");
  } else {
    const auto by_error = std::min_element(all.begin(), all.end(), [](const auto& a, const auto& b) {
      const double ea = std::isfinite(a.error) ? a.error : INFINITY,
                   eb = std::isfinite(b.error) ? b.error : INFINITY;
      return ea < eb;
    });
    const auto by_cost = std::min_element(
        all.begin(), all.end(), [](const auto& a, const auto& b) { return a.rig_runs < b.rig_runs; });
    lines.push_back("Best fit to the measurements: " + by_error->strategy + " (error " +
                    fmt(by_error->error, "%.4g") + ", at a cost of " + cost(*by_error) + ").");
    lines.push_back("Cheapest: " + by_cost->strategy + " with " + cost(*by_cost) + ", error " +
                    fmt(by_cost->error, "%.4g") + ".");
    for (const auto& r : all) {
      if (&r == &*by_error) continue;
      lines.push_back(r.strategy + ": error " + fmt(r.error, "%.4g") + " (" +
                      (std::isfinite(by_error->error) && by_error->error > 0 && std::isfinite(r.error)
                           ? fmt(r.error / by_error->error, "%.3g") + " x the best"
                           : std::string("best: ") + fmt(by_error->error, "%.4g")) +
                      ") for " + cost(r) + ".");
    }
    bool standardised = !session.study.measurements.empty();
    for (const auto& m : session.study.measurements)
      standardised = standardised && m.kind == objectives::ErrorKind::standardised;
    if (standardised) {
      std::string text = "In units of the bench spreads, the root-mean-square misfit is";
      const double m = static_cast<double>(session.study.measurements.size());
      for (std::size_t i = 0; i < all.size(); ++i)
        text += std::string(i == 0 ? " " : ", ") + all[i].strategy + " " +
                fmt(std::sqrt(all[i].error / m), "%.3g");
      lines.push_back(text + " (below 1: within the bench's own scatter).");
    }
    // Per measurement: who matched it best.
    for (std::size_t k = 0; k < all.front().observables.size(); ++k) {
      const StrategyResult* best = nullptr;
      for (const auto& r : all)
        if (k < r.observables.size() && std::isfinite(r.observables[k].rel_error) &&
            (!best || std::abs(r.observables[k].rel_error) < std::abs(best->observables[k].rel_error)))
          best = &r;
      if (best)
        lines.push_back(best->observables[k].label() + " is matched best by " + best->strategy +
                        " (relative error " + fmt(100.0 * best->observables[k].rel_error, "%+.2f") + " %).");
    }
  }

  if (session.twin) {
    const StrategyResult* paper = nullptr;
    for (const auto& r : all)
      if (r.strategy == "paper") paper = &r;
    for (const auto& r : all) {
      if (!std::isfinite(r.noise_floor) || !std::isfinite(r.error)) continue;
      const bool reached = r.error <= r.noise_floor;
      std::string line = "Noise floor: " + r.strategy + (reached ? " reached it" : " stopped above it") +
                         " (error " + fmt(r.error, "%.4g") + ", the truth's " + fmt(r.noise_floor, "%.4g") +
                         ") with " + std::to_string(r.rig_runs) + " rig runs";
      if (paper && &r != paper && paper->rig_runs > 0)
        line += ", " + fmt(static_cast<double>(r.rig_runs) / static_cast<double>(paper->rig_runs), "%.2f") +
                " of the paper path's " + std::to_string(paper->rig_runs);
      lines.push_back(line + ".");
    }
    // Parameters the data can fix: those no assessed strategy reports as unidentified.
    std::set<std::string> unseen;
    for (const auto& r : all)
      for (const auto& u : r.identifiability.unidentified) unseen.insert(u);
    std::vector<std::string> free = session.study.space.free_names(), fixed_by_data;
    for (const auto& name : free)
      if (!unseen.count(name)) fixed_by_data.push_back(name);
    const StrategyResult* best_all = nullptr;
    const StrategyResult* best_fixed = nullptr;
    for (const auto& r : all) {
      const double e_all = mean_relative_parameter_error(r, session, free);
      const double e_fixed = mean_relative_parameter_error(r, session, fixed_by_data);
      if (std::isfinite(e_all) &&
          (!best_all || e_all < mean_relative_parameter_error(*best_all, session, free)))
        best_all = &r;
      if (std::isfinite(e_fixed) &&
          (!best_fixed || e_fixed < mean_relative_parameter_error(*best_fixed, session, fixed_by_data)))
        best_fixed = &r;
    }
    if (best_all)
      lines.push_back("Parameter recovery (twin study), all free parameters: " + best_all->strategy +
                      " came closest to the truth (mean relative error " +
                      fmt(100.0 * mean_relative_parameter_error(*best_all, session, free), "%.1f") + " %).");
    if (best_fixed && fixed_by_data.size() < free.size())
      lines.push_back(
          "Over the parameters the data can fix (" + std::to_string(fixed_by_data.size()) + " of " +
          std::to_string(free.size()) + "): " + best_fixed->strategy + " (mean relative error " +
          fmt(100.0 * mean_relative_parameter_error(*best_fixed, session, fixed_by_data), "%.1f") +
          " %). The others cannot be recovered by any strategy from these measurements; their errors "
          "say which member of the solution set a strategy happened to pick.");
  }
  return lines;
}

}  // namespace demcal::optimizers
