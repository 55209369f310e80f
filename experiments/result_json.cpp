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
  // What reproduces each replicate alone (its seed) and what the summary leaves out: its time series
  // (e.g. the screw's mass flow) and the rig's diagnostics (steps, time step, phases, warnings).
  nlohmann::json replicates = nlohmann::json::array();
  for (std::size_t i = 0; i < summary.replicates.size(); ++i) {
    const RigResult& r = summary.replicates[i];
    nlohmann::json series = nlohmann::json::object();
    for (const auto& [name, points] : r.series) {
      nlohmann::json t = nlohmann::json::array(), v = nlohmann::json::array();
      for (const auto& [time, value] : points) {
        t.push_back(number_or_null(time));
        v.push_back(number_or_null(value));
      }
      series[name] = {{"t", std::move(t)}, {"value", std::move(v)}};
    }
    replicates.push_back({{"index", i},
                          {"seed", i < summary.seeds.size() ? nlohmann::json(summary.seeds[i]) : nullptr},
                          {"series", std::move(series)},
                          {"info", r.info.is_null() ? nlohmann::json::object() : r.info}});
  }
  return {{"rig", rig_name},
          {"observables", std::move(observables)},
          {"replicates", std::move(replicates)},
          {"config", config.to_json()},
          {"seed", seed},
          {"wall_s", wall_s},
          {"demcal", build_identity_json()}};
}

}  // namespace demcal::experiments
