#pragma once
// The objective's connection to the experiments layer: a RunRequest becomes the rig's base config with
// the parameter values set at their config keys, run once by the registered rig with the request's seed.
// The store key is the hash of that resolved config, so any change to a rig file (not only to the
// calibrated parameters) invalidates the runs made with the old file.
#include <cstdint>
#include <map>
#include <memory>
#include <string>

#include "experiments/config.hpp"
#include "objectives/objective.hpp"
#include "objectives/run_request.hpp"

namespace demcal::objectives {

class RigEvaluator {
 public:
  // rig id in the study -> base config of that rig (its `rig` key names the registered rig).
  explicit RigEvaluator(std::map<std::string, experiments::Config> base_configs);

  // Throws std::invalid_argument naming an unknown rig id.
  experiments::Config resolve(const RunRequest& request) const;
  std::uint64_t config_hash(const RunRequest& request) const { return resolve(request).hash(); }
  // Single-threaded run of one replicate; the rig's series and info are not kept.
  Observables run(const RunRequest& request) const;

  // Function objects sharing this evaluator's configs, for StudyObjective.
  RunFunction run_function() const;
  ConfigHashFunction hash_function() const;

 private:
  std::shared_ptr<const std::map<std::string, experiments::Config>> configs_;
};

// Options with the evaluator's config hash and the given store filled in.
ObjectiveOptions rig_objective_options(const RigEvaluator& evaluator, std::shared_ptr<EvaluationStore> store,
                                       int threads = 0);

}  // namespace demcal::objectives
