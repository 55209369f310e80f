#pragma once
// Everything a calibration study file says: the rigs and their configs, the bench measurements, the
// parameters to calibrate, the settings of each strategy, budgets and, for a twin study, the true
// parameter values from which synthetic measurements are made.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "experiments/config.hpp"
#include "objectives/objective.hpp"
#include "optimizers/direct/ceres_fit.hpp"
#include "optimizers/direct/nlopt_minimizer.hpp"
#include "optimizers/doe/model_terms.hpp"

namespace demcal::optimizers {

struct RigSpec {
  std::string id;
  std::filesystem::path config_file;    // resolved against the study file's directory
  std::vector<std::string> overrides;   // "key=value", applied in order like --set
  std::vector<std::string> parameters;  // names of the parameters the rig depends on; empty = all
};

// One single-factor sweep of the paper path: `parameter` from `from` to `to` in steps of `step` on
// `rig`, the response `observable` fitted by a polynomial and inverted at the measured value.
struct SweepSettings {
  std::string parameter;
  std::string rig;
  std::string observable;
  double from = 0.0;
  double to = 0.0;
  double step = 0.0;
  int degree = 2;
  int replicates = 15;  // the study ran 15 per sweep point
  // Values of other parameters during this sweep. Parameters of earlier sweeps default to their
  // calibrated value and those of later sweeps to `uncalibrated_value` (the study set them to 0).
  std::map<std::string, double> hold;
  double uncalibrated_value = 0.0;
};

struct SteepestAscentSettings {
  std::string rig;
  std::string observable;
  std::vector<std::string> parameters;  // the path's factors, in order
  std::vector<double> start;
  std::vector<double> step;
  int steps = 6;
  int replicates = 1;
};

struct CcdSettings {
  int centre_points = 6;
  std::optional<double> alpha;  // axial distance; default: rotatable (2^k)^(1/4)
  int replicates = 1;           // rig replicates averaged into each design run
  ModelKind model = ModelKind::quadratic;
  int grid_points = 21;  // per factor, for the target solution set
};

struct PaperSettings {
  std::vector<SweepSettings> sweeps;
  SteepestAscentSettings steepest_ascent;
  CcdSettings ccd;
  bool verify = true;  // run every rig at the final pick
};

// Where the direct strategies start: the closed-form inverses of the single-piece rigs and the repose
// angle (physics_start.hpp), or the centre of the parameter box.
enum class StartKind { physics, centre };

// [direct]: settings shared by the NLopt and Ceres strategies.
struct DirectSettings {
  StartKind start = StartKind::physics;
  // Rig id -> replicates per point for the direct strategies only (the paper path and a twin's truth
  // runs keep [rigs.<id>] replicates). With common random numbers a replicate of the roll rig, and of
  // the slide rig at most frictions, repeats the first one to the last digit, so more of them add cost
  // and no information.
  std::map<std::string, int> replicates;
};

struct NloptSettings {
  NloptOptions options;                   // options.x0 is filled by the strategy from the two below
  std::optional<StartKind> start;         // overrides [direct] start
  objectives::ParameterMap start_values;  // named values that replace the start's
  // Finite-difference Jacobian at the optimum for an uncertainty and identifiability estimate; costs
  // one objective point per parameter.
  bool local_uncertainty = true;
  double fd_step = 0.05;  // fraction of each parameter's range
};

struct CeresSettings {
  CeresFitOptions options;                // options.x0 is filled by the strategy from the two below
  std::optional<StartKind> start;         // overrides [direct] start
  objectives::ParameterMap start_values;  // named values that replace the start's
};

struct TwinSettings {
  objectives::ParameterMap truth;  // every parameter by name
  std::uint64_t seed = 0;          // seeds of the truth runs, kept apart from the strategies' seeds
  double noise_scale = 1.0;        // multiplies each measurement's bench spread
};

struct StudyDefinition {
  std::filesystem::path file;
  std::string name;
  objectives::Study study;             // space, rigs (ids, replicates, parameter keys), measurements, seed
  std::vector<double> measurement_cv;  // per measurement: the cv the file gave (NaN: it gave a spread)
  std::vector<RigSpec> rig_specs;      // same order as study.rigs
  std::map<std::string, experiments::Config> rig_configs;  // id -> base config (overrides applied)
  int threads = 0;                                         // concurrent rig runs; <= 0: all cores
  std::size_t max_rig_runs = 0;                            // per direct strategy; 0 = no limit
  std::vector<std::string> strategies;                     // default list for `compare`
  PaperSettings paper;
  DirectSettings direct;
  NloptSettings nlopt;
  CeresSettings ceres;
  std::optional<TwinSettings> twin;

  bool is_twin() const { return twin.has_value(); }
  std::size_t rig_index(const std::string& id) const;  // throws naming the unknown rig
  const objectives::Measurement& measurement_of(const std::string& rig, const std::string& observable) const;
};

}  // namespace demcal::optimizers
