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

// tan(angle): the friction at which a Coulomb block (or wedge) stands at that angle.
double friction_from_angle(double angle_deg, const std::string& what) {
  require(angle_deg >= 0.0 && angle_deg < 90.0, what + ": expected an angle in [0, 90) degrees");
  return std::tan(angle_deg * kRadiansPerDegree);
}

}  // namespace

double restitution_from_rebound(double rebound_height, double drop_height) {
  require(drop_height > 0.0, "restitution from rebound: drop height must be positive");
  require(rebound_height >= 0.0, "restitution from rebound: rebound height must be >= 0");
  return std::min(1.0, std::sqrt(rebound_height / drop_height));
}

double static_friction_from_sliding_angle(double sliding_angle_deg) {
  return friction_from_angle(sliding_angle_deg, "static friction from sliding angle");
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
  return friction_from_angle(repose_angle_deg, "static friction from repose angle");
}

}  // namespace demcal::optimizers
