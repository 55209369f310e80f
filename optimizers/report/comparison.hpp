#pragma once
// The plain statement of a comparison: which strategy fitted the measurements best, which one was
// cheapest, how the error compares per rig run, and, in a twin study, which one recovered the true
// parameters best (over all parameters and over those the data can fix).
#include <string>
#include <vector>

#include "optimizers/strategies/study_session.hpp"

namespace demcal::optimizers {

std::vector<std::string> compare_strategies(const SessionResult& session);

// Mean relative parameter error of a strategy in a twin study over the given parameters (NaN if none).
double mean_relative_parameter_error(const StrategyResult& result, const SessionResult& session,
                                     const std::vector<std::string>& parameters);

}  // namespace demcal::optimizers
