#pragma once
// The study's optimisation step (its eq. 17): every parameter point inside the bounds whose predicted
// response equals the measured target. With more parameters than responses this is a surface, not a
// point, and a calibration should show it rather than silently return one member.
#include <Eigen/Dense>
#include <functional>
#include <optional>
#include <vector>

#include "optimizers/doe/response_surface.hpp"

namespace demcal::optimizers {

struct TargetSetOptions {
  int grid_points = 21;  // per factor, bounds included; lines are scanned along every factor
  // The set counts as unique when its extent in every factor is within this fraction of the box width.
  double uniqueness_fraction = 0.01;
  // For the closest-to-centre pick; defaults: the box midpoint, and the half widths as the unit.
  std::optional<Eigen::VectorXd> centre;
  std::optional<Eigen::VectorXd> scale;
};

struct TargetPoint {
  Eigen::VectorXd x;
  double predicted = 0.0;
};

struct TargetSet {
  double target = 0.0;
  std::vector<TargetPoint> points;  // on the iso-surface response = target
  Eigen::VectorXd extent_min;       // per factor over the points (empty when there are none)
  Eigen::VectorXd extent_max;
  bool unique = false;
  // Member nearest to the centre in scaled units (Design-Expert's habit of preferring central
  // solutions), polished onto the exact nearest point of the iso-surface when that stays in the box.
  std::optional<TargetPoint> closest_to_centre;

  bool empty() const { return points.empty(); }
};

using ScalarField = std::function<double(const Eigen::VectorXd&)>;
using GradientField = std::function<Eigen::VectorXd(const Eigen::VectorXd&)>;

// Without a gradient the closest-point polish uses central differences.
TargetSet solve_target_set(const ScalarField& response, const Eigen::VectorXd& lower,
                           const Eigen::VectorXd& upper, double target, const TargetSetOptions& options = {},
                           const GradientField& gradient = {});

TargetSet solve_target_set(const ResponseSurface& surface, const Eigen::VectorXd& lower,
                           const Eigen::VectorXd& upper, double target, const TargetSetOptions& options = {});

}  // namespace demcal::optimizers
