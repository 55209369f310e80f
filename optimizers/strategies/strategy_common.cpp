#include "optimizers/strategies/strategy_common.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace demcal::optimizers {

void record_evaluation(const objectives::Study& study, const objectives::Evaluation& evaluation,
                       StrategyResult& result) {
  result.error = evaluation.scalar;
  result.observables.clear();
  for (std::size_t k = 0; k < study.measurements.size(); ++k) {
    const auto& m = study.measurements[k];
    ObservableMatch match;
    match.rig = m.rig;
    match.observable = m.observable;
    match.measured = m.value;
    match.simulated = evaluation.simulated[static_cast<Eigen::Index>(k)];
    match.simulated_std = evaluation.observables.at(m.rig).at(m.observable).std;
    match.rel_error = (match.simulated - m.value) / m.value;
    result.observables.push_back(match);
  }
}

void record_cost(const RunLedger& ledger, StrategyResult& result) {
  result.rig_runs = ledger.runs();
  result.simulated_runs = ledger.simulated();
  result.reused_runs = ledger.reused();
  result.runs_per_rig = ledger.runs_per_rig();
  result.rig_seconds = ledger.rig_seconds();
}

const objectives::Measurement& find_measurement(const objectives::Study& study, const std::string& rig,
                                                const std::string& observable) {
  for (const auto& m : study.measurements)
    if (m.rig == rig && m.observable == observable) return m;
  throw std::invalid_argument("the study has no measurement of '" + rig + "." + observable + "'");
}

std::optional<double> best_error(const objectives::StudyObjective& objective) {
  std::optional<double> best;
  for (const auto& h : objective.history())
    if (std::isfinite(h.scalar) && (!best || h.scalar < *best)) best = h.scalar;
  return best;
}

}  // namespace demcal::optimizers
