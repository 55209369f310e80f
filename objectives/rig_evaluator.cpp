#include "objectives/rig_evaluator.hpp"

#include <stdexcept>

#include "experiments/rig.hpp"

namespace demcal::objectives {

RigEvaluator::RigEvaluator(std::map<std::string, experiments::Config> base_configs)
    : configs_(std::make_shared<const std::map<std::string, experiments::Config>>(std::move(base_configs))) {}

experiments::Config RigEvaluator::resolve(const RunRequest& request) const {
  auto it = configs_->find(request.rig);
  if (it == configs_->end()) {
    std::string known;
    for (const auto& [id, cfg] : *configs_) {
      (void)cfg;
      known += (known.empty() ? "" : ", ") + id;
    }
    throw std::invalid_argument("no config for rig '" + request.rig +
                                "' (configured rigs: " + (known.empty() ? "none" : known) + ")");
  }
  experiments::Config cfg = it->second;
  for (const auto& [key, value] : request.parameters) cfg.set(key, value);
  return cfg;
}

Observables RigEvaluator::run(const RunRequest& request) const {
  const experiments::Config cfg = resolve(request);
  const experiments::RigFunction& rig = experiments::find_rig(experiments::rig_name(cfg));
  experiments::RunContext context;
  context.seed = request.seed;
  context.threads = 1;  // parallelism is across runs, not inside one
  return rig(cfg, context).observables;
}

RunFunction RigEvaluator::run_function() const {
  return [evaluator = *this](const RunRequest& request) { return evaluator.run(request); };
}

ConfigHashFunction RigEvaluator::hash_function() const {
  return [evaluator = *this](const RunRequest& request) { return evaluator.config_hash(request); };
}

ObjectiveOptions rig_objective_options(const RigEvaluator& evaluator, std::shared_ptr<EvaluationStore> store,
                                       int threads) {
  ObjectiveOptions options;
  options.store = std::move(store);
  options.config_hash = evaluator.hash_function();
  options.threads = threads;
  return options;
}

}  // namespace demcal::objectives
