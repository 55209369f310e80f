#include "dem/wall.hpp"

namespace demcal::dem {

double Wall::advance(double dt, double extent) {
  const Vec3 translation = motion_.velocity * dt;
  const double angle = motion_.angular_velocity.norm() * dt;
  if (angle > 0) {
    const Quat rot(Eigen::AngleAxisd(angle, motion_.angular_velocity.normalized()));
    position_ = pivot_ + rot * (position_ - pivot_);
    set_orientation(rot * orientation_);
  }
  position_ += translation;
  pivot_ += translation;
  return translation.norm() + angle * extent;
}

}  // namespace demcal::dem
