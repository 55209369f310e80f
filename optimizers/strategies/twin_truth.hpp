#pragma once
// Synthetic bench data for a twin study: the rigs run at the true parameters with seeds of their own
// (never the strategies' seeds), and each replicate mean gets noise of the size of the bench's spread,
// so that a strategy faces the same kind of measurement a real bench gives and its parameter recovery
// can be scored against the truth it never sees.
#include <cstddef>
#include <vector>

#include "objectives/objective.hpp"
#include "optimizers/strategies/run_ledger.hpp"
#include "optimizers/study/study_definition.hpp"

namespace demcal::optimizers {

struct TwinTruth {
  objectives::ParameterMap truth;  // by name
  std::vector<double> simulated;   // per measurement: replicate mean at the truth, before the noise
  std::vector<double> noise_std;   // per measurement: standard deviation of the added noise
  std::vector<double> measured;    // per measurement: what the strategies see
  std::size_t rig_runs = 0;
};

// Throws std::invalid_argument when the definition is not a twin study.
TwinTruth synthesise_measurements(const StudyDefinition& definition, RunLedger& ledger, int threads);

// The study with its measured values (and cv-derived spreads) replaced by the synthetic ones.
objectives::Study with_measured_values(const StudyDefinition& definition,
                                       const std::vector<double>& measured);

// A standard normal deviate from (seed, stream), the same on every platform (Box-Muller on splitmix64).
double standard_normal(std::uint64_t seed, std::uint64_t stream);

}  // namespace demcal::optimizers
