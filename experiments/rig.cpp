#include "experiments/rig.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <mutex>
#include <stdexcept>

#include "experiments/parallel_for.hpp"
#include "experiments/rigs/builtin_rigs.hpp"
#include "experiments/seeds.hpp"

namespace demcal::experiments {

namespace {
struct Registry {
  std::mutex mutex;
  std::map<std::string, RigFunction> rigs;
};

Registry& registry() {
  static Registry r;
  return r;
}
// The rigs shipped with demcal register on first lookup: static registration objects inside a static
// library would be dropped by the linker.
void ensure_builtin_rigs() {
  static std::once_flag once;
  std::call_once(once, [] { register_builtin_rigs(); });
}

}  // namespace

void register_rig(const std::string& name, RigFunction f) {
  if (name.empty()) throw std::invalid_argument("register_rig: empty rig name");
  if (!f) throw std::invalid_argument("register_rig: rig '" + name + "' has no function");
  Registry& r = registry();
  std::lock_guard lock(r.mutex);
  if (!r.rigs.emplace(name, std::move(f)).second)
    throw std::invalid_argument("register_rig: rig '" + name + "' is registered twice");
}

const RigFunction& find_rig(const std::string& name) {
  ensure_builtin_rigs();
  Registry& r = registry();
  std::lock_guard lock(r.mutex);
  const auto it = r.rigs.find(name);
  if (it != r.rigs.end()) return it->second;  // map nodes are stable, so the reference stays valid
  std::string known;
  for (const auto& [n, f] : r.rigs) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown rig '" + name + "' (known rigs: " + (known.empty() ? "none" : known) +
                              ")");
}

std::vector<std::string> rig_names() {
  ensure_builtin_rigs();
  Registry& r = registry();
  std::lock_guard lock(r.mutex);
  std::vector<std::string> names;
  for (const auto& [n, f] : r.rigs) names.push_back(n);
  return names;
}

std::string rig_name(const Config& cfg) {
  if (cfg.has("rig_type")) return cfg.get_string("rig_type");
  if (!cfg.has("rig"))
    throw ConfigError(cfg.origin() +
                      ": missing key 'rig' (expected the rig name: rig = \"drop\", or name = "
                      "\"drop\" in a [rig] table)");
  const std::vector<std::string> tables = cfg.subtable_keys("");
  if (std::find(tables.begin(), tables.end(), "rig") != tables.end()) return cfg.get_string("rig.name");
  return cfg.get_string("rig");
}

std::map<std::string, ObservableSummary> summarise(const std::vector<RigResult>& replicates) {
  std::map<std::string, ObservableSummary> summary;
  for (const RigResult& r : replicates)
    for (const auto& [name, v] : r.observables) summary[name];
  for (auto& [name, s] : summary) {
    for (const RigResult& r : replicates) {
      const auto it = r.observables.find(name);
      s.values.push_back(it != r.observables.end() ? it->second : std::numeric_limits<double>::quiet_NaN());
    }
    double sum = 0;
    for (const double v : s.values) {
      if (std::isfinite(v)) {
        sum += v;
        ++s.n;
      } else {
        ++s.invalid;
      }
    }
    const double nan = std::numeric_limits<double>::quiet_NaN();
    s.mean = s.n > 0 ? sum / s.n : nan;
    // Two passes: the one-pass formula loses digits when the spread is small against the mean.
    double squares = 0;
    for (const double v : s.values)
      if (std::isfinite(v)) squares += (v - s.mean) * (v - s.mean);
    s.std = s.n > 1 ? std::sqrt(squares / (s.n - 1)) : nan;
  }
  return summary;
}

ReplicateSummary run_replicates(const Config& cfg, std::uint64_t seed, int replicates, int threads,
                                const ProgressCallback& progress, const std::string& vtk_dir) {
  if (replicates < 1)
    throw std::invalid_argument("run_replicates: replicates must be at least 1, got " +
                                std::to_string(replicates));
  // The rig name is read on a private copy, so the per-replicate copies carry that key as used.
  Config base = cfg;
  const RigFunction& rig = find_rig(rig_name(base));

  ReplicateSummary summary;
  summary.seeds.resize(replicates);
  for (int i = 0; i < replicates; ++i) summary.seeds[i] = derive_seed(seed, static_cast<std::uint64_t>(i));
  summary.replicates.resize(replicates);
  std::mutex progress_mutex;
  int done = 0;
  // Each slot is written by exactly one job, so the gathered order is the replicate order whatever
  // the thread count. Progress is reported after every replicate, failed or not; a failure (of the
  // rig, else of the callback) surfaces as that replicate's error.
  parallel_for(static_cast<std::size_t>(replicates), threads, [&](std::size_t i) {
    std::exception_ptr error;
    try {
      // Its own copy: reading a config records the keys read, under a lock each run would contend for.
      const Config copy = base;  // NOLINT(performance-unnecessary-copy-initialization)
      RunContext context;
      context.seed = summary.seeds[i];
      context.threads = 1;
      if (!vtk_dir.empty()) context.vtk_dir = vtk_dir + "/replicate-" + std::to_string(i);
      summary.replicates[i] = rig(copy, context);
    } catch (...) {
      error = std::current_exception();
    }
    if (progress) {
      std::lock_guard lock(progress_mutex);
      try {
        progress(++done, replicates);
      } catch (...) {
        if (!error) error = std::current_exception();
      }
    }
    if (error) std::rethrow_exception(error);
  });
  summary.observables = summarise(summary.replicates);
  return summary;
}

}  // namespace demcal::experiments
