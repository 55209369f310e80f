#include "objectives/objective.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>

#include "experiments/parallel_for.hpp"
#include "experiments/seeds.hpp"

namespace demcal::objectives {

namespace {

constexpr int kMaxReplicates = 999;  // replicate streams of rig r are r*1000 + i

std::string known_names(const std::map<std::string, ObservableStats>& m) {
  std::string out;
  for (const auto& [name, stats] : m) {
    (void)stats;
    out += (out.empty() ? "" : ", ") + name;
  }
  return out.empty() ? "none" : out;
}

}  // namespace

ObservableStats summarise_values(std::vector<double> values) {
  ObservableStats s;
  double sum = 0.0;
  for (double v : values) {
    if (std::isfinite(v)) {
      ++s.n;
      sum += v;
    } else {
      ++s.invalid;
    }
  }
  s.mean = s.n > 0 ? sum / s.n : std::numeric_limits<double>::quiet_NaN();
  double squares = 0.0;
  for (double v : values)
    if (std::isfinite(v)) squares += (v - s.mean) * (v - s.mean);
  s.std = s.n > 1 ? std::sqrt(squares / (s.n - 1)) : std::numeric_limits<double>::quiet_NaN();
  s.values = std::move(values);
  return s;
}

std::string to_string(SeedPolicy policy) {
  return policy == SeedPolicy::common_random_numbers ? "common_random_numbers" : "independent";
}

SeedPolicy parse_seed_policy(const std::string& text) {
  if (text == "crn" || text == "common" || text == "common_random_numbers")
    return SeedPolicy::common_random_numbers;
  if (text == "independent") return SeedPolicy::independent;
  throw std::invalid_argument("unknown seed policy '" + text +
                              "' (expected common_random_numbers (crn) or independent)");
}

StudyObjective::StudyObjective(Study study, RunFunction run, ObjectiveOptions options)
    : study_(std::move(study)), run_(std::move(run)), options_(std::move(options)), store_(options_.store) {
  if (!run_) throw std::invalid_argument("study objective: no run function given");
  if (!store_) store_ = EvaluationStore::in_memory();
  if (!options_.config_hash) options_.config_hash = hash_rig_and_parameters;
  if (!std::isfinite(options_.unmeasurable_residual))
    throw std::invalid_argument("study objective: unmeasurable_residual must be finite");

  std::set<std::string> config_keys;
  for (const auto& p : study_.space.parameters()) config_keys.insert(p.key);
  std::set<std::string> rig_ids;
  for (const auto& rig : study_.rigs) {
    if (rig.id.empty()) throw std::invalid_argument("study objective: a rig has an empty id");
    if (!rig_ids.insert(rig.id).second)
      throw std::invalid_argument("study objective: rig '" + rig.id + "' listed twice");
    if (rig.replicates < 1 || rig.replicates > kMaxReplicates)
      throw std::invalid_argument("rig '" + rig.id + "': replicates must be in [1, " +
                                  std::to_string(kMaxReplicates) + "], got " +
                                  std::to_string(rig.replicates));
    for (const auto& key : rig.parameter_keys)
      if (!config_keys.count(key))
        throw std::invalid_argument("rig '" + rig.id + "': parameter key '" + key +
                                    "' is not the config key of any parameter");
  }
  if (study_.measurements.empty()) throw std::invalid_argument("study objective: no measurements");
  for (const auto& m : study_.measurements) {
    check_measurement(m);
    if (!rig_ids.count(m.rig))
      throw std::invalid_argument("measurement '" + m.label() + "': rig '" + m.rig +
                                  "' is not a rig of the study");
  }
}

std::uint64_t StudyObjective::replicate_seed(std::size_t rig_index, int replicate,
                                             const Eigen::VectorXd& x) const {
  const std::uint64_t stream =
      static_cast<std::uint64_t>(rig_index) * 1000u + static_cast<std::uint64_t>(replicate);
  std::uint64_t base = study_.seed;
  if (study_.seed_policy == SeedPolicy::independent)
    base = experiments::derive_seed(base, hash_rig_and_parameters({"", study_.space.config_values(x), 0}));
  return experiments::derive_seed(base, stream);
}

std::vector<RunRequest> StudyObjective::runs_for(const Eigen::VectorXd& x) const {
  const ParameterMap all = study_.space.config_values(x);
  std::vector<RunRequest> runs;
  for (std::size_t r = 0; r < study_.rigs.size(); ++r) {
    const auto& rig = study_.rigs[r];
    ParameterMap used = all;
    if (!rig.parameter_keys.empty()) {
      used.clear();
      for (const auto& key : rig.parameter_keys) used[key] = all.at(key);
    }
    for (int i = 0; i < rig.replicates; ++i) runs.push_back({rig.id, used, replicate_seed(r, i, x)});
  }
  return runs;
}

RunKey StudyObjective::key_for(const RunRequest& request) const {
  return {options_.config_hash(request), request.seed};
}

Evaluation StudyObjective::gather(const Eigen::VectorXd& x,
                                  const std::vector<const Observables*>& results) const {
  Evaluation e;
  e.x = x;
  e.parameters = study_.space.named(x);
  std::size_t run = 0;
  for (const auto& rig : study_.rigs) {
    // Names from every replicate; a replicate that lacks a name counts as not measurable for it.
    std::set<std::string> names;
    for (int i = 0; i < rig.replicates; ++i)
      for (const auto& [name, value] : *results[run + i]) {
        (void)value;
        names.insert(name);
      }
    auto& stats = e.observables[rig.id];
    for (const auto& name : names) {
      std::vector<double> values;
      for (int i = 0; i < rig.replicates; ++i) {
        const auto& obs = *results[run + i];
        auto it = obs.find(name);
        values.push_back(it == obs.end() ? std::numeric_limits<double>::quiet_NaN() : it->second);
      }
      stats[name] = summarise_values(std::move(values));
    }
    run += static_cast<std::size_t>(rig.replicates);
  }

  const auto m = static_cast<Eigen::Index>(study_.measurements.size());
  e.simulated.resize(m);
  e.residuals.resize(m);
  for (Eigen::Index k = 0; k < m; ++k) {
    const auto& meas = study_.measurements[static_cast<std::size_t>(k)];
    const auto& stats = e.observables.at(meas.rig);
    auto it = stats.find(meas.observable);
    if (it == stats.end())
      throw std::runtime_error("measurement '" + meas.label() + "': rig '" + meas.rig +
                               "' returned no observable '" + meas.observable +
                               "' (it returned: " + known_names(stats) + ")");
    e.simulated[k] = it->second.mean;
    e.residuals[k] = std::isnan(it->second.mean) ? options_.unmeasurable_residual * std::sqrt(meas.weight)
                                                 : residual(meas, it->second.mean);
  }
  e.scalar = e.residuals.squaredNorm();
  return e;
}

Evaluation StudyObjective::evaluate(const Eigen::VectorXd& x) { return batch({x}).front(); }

std::size_t StudyObjective::new_runs_for(const std::vector<Eigen::VectorXd>& points) const {
  std::set<RunKey> missing;
  for (const auto& x : points)
    for (const auto& request : runs_for(x)) {
      const RunKey key = key_for(request);
      if (!store_->find(key)) missing.insert(key);
    }
  return missing.size();
}

std::vector<Evaluation> StudyObjective::batch(const std::vector<Eigen::VectorXd>& points) {
  for (const auto& x : points) study_.space.check_inside(x);

  // One flat list of distinct runs over all points; a run shared by several points is made once.
  std::vector<RunRequest> jobs;
  std::vector<RunKey> job_keys;
  std::map<RunKey, std::size_t> job_of_key;
  std::vector<std::vector<std::size_t>> jobs_of_point(points.size());
  for (std::size_t p = 0; p < points.size(); ++p) {
    for (auto& request : runs_for(points[p])) {
      const RunKey key = key_for(request);
      auto [it, inserted] = job_of_key.emplace(key, jobs.size());
      if (inserted) {
        jobs.push_back(std::move(request));
        job_keys.push_back(key);
      }
      jobs_of_point[p].push_back(it->second);
    }
  }

  std::vector<EvaluationStore::Outcome> outcomes(jobs.size());
  experiments::parallel_for(jobs.size(), options_.threads, [&](std::size_t j) {
    const RunRequest& request = jobs[j];
    try {
      outcomes[j] = store_->get_or_run(job_keys[j], request, [&] { return run_(request); });
    } catch (const std::exception& e) {
      throw std::runtime_error("rig '" + request.rig + "' (seed " + std::to_string(request.seed) +
                               ") failed: " + e.what());
    }
  });

  std::vector<Evaluation> evaluations;
  std::vector<bool> credited(jobs.size(), false);
  for (std::size_t p = 0; p < points.size(); ++p) {
    std::vector<const Observables*> results;
    std::size_t new_runs = 0;
    for (auto j : jobs_of_point[p]) {
      results.push_back(&outcomes[j].observables);
      if (outcomes[j].simulated && !credited[j]) {
        credited[j] = true;
        ++new_runs;
      }
    }
    Evaluation e = gather(points[p], results);
    e.runs = results.size();
    e.new_runs = new_runs;
    ++evaluations_;
    rig_runs_ += new_runs;
    history_.push_back({rig_runs_, e.scalar, e.x});
    evaluations.push_back(std::move(e));
  }
  return evaluations;
}

}  // namespace demcal::objectives
