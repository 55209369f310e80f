#include "experiments/result_json.hpp"

#include <cmath>

#include "demcal/version.hpp"

namespace demcal::experiments {

namespace {
// nlohmann writes non-finite floats as null anyway; being explicit keeps the stored json values equal
// to what a reader of the file sees.
nlohmann::json number_or_null(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}
}  // namespace

nlohmann::json build_identity_json() {
  return {{"version", kVersion}, {"git", kGitDescribe}, {"build", kBuildType}};
}

nlohmann::json run_result_json(const std::string& rig_name, const ReplicateSummary& summary,
                               const Config& config, std::uint64_t seed, double wall_s) {
  nlohmann::json observables = nlohmann::json::object();
  for (const auto& [name, s] : summary.observables) {
    nlohmann::json values = nlohmann::json::array();
    for (const double v : s.values) values.push_back(number_or_null(v));
    observables[name] = {{"mean", number_or_null(s.mean)},
                         {"std", number_or_null(s.std)},
                         {"n", s.n},
                         {"invalid", s.invalid},
                         {"values", std::move(values)}};
  }
  return {{"rig", rig_name},
          {"observables", std::move(observables)},
          {"config", config.to_json()},
          {"seed", seed},
          {"wall_s", wall_s},
          {"demcal", build_identity_json()}};
}

}  // namespace demcal::experiments
