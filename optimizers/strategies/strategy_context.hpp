#pragma once
// What a strategy runs with: the study as written, the study as the strategy may see it (in a twin
// study its measured values are the synthetic ones, never the truth), the ledger every rig run goes
// through, and where to report progress.
#include "objectives/objective.hpp"
#include "optimizers/strategies/progress.hpp"
#include "optimizers/strategies/run_ledger.hpp"
#include "optimizers/study/study_definition.hpp"

namespace demcal::optimizers {

struct StrategyContext {
  const StudyDefinition& definition;
  const objectives::Study& study;
  RunLedger& ledger;
  ProgressReporter* progress = nullptr;  // may be null
  int threads = 0;                       // concurrent rig runs; <= 0: all cores
};

}  // namespace demcal::optimizers
