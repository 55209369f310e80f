#pragma once
// Steepest-ascent (path of improvement) stage of the study: walk from a start point in equal steps,
// keep the step whose response is closest to the target, and centre the next design on it with its
// neighbours as the design's range.
#include <Eigen/Dense>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "optimizers/doe/coded_factor.hpp"

namespace demcal::optimizers {

struct PathStep {
  int number = 0;  // 1-based, as in the study's Table 1
  Eigen::VectorXd parameters;
  double response = 0.0;
  double relative_error = 0.0;  // |response - target| / |target|
};

struct SteepestAscentResult {
  double target = 0.0;
  std::vector<PathStep> path;
  size_t best = 0;                 // index into path
  std::optional<size_t> previous;  // neighbours of the best step on the path
  std::optional<size_t> next;
  Eigen::VectorXd centre;      // parameters of the best step
  Eigen::VectorXd half_range;  // half the distance between the neighbours (one-sided at a path end)
  // The best step is the first or last one: the response may improve beyond the explored path.
  bool best_at_path_end = false;

  // Coding of the next design that puts the neighbours at coded -/+ axial_distance (the study put
  // steps 1 and 3 at the CCD's axial levels -/+1.682, its Table 2).
  std::vector<CodedFactor> coded_factors(const std::vector<std::string>& names,
                                         double axial_distance = 1.0) const;
};

using ResponseFunction = std::function<double(const Eigen::VectorXd&)>;

// Evaluates start + i * step for i = 0 .. steps-1.
SteepestAscentResult run_steepest_ascent(const Eigen::VectorXd& start, const Eigen::VectorXd& step, int steps,
                                         const ResponseFunction& response, double target);

// From already evaluated steps (e.g. a table of earlier simulations), in path order.
SteepestAscentResult choose_steepest_ascent_step(const std::vector<Eigen::VectorXd>& parameters,
                                                 const std::vector<double>& responses, double target);

}  // namespace demcal::optimizers
