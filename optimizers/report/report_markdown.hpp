#pragma once
// DIR/report.md of a calibration session, with its plots as files next to it: the comparison table
// (parameters, uncertainty, cost, error), the match of every measurement, the convergence plot, the
// paper path's sweeps, steepest ascent, design, ANOVA, response surface and solution set, the
// identifiability statement of each strategy with the observables that would fix what is missing, and a
// plain statement of which strategy won on what and at what cost.
#include <filesystem>
#include <string>

#include "optimizers/report/plots.hpp"
#include "optimizers/strategies/study_session.hpp"

namespace demcal::optimizers {

std::string report_markdown(const SessionResult& session, const std::filesystem::path& dir,
                            const PlotSettings& plots = {});

// Writes report.md (and the plots) to `dir`; returns the report's path.
std::filesystem::path write_report(const SessionResult& session, const std::filesystem::path& dir,
                                   const PlotSettings& plots = {});

// results.json and report.md together.
void write_session_outputs(const SessionResult& session, const std::filesystem::path& dir,
                           const PlotSettings& plots = {});

}  // namespace demcal::optimizers
