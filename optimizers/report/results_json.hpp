#pragma once
// DIR/results.json of a calibration session:
// {"study": {file, name, seed, seed_policy, twin}, "demcal": {version, git, build},
//  "store": {...}, "truth": {...} (twin studies), "strategies": [
//   {"strategy", "evaluations" (distinct rig runs the strategy needed), "wall_s", "parameters",
//    "uncertainty", "observables": {label: {"sim", "measured", "rel_error", "sim_std"}},
//    "parameter_error": {name: {"abs", "rel"}} (twin studies), "error", "rig_seconds",
//    "simulated_runs", "reused_runs", "runs_per_rig", "history", "identifiability", "warnings",
//    "stop_reason", "details", "paper" (paper strategy)}]}
// Undefined numbers (NaN) are written as null.
#include <filesystem>
#include <nlohmann/json.hpp>

#include "optimizers/strategies/study_session.hpp"

namespace demcal::optimizers {

nlohmann::ordered_json strategy_json(const StrategyResult& result, const SessionResult& session);
nlohmann::ordered_json results_json(const SessionResult& session);

// |x - truth| and |x - truth| / |truth| per free parameter; empty unless the session is a twin study.
nlohmann::ordered_json parameter_error_json(const StrategyResult& result, const SessionResult& session);

nlohmann::ordered_json paper_details_json(const PaperDetails& details);

void write_results_json(const SessionResult& session, const std::filesystem::path& dir);

}  // namespace demcal::optimizers
