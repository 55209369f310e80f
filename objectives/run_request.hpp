#pragma once
// The one thing the objective layer needs from the experiments: "run one replicate of this rig with
// these parameter values and this seed". Injected as a std::function so that tests plug in analytic
// rigs and the real adapter (rig_evaluator.hpp) stays in one place.
#include <cstdint>
#include <functional>
#include <map>
#include <string>

#include "objectives/parameter_space.hpp"

namespace demcal::objectives {

using Observables = std::map<std::string, double>;  // NaN = not measurable in this run

struct RunRequest {
  std::string rig;          // rig id in the study
  ParameterMap parameters;  // config key -> value, applied to the rig's base config
  std::uint64_t seed = 0;
};

using RunFunction = std::function<Observables(const RunRequest&)>;

// Hash of the fully resolved rig config (base config with the parameters applied), seed excluded:
// two requests with equal hashes describe the same simulation up to the seed.
using ConfigHashFunction = std::function<std::uint64_t(const RunRequest&)>;

// Used when no config is available: FNV-1a over the rig id and the exact bits of every parameter value.
std::uint64_t hash_rig_and_parameters(const RunRequest& request);

}  // namespace demcal::objectives
