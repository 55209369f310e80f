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

// The misfit the truth itself leaves: the strategies' objective (their seeds, their replicates, the
// synthetic measurements) evaluated at the true parameters. No strategy can tell apart parameters
// whose misfit is below it, so a strategy whose error is at or below its floor has reached the noise
// floor; a lower error only fits the noise.
struct NoiseFloor {
  double error = 0.0;             // study objective (weighted sum of squared residuals) at the truth
  std::vector<double> simulated;  // per measurement: what the objective's runs give at the truth
  std::size_t rig_runs = 0;
};
NoiseFloor noise_floor(const objectives::Study& study_seen, const TwinTruth& twin, RunLedger& ledger,
                       int threads);

// Throws std::invalid_argument when the definition is not a twin study.
TwinTruth synthesise_measurements(const StudyDefinition& definition, RunLedger& ledger, int threads);

// The study with its measured values (and cv-derived spreads) replaced by the synthetic ones.
objectives::Study with_measured_values(const StudyDefinition& definition,
                                       const std::vector<double>& measured);

// A standard normal deviate from (seed, stream), the same on every platform (Box-Muller on splitmix64).
double standard_normal(std::uint64_t seed, std::uint64_t stream);

}  // namespace demcal::optimizers
