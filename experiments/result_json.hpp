#pragma once
// The JSON record of one `run_replicates` call, as written to result files:
// {"rig", "observables": {name: {"mean", "std", "n", "invalid", "values"}},
//  "replicates": [{"index", "seed", "series": {name: {"t": [...], "value": [...]}}, "info": {...}}],
//  "config", "seed", "wall_s", "demcal": {"version", "git", "build"}}. NaN values (and the undefined
// mean/std of too few valid replicates) are written as null.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "experiments/config.hpp"
#include "experiments/rig.hpp"

namespace demcal::experiments {

nlohmann::json run_result_json(const std::string& rig_name, const ReplicateSummary& summary,
                               const Config& config, std::uint64_t seed, double wall_s);

// {"version", "git", "build"} of this build.
nlohmann::json build_identity_json();

}  // namespace demcal::experiments
