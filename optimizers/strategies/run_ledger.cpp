#include "optimizers/strategies/run_ledger.hpp"

#include <chrono>
#include <stdexcept>

#include "optimizers/strategies/progress.hpp"

namespace demcal::optimizers {

RunLedger::RunLedger(std::shared_ptr<objectives::EvaluationStore> store, objectives::RunFunction run,
                     objectives::ConfigHashFunction hash, ProgressReporter* progress)
    : store_(std::move(store)), run_(std::move(run)), hash_(std::move(hash)), progress_(progress) {
  if (!store_) store_ = objectives::EvaluationStore::in_memory();
  if (!run_) throw std::invalid_argument("run ledger: no run function given");
  if (!hash_) hash_ = objectives::hash_rig_and_parameters;
}

objectives::RunKey RunLedger::key_for(const objectives::RunRequest& request) const {
  return {hash_(request), request.seed};
}

objectives::Observables RunLedger::run(const objectives::RunRequest& request) {
  const objectives::RunKey key = key_for(request);
  {
    std::lock_guard lock(mutex_);
    if (auto it = seen_.find(key); it != seen_.end()) return it->second.observables;
  }
  bool simulated = false;
  double wall_s = 0.0;
  objectives::Observables observables;
  if (auto record = store_->find(key)) {
    observables = record->observables;
    wall_s = record->wall_s;
  } else {
    const auto start = std::chrono::steady_clock::now();
    const auto outcome = store_->get_or_run(key, request, [&] { return run_(request); });
    observables = outcome.observables;
    simulated = outcome.simulated;
    // The store's own record of the time, so that a resumed study reports the same rig seconds.
    const auto record_after = store_->find(key);
    wall_s = record_after ? record_after->wall_s
                          : std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  std::size_t done = 0;
  {
    std::lock_guard lock(mutex_);
    // Two threads may have asked for the same key at once; only the first to finish counts it.
    if (!seen_.emplace(key, Entry{observables, wall_s}).second) return observables;
    ++per_rig_[request.rig];
    (simulated ? simulated_ : reused_) += 1;
    done = seen_.size();
  }
  if (progress_) progress_->record_run(simulated, wall_s, done);
  return observables;
}

objectives::RunFunction RunLedger::run_function() {
  return [this](const objectives::RunRequest& request) { return run(request); };
}

objectives::ObjectiveOptions RunLedger::objective_options(int threads) const {
  objectives::ObjectiveOptions options;
  options.threads = threads;
  options.config_hash = hash_;
  options.store = objectives::EvaluationStore::in_memory();  // the ledger keeps the persistent record
  return options;
}

std::size_t RunLedger::runs() const {
  std::lock_guard lock(mutex_);
  return seen_.size();
}

std::size_t RunLedger::simulated() const {
  std::lock_guard lock(mutex_);
  return simulated_;
}

std::size_t RunLedger::reused() const {
  std::lock_guard lock(mutex_);
  return reused_;
}

double RunLedger::rig_seconds() const {
  std::lock_guard lock(mutex_);
  double sum = 0.0;  // in key order, so that the sum does not depend on which thread finished first
  for (const auto& [key, entry] : seen_) sum += entry.wall_s;
  return sum;
}

std::map<std::string, std::size_t> RunLedger::runs_per_rig() const {
  std::lock_guard lock(mutex_);
  return per_rig_;
}

}  // namespace demcal::optimizers
