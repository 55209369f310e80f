#pragma once
// The report's plots: convergence of every strategy (error against rig runs), the paper path's sweeps
// with their fits, and its response surface (the response over the second and third design factors at
// the picked value of the first, with the target contour).
#include <filesystem>
#include <vector>

#include "optimizers/report/gnuplot.hpp"
#include "optimizers/strategies/study_session.hpp"

namespace demcal::optimizers {

struct PlotSettings {
  bool render = true;  // false: write scripts and data only
};

PlotOutput plot_convergence(const SessionResult& session, const std::filesystem::path& dir,
                            const PlotSettings& settings = {});
std::vector<PlotOutput> plot_sweeps(const PaperDetails& paper, const std::filesystem::path& dir,
                                    const PlotSettings& settings = {});
// Needs at least two design factors; returns an output with rendered = false and a message otherwise.
PlotOutput plot_response_surface(const PaperDetails& paper, const std::filesystem::path& dir,
                                 const PlotSettings& settings = {});

}  // namespace demcal::optimizers
