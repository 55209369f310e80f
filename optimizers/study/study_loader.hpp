#pragma once
// Reads a study file (TOML) into a StudyDefinition. Every error is an experiments::ConfigError naming
// the file, the key and, where the value is written in the file, its line; keys that nothing reads
// (misspellings) are errors too.
//
//   name = "paper"                        # default: the file's stem
//   seed = 1                              # base of every replicate seed
//   seed_policy = "crn"                   # or "independent"
//   threads = 0                           # concurrent rig runs (<= 0: all cores)
//   strategies = ["paper", "nlopt:LN_BOBYQA", "ceres"]   # what `demcal compare` runs by default
//   [budgets]      max_rig_runs            # per direct strategy, 0 = no limit
//   [rigs.<id>]    config (path relative to the study file), replicates, parameters = [names the rig
//                  depends on], set = ["key=value", ...]
//   [[parameters]] name, key, bounds = [lower, upper], fixed
//   [[measurements]] rig, observable, value, spread | cv, error ("relative" | "standardised" |
//                  "absolute"), weight
//   [paper]        verify; [[paper.sweeps]] parameter, rig, observable, range = [from, to], step,
//                  degree, replicates, hold = {name = value}, uncalibrated_value;
//                  [paper.sweep_defaults] degree, replicates, uncalibrated_value, hold (every sweep);
//                  [paper.steepest_ascent] rig, observable, parameters, start, step, steps, replicates;
//                  [paper.ccd] centre_points, alpha, replicates, model, grid_points
//   [direct]       start = "physics" | "centre" (where NLopt and Ceres start; default physics: the
//                  closed-form inverses of the measurements, physics_start.hpp), replicates = {rig = n}
//                  (replicates per point for the direct strategies only)
//   [nlopt]        algorithm, local_algorithm, max_evaluations, max_rig_runs, xtol_abs, xtol_rel,
//                  ftol_abs, ftol_rel, initial_step, stopval (stop once the error is below it),
//                  population, random_seed, local_uncertainty, fd_step,
//                  start = "physics" | "centre" | {name = value} (values replace the start's)
//   [ceres]        max_iterations, max_rig_runs, fd_step, fd_scheme, trust_region,
//                  function_tolerance, gradient_tolerance, parameter_tolerance,
//                  start = "physics" | "centre" | {name = value}
//   [truth]        name = value for every free parameter: makes the study a twin study
//   [twin]         seed, noise_scale
//
// Without [[paper.sweeps]] the paper path sweeps the stem-steel parameters as the study did: restitution
// on rig "drop" over 0.1..0.9, static friction on "slide" over 0.1..0.9 (steps 0.1), rolling friction on
// "roll" over 0.05..0.15 (step 0.01), 15 replicates each; the steepest ascent defaults to the study's
// Table 1 path over the stem-stem parameters on rig "repose".
#include <filesystem>
#include <string>
#include <string_view>

#include "experiments/config.hpp"
#include "optimizers/study/study_definition.hpp"

namespace demcal::optimizers {

struct StudyLoadOptions {
  // false: rig config paths are resolved but not read (rig_configs stays empty), for tools that only
  // need the study's own content.
  bool load_rig_configs = true;
};

StudyDefinition load_study(const std::filesystem::path& file, const StudyLoadOptions& options = {});

// `directory` resolves the rig config paths.
StudyDefinition parse_study(const experiments::Config& cfg, const std::filesystem::path& file,
                            const std::filesystem::path& directory, const StudyLoadOptions& options = {});

}  // namespace demcal::optimizers
