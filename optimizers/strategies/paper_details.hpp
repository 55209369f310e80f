#pragma once
// The intermediate data of the paper path, kept for the report: each sweep with its fit and inversion,
// the steepest-ascent path, the central composite design with its response surface and ANOVA, and the
// set of stem-stem settings that reproduce the measured response (the study's eq. 17).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "objectives/parameter_space.hpp"
#include "optimizers/doe/coded_factor.hpp"
#include "optimizers/doe/polynomial_sweep.hpp"
#include "optimizers/doe/rsm_fit.hpp"
#include "optimizers/doe/steepest_ascent.hpp"
#include "optimizers/doe/target_set.hpp"
#include "optimizers/study/study_definition.hpp"

namespace demcal::optimizers {

struct SweepPoint {
  double x = 0.0;
  double mean = 0.0;  // over the replicates; NaN if none was measurable
  double std = 0.0;
  int n = 0;
  int invalid = 0;
};

struct SweepOutcome {
  SweepSettings settings;
  objectives::ParameterMap held;  // other parameters during the sweep, by name
  std::vector<SweepPoint> points;
  PolynomialFit fit;
  double measured = 0.0;
  SweepInversion inversion;
  double calibrated = 0.0;
  double uncertainty = 0.0;  // bench spread / |slope of the fit| at the calibrated value; NaN if unknown
};

struct DesignRun {
  Eigen::VectorXd coded;
  Eigen::VectorXd natural;
  double mean = 0.0;
  double std = 0.0;
  int n = 0;
};

struct PaperDetails {
  std::vector<SweepOutcome> sweeps;
  // Stem-stem stage (steepest ascent + CCD); the design factors are named A, B, C, ... in the order
  // of `factor_parameters`.
  std::vector<std::string> factor_parameters;
  std::vector<std::string> factor_letters;
  std::string rig;
  std::string observable;
  double target = 0.0;
  objectives::ParameterMap held;  // every other parameter during the stage, by name
  SteepestAscentResult steepest_ascent;
  double alpha = 0.0;
  std::vector<CodedFactor> coding;
  std::vector<DesignRun> design;
  RsmFit rsm;
  Eigen::VectorXd coded_lower, coded_upper;  // the region searched for the solution set
  TargetSet solutions;                       // coded units
  Eigen::VectorXd pick_coded;
  Eigen::VectorXd pick_natural;
  Eigen::VectorXd extent_min_natural, extent_max_natural;
};

}  // namespace demcal::optimizers
