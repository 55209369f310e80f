#pragma once
// The reference study's calibration path, step by step:
//  1. stem-steel parameters one at a time from single-factor sweeps (drop -> restitution, slide ->
//     static friction, roll -> rolling friction), each fitted by a polynomial and inverted at the
//     measured value; parameters not yet calibrated are held at 0, calibrated ones at their value;
//  2. stem-stem parameters by a steepest-ascent path (the study's Table 1), a rotatable central
//     composite design around the best step with the neighbours at the axial levels, a quadratic
//     response surface with its ANOVA, and the set of settings whose predicted response equals the
//     measured one (eq. 17); the member closest to the design centre is picked and the whole set
//     reported;
//  3. every rig run at the final parameters (verification), which gives the error comparable with the
//     direct strategies.
#include <cstddef>

#include "optimizers/strategies/strategy_context.hpp"
#include "optimizers/strategies/strategy_result.hpp"

namespace demcal::optimizers {

StrategyResult run_paper_strategy(const StrategyContext& context);

// Rig runs the path will request (exact, before any reuse).
std::size_t paper_planned_runs(const StudyDefinition& definition);

}  // namespace demcal::optimizers
