#pragma once
// The rig runs one strategy asks for. Every run goes through the study's shared, journaled evaluation
// store (so an interrupted study resumes without repeating finished runs), while the ledger counts the
// distinct runs this strategy needed. That count is the strategy's cost: it is the same on a fresh
// study and on a resumed one, and it does not depend on which other strategy happened to make a run
// first.
#include <cstddef>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "objectives/evaluation_store.hpp"
#include "objectives/objective.hpp"
#include "objectives/run_request.hpp"

namespace demcal::optimizers {

class ProgressReporter;

class RunLedger {
 public:
  // `run` simulates one replicate; `hash` gives the config hash of a request (seed excluded).
  RunLedger(std::shared_ptr<objectives::EvaluationStore> store, objectives::RunFunction run,
            objectives::ConfigHashFunction hash, ProgressReporter* progress = nullptr);

  RunLedger(const RunLedger&) = delete;
  RunLedger& operator=(const RunLedger&) = delete;

  // Thread-safe; a run already made for this ledger is returned without counting it again.
  objectives::Observables run(const objectives::RunRequest& request);
  objectives::RunFunction run_function();  // refers to this ledger, which must outlive it
  objectives::RunKey key_for(const objectives::RunRequest& request) const;

  // Objective options that send every run through this ledger.
  objectives::ObjectiveOptions objective_options(int threads) const;

  std::size_t runs() const;       // distinct runs requested
  std::size_t simulated() const;  // of which this process simulated
  std::size_t reused() const;     // of which were found in the store
  double rig_seconds() const;     // summed wall time of the runs as recorded when they were made
  std::map<std::string, std::size_t> runs_per_rig() const;

 private:
  std::shared_ptr<objectives::EvaluationStore> store_;
  objectives::RunFunction run_;
  objectives::ConfigHashFunction hash_;
  ProgressReporter* progress_;
  mutable std::mutex mutex_;
  struct Entry {
    objectives::Observables observables;
    double wall_s = 0.0;
  };
  std::map<objectives::RunKey, Entry> seen_;
  std::map<std::string, std::size_t> per_rig_;
  std::size_t simulated_ = 0;
  std::size_t reused_ = 0;
};

}  // namespace demcal::optimizers
