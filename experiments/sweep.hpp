#pragma once
// Single-factor sweep: one config key set to each of a list of values, the rig run with the same
// replicate seeds at every value (common random numbers), one observable summarised per value.
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "experiments/config.hpp"
#include "experiments/rig.hpp"

namespace demcal::experiments {

// A value list: comma-separated numbers ("0.1,0.2,0.5") or an inclusive range "start:stop:step"
// (stop is included when it lies on the grid within 1e-9 of a step; values are rounded to the grid so
// that 0.1:0.9:0.1 gives 0.3, not 0.30000000000000004). Throws std::invalid_argument naming `key` and
// what was expected.
std::vector<double> parse_sweep_values(const std::string& list, const std::string& key);

// The rig's main observable (drop: rebound_height_mm, slide: sliding_angle_deg, roll:
// rolling_distance_mm, repose: repose_angle_deg, screw: mass_flow_kg_s); empty for other rigs.
std::string main_observable(const std::string& rig);

struct SweepSettings {
  std::string key;             // dotted config key, e.g. "contact.stem-steel.restitution"
  std::vector<double> values;  // in run order
  std::string observable;      // empty: main_observable(rig), else the first observable of the rig
  std::uint64_t seed = 1;
  int replicates = 1;
  int threads = 0;  // runs at once (<= 0: all cores)
};

struct SweepPoint {
  double value = 0;
  ObservableSummary summary;  // the swept observable
  double cpu_s = 0;           // CPU time of the point's runs, summed over its replicates
};

struct SweepResult {
  std::string rig, key, observable;
  std::vector<SweepPoint> points;        // in the order of SweepSettings::values
  std::vector<std::uint64_t> seeds;      // seeds[i] of replicate i, the same at every point
  std::vector<std::string> observables;  // every observable the rig reported
  Config config;                         // the config as run, the swept key at the first value
  double wall_s = 0;
};

// Called after each finished run (serialised): runs done, runs in all.
using SweepProgress = std::function<void(int done, int total)>;

// Checks before running: at least one value, replicates >= 1, `key` present in `cfg` as a number
// (ConfigError naming the key and the config otherwise; add a missing key with Config::set first).
// Runs every (value, replicate) pair on a pool of `threads` workers, replicate i with seed
// derive_seed(seed, i). An observable the rig does not report is an error naming the ones it does.
SweepResult run_sweep(const Config& cfg, const SweepSettings& settings, const SweepProgress& progress = {});

// {"rig", "key", "observable", "values", "points": [{"value", "mean", "std", "n", "invalid", "values",
//  "cpu_s"}], "seeds", "observables", "config", "wall_s", "demcal"}; undefined numbers as null.
nlohmann::json sweep_json(const SweepResult& result);

}  // namespace demcal::experiments
