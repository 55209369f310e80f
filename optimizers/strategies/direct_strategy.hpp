#pragma once
// All free parameters from all rigs at once through the study objective: NLopt (any derivative-free
// algorithm, named "nlopt:LN_BOBYQA" etc.) on the weighted sum of squares, or Ceres on the residual
// vector. Both report the convergence history (error against rig runs spent), an uncertainty (Ceres:
// from its covariance; NLopt: from a finite-difference Jacobian at the optimum when enabled) and the
// identifiability of the parameters from the Jacobian's rank.
#include <cstddef>
#include <string>

#include "optimizers/strategies/strategy_context.hpp"
#include "optimizers/strategies/strategy_result.hpp"

namespace demcal::optimizers {

StrategyResult run_nlopt_strategy(const StrategyContext& context, const std::string& algorithm);
StrategyResult run_ceres_strategy(const StrategyContext& context);

// The study with the direct strategies' per-rig replicate counts ([direct] replicates) applied.
objectives::Study with_direct_replicates(const StudyDefinition& definition, objectives::Study study);

// Upper bounds of the rig runs each strategy may request (0 when it cannot be bounded).
std::size_t nlopt_planned_runs(const StudyDefinition& definition);
std::size_t ceres_planned_runs(const StudyDefinition& definition);

}  // namespace demcal::optimizers
