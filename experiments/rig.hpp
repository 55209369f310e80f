#pragma once
// A rig is a driver that builds a DEM scene from a config, runs it and measures observables the way the
// bench does. Rigs register by name; `run_replicates` runs independent replicates of one config.
#include <cstdint>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "experiments/config.hpp"

namespace demcal::experiments {

struct RigResult {
  std::map<std::string, double> observables;  // scalar observables, NaN = not measurable in this run
  // Time series (e.g. mass flow), name -> (t, value) pairs.
  std::map<std::string, std::vector<std::pair<double, double>>> series;
  nlohmann::json info;  // free-form diagnostics (steps, time step, member count, warnings)
};

struct RunContext {
  std::uint64_t seed = 0;
  int threads = 1;                                // engine threads inside this one run
  std::string vtk_dir;                            // empty = no snapshots
  std::function<void(double fraction)> progress;  // may be empty
};

// A rig must be a pure function of (config, context.seed): replicates run concurrently on copies of
// one config, and results must not depend on which thread ran them. Rigs should call
// cfg.require_all_used() once they have read their settings, so misspelt keys are errors.
using RigFunction = std::function<RigResult(const Config&, const RunContext&)>;

// Throws std::invalid_argument for an empty name, an empty function or a name registered twice.
void register_rig(const std::string& name, RigFunction f);
const RigFunction& find_rig(const std::string& name);  // throws naming the unknown rig and the known ones
std::vector<std::string> rig_names();                  // sorted

// Registers at static-initialisation time: `static const RigRegistration reg{"drop", run_drop};`.
// A registration in a static library is only linked in when something references its object file.
struct RigRegistration {
  RigRegistration(const std::string& name, RigFunction f) { register_rig(name, std::move(f)); }
};

// The rig a config asks for: `rig = "drop"` at top level, or `name` in a [rig] table
// ([rig] name = "drop" ...). Marks the key as used.
// The rig a config names: top-level `rig_type = "drop"` (or `rig = "drop"`, or `name` in a [rig] table).
std::string rig_name(const Config& cfg);

struct ObservableSummary {
  double mean = 0, std = 0;    // over valid values; mean NaN if n = 0, sample std (n - 1) NaN if n < 2
  int n = 0, invalid = 0;      // valid (finite) values and the rest (NaN, infinite or not reported)
  std::vector<double> values;  // in replicate order, NaN kept
};

struct ReplicateSummary {
  std::map<std::string, ObservableSummary> observables;
  std::vector<RigResult> replicates;
  std::vector<std::uint64_t> seeds;  // seeds[i] = derive_seed(seed, i)
};

// Called after each finished replicate, serialised (never concurrently), from a worker thread.
using ProgressCallback = std::function<void(int done, int total)>;

// Rig name from the config (see rig_name). Replicate i runs single-threaded on its own copy of `cfg`
// with seed derive_seed(seed, i); `threads` replicates run at once (<= 0: all available cores). The
// summary is gathered in replicate order, so it does not depend on `threads`. The first failing
// replicate's exception (lowest index) is rethrown once all have finished.
// With a non-empty `vtk_dir`, replicate i writes its snapshots to vtk_dir/replicate-<i>.
ReplicateSummary run_replicates(const Config& cfg, std::uint64_t seed, int replicates, int threads,
                                const ProgressCallback& progress = {}, const std::string& vtk_dir = "");

// Per-observable statistics over replicate results (an observable missing from some replicates counts
// as invalid there).
std::map<std::string, ObservableSummary> summarise(const std::vector<RigResult>& replicates);

}  // namespace demcal::experiments
