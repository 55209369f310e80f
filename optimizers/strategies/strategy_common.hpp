#pragma once
// Pieces every strategy uses to fill its result.
#include <optional>
#include <string>

#include "objectives/objective.hpp"
#include "optimizers/strategies/run_ledger.hpp"
#include "optimizers/strategies/strategy_result.hpp"

namespace demcal::optimizers {

// Observables (simulated against measured) and the error of an evaluated point.
void record_evaluation(const objectives::Study& study, const objectives::Evaluation& evaluation,
                       StrategyResult& result);

// Rig-run counts and rig seconds from the ledger.
void record_cost(const RunLedger& ledger, StrategyResult& result);

// The measurement of rig.observable in the study (throws naming it when absent).
const objectives::Measurement& find_measurement(const objectives::Study& study, const std::string& rig,
                                                const std::string& observable);

// Smallest error in the objective's history so far; empty before the first evaluation.
std::optional<double> best_error(const objectives::StudyObjective& objective);

}  // namespace demcal::optimizers
