#pragma once
// One calibration session over a study: opens the evaluation store in the output directory (so a
// killed session resumes where it stopped), makes the synthetic measurements of a twin study, and runs
// the requested strategies one after the other, each with its own ledger over the shared store.
#include <filesystem>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "objectives/objective.hpp"
#include "optimizers/strategies/strategy_context.hpp"
#include "optimizers/strategies/strategy_result.hpp"
#include "optimizers/strategies/twin_truth.hpp"
#include "optimizers/study/study_definition.hpp"

namespace demcal::optimizers {

// "paper", "ceres", "nlopt" (the study's [nlopt] algorithm) or "nlopt:<ALGORITHM>".
struct StrategyName {
  enum class Kind { paper, nlopt, ceres } kind = Kind::paper;
  std::string algorithm;  // NLopt's name, for kind nlopt
  std::string text() const;
};
// Throws std::invalid_argument naming the text and the valid forms.
StrategyName parse_strategy_name(const std::string& text, const StudyDefinition& definition);
// A comma-separated list ("paper,nlopt:LN_BOBYQA,ceres"), each name parsed.
std::vector<StrategyName> parse_strategy_list(const std::string& text, const StudyDefinition& definition);

StrategyResult run_strategy(const StrategyName& name, const StrategyContext& context);

struct SessionOptions {
  std::filesystem::path out_dir;  // holds evaluations.jsonl; empty = in-memory store only
  int threads = -1;               // < 0: the study's setting
  std::ostream* progress = nullptr;
  // How a run request is simulated and hashed; empty: the registered rigs over the study's configs.
  objectives::RunFunction run;
  objectives::ConfigHashFunction hash;
};

struct SessionResult {
  StudyDefinition definition;
  objectives::Study study;  // as the strategies saw it (synthetic measured values in a twin study)
  std::optional<TwinTruth> twin;
  // Twin studies: the misfit at the truth under the paper path's objective (the rigs' replicates) and
  // under the direct strategies' ([direct] replicates).
  std::optional<NoiseFloor> floor_paper, floor_direct;
  std::vector<StrategyResult> strategies;
  std::size_t store_records_loaded = 0;  // runs found in the journal when the session started
  std::size_t store_records_stale = 0;   // of another engine revision there, not reused
  std::size_t store_new_runs = 0;        // runs simulated by this session
  double wall_s = 0.0;
  int threads = 0;
};

SessionResult run_session(const StudyDefinition& definition, const std::vector<StrategyName>& strategies,
                          const SessionOptions& options);

}  // namespace demcal::optimizers
