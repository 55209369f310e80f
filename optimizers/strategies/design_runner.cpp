#include "optimizers/strategies/design_runner.hpp"

#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>

#include "experiments/parallel_for.hpp"
#include "experiments/seeds.hpp"

namespace demcal::optimizers {

namespace {

// Stream offset of the seeds of a repeated design point; far above the objective's rig streams.
constexpr std::uint64_t kRepeatStream = 0x5eed000000ull;

// Parameter values -> config keys, keeping only the keys the rig depends on.
objectives::ParameterMap config_values(const objectives::Study& study, const objectives::StudyRig& rig,
                                       const objectives::ParameterMap& named) {
  objectives::ParameterMap out;
  for (const auto& [name, value] : named) {
    const std::string& key = study.space.parameter(name).key;
    bool used = rig.parameter_keys.empty();
    for (const auto& k : rig.parameter_keys) used = used || k == key;
    if (used) out[key] = value;
  }
  return out;
}

}  // namespace

std::size_t planned_runs(const std::vector<DesignPoint>& points) {
  std::size_t n = 0;
  for (const auto& p : points) n += static_cast<std::size_t>(p.replicates);
  return n;
}

std::vector<objectives::ObservableStats> run_design(const StrategyContext& context, const std::string& rig_id,
                                                    const std::vector<DesignPoint>& points,
                                                    const std::string& observable) {
  const auto& study = context.study;
  const std::size_t rig_index = context.definition.rig_index(rig_id);
  const auto& rig = study.rigs.at(rig_index);

  std::vector<objectives::RunRequest> jobs;
  std::map<objectives::RunKey, std::size_t> job_of_key;
  std::vector<std::vector<std::size_t>> jobs_of_point(points.size());
  std::map<objectives::ParameterMap, int> repeats;
  for (std::size_t p = 0; p < points.size(); ++p) {
    if (points[p].replicates < 1 || points[p].replicates > 999)
      throw std::invalid_argument("design on rig '" + rig_id + "': replicates must be in [1, 999]");
    const objectives::ParameterMap values = config_values(study, rig, points[p].values);
    const int repeat = repeats[values]++;
    std::uint64_t base = study.seed;
    if (repeat > 0) base = experiments::derive_seed(base, kRepeatStream + static_cast<std::uint64_t>(repeat));
    if (study.seed_policy == objectives::SeedPolicy::independent)
      base = experiments::derive_seed(base, objectives::hash_rig_and_parameters({"", values, 0}));
    for (int i = 0; i < points[p].replicates; ++i) {
      const std::uint64_t stream =
          static_cast<std::uint64_t>(rig_index) * 1000u + static_cast<std::uint64_t>(i);
      objectives::RunRequest request{rig_id, values, experiments::derive_seed(base, stream)};
      const auto key = context.ledger.key_for(request);
      auto [it, inserted] = job_of_key.emplace(key, jobs.size());
      if (inserted) jobs.push_back(std::move(request));
      jobs_of_point[p].push_back(it->second);
    }
  }

  std::vector<objectives::Observables> results(jobs.size());
  experiments::parallel_for(jobs.size(), context.threads, [&](std::size_t j) {
    try {
      results[j] = context.ledger.run(jobs[j]);
    } catch (const std::exception& e) {
      throw std::runtime_error("rig '" + rig_id + "' (seed " + std::to_string(jobs[j].seed) +
                               ") failed: " + e.what());
    }
  });

  std::vector<objectives::ObservableStats> stats;
  for (std::size_t p = 0; p < points.size(); ++p) {
    std::vector<double> values;
    for (auto j : jobs_of_point[p]) {
      const auto it = results[j].find(observable);
      if (it == results[j].end()) {
        std::string known;
        for (const auto& [name, v] : results[j]) known += (known.empty() ? "" : ", ") + name;
        throw std::runtime_error("rig '" + rig_id + "' returned no observable '" + observable +
                                 "' (it returned: " + (known.empty() ? "none" : known) + ")");
      }
      values.push_back(it->second);
    }
    stats.push_back(objectives::summarise_values(std::move(values)));
  }
  return stats;
}

}  // namespace demcal::optimizers
