#pragma once
// Runs the points of a designed experiment (a sweep, a path, a CCD) on one rig: each point is a set of
// parameter values by name with a number of replicates. Replicate seeds follow the study objective's
// rule (same study seed, rig index and replicate number), so a design point and an objective point
// with equal parameters share their runs; a point repeated in the design (CCD centre points) gets
// fresh seeds for each repeat, so that the repeats measure the seed noise as the study's did.
#include <string>
#include <vector>

#include "objectives/objective.hpp"
#include "optimizers/strategies/strategy_context.hpp"

namespace demcal::optimizers {

struct DesignPoint {
  objectives::ParameterMap values;  // by parameter name; applied at the parameters' config keys
  int replicates = 1;
};

// Runs every point's replicates (all points in one parallel batch) and summarises `observable`.
std::vector<objectives::ObservableStats> run_design(const StrategyContext& context, const std::string& rig,
                                                    const std::vector<DesignPoint>& points,
                                                    const std::string& observable);

// The number of rig runs `run_design` will request for these points (before deduplication).
std::size_t planned_runs(const std::vector<DesignPoint>& points);

}  // namespace demcal::optimizers
