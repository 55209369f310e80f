#include "optimizers/direct/closed_form_inverses.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace demcal::optimizers {

namespace {

constexpr double kRadiansPerDegree = M_PI / 180.0;

void require(bool ok, const std::string& message) {
  if (!ok) throw std::invalid_argument(message);
}

}  // namespace

double restitution_from_rebound(double rebound_height, double drop_height) {
  require(drop_height > 0.0, "restitution from rebound: drop height must be positive");
  require(rebound_height >= 0.0, "restitution from rebound: rebound height must be >= 0");
  return std::min(1.0, std::sqrt(rebound_height / drop_height));
}

double static_friction_from_sliding_angle(double sliding_angle_deg) {
  require(sliding_angle_deg >= 0.0 && sliding_angle_deg < 90.0,
          "static friction from sliding angle: expected an angle in [0, 90) degrees");
  return std::tan(sliding_angle_deg * kRadiansPerDegree);
}

double rolling_friction_from_rolling_distance(double rolling_distance, double incline_deg,
                                              double incline_distance) {
  require(rolling_distance >= 0.0, "rolling friction from rolling distance: distance must be >= 0");
  require(incline_deg > 0.0 && incline_deg < 90.0,
          "rolling friction from rolling distance: expected an incline in (0, 90) degrees");
  require(incline_distance > 0.0, "rolling friction from rolling distance: incline length must be positive");
  const double beta = incline_deg * kRadiansPerDegree;
  return incline_distance * std::sin(beta) / (incline_distance * std::cos(beta) + rolling_distance);
}

double static_friction_from_repose_angle(double repose_angle_deg) {
  require(repose_angle_deg >= 0.0 && repose_angle_deg < 90.0,
          "static friction from repose angle: expected an angle in [0, 90) degrees");
  return std::tan(repose_angle_deg * kRadiansPerDegree);
}

}  // namespace demcal::optimizers
