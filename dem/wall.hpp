#pragma once
// A wall: a geometry in its own frame, placed in the world by a pose and moved by a prescribed rigid
// motion (translation velocity plus rotation about a pivot). Rigs change the motion between steps
// (start lifting a cylinder, tilt a plate, turn a screw).
#include <string>

#include "dem/geometry/wall_geometry.hpp"
#include "dem/math.hpp"

namespace demcal::dem {

struct WallMotion {
  Vec3 velocity{0, 0, 0};          // m/s, translation of the pivot
  Vec3 angular_velocity{0, 0, 0};  // rad/s, about the pivot
};

class Wall {
 public:
  Wall(std::string name, WallGeometryPtr geometry, int material)
      : name_(std::move(name)), geometry_(std::move(geometry)), material_(material) {}

  const std::string& name() const { return name_; }
  const WallGeometry& geometry() const { return *geometry_; }
  int material() const { return material_; }

  // Pose: world = position + rotation * local.
  const Vec3& position() const { return position_; }
  const Quat& orientation() const { return orientation_; }
  void set_pose(const Vec3& position, const Quat& orientation) {
    position_ = position;
    set_orientation(orientation);
  }
  // Motion is about `pivot` (a world point that moves with the wall).
  void set_motion(const WallMotion& m, const Vec3& pivot) {
    motion_ = m;
    pivot_ = pivot;
    moving_ = motion_.velocity.squaredNorm() > 0 || motion_.angular_velocity.squaredNorm() > 0;
  }
  void set_motion(const WallMotion& m) { set_motion(m, position_); }
  const WallMotion& motion() const { return motion_; }
  const Vec3& pivot() const { return pivot_; }

  // Most walls (a box, a floor, a cylinder standing up) are never turned and most stand still; they skip
  // the rotation and the rigid-motion velocity, which the contact search would otherwise evaluate for
  // every member near them in every step. The results are the same bits either way.
  Vec3 to_local(const Vec3& world) const {
    return unrotated_ ? Vec3(world - position_) : Vec3(orientation_.conjugate() * (world - position_));
  }
  Vec3 to_world(const Vec3& local) const {
    return unrotated_ ? Vec3(position_ + local) : Vec3(position_ + orientation_ * local);
  }
  Vec3 direction_to_world(const Vec3& local) const { return unrotated_ ? local : Vec3(orientation_ * local); }
  Vec3 velocity_at(const Vec3& world_point) const {
    if (!moving_) return Vec3::Zero();
    return motion_.velocity + motion_.angular_velocity.cross(world_point - pivot_);
  }
  bool is_moving() const { return moving_; }

  // Advances the pose by one step of the prescribed motion (exact for constant motion).
  // Returns an upper bound of how far any point within `extent` of the pivot moved.
  double advance(double dt, double extent);

 private:
  std::string name_;
  WallGeometryPtr geometry_;
  int material_;
  Vec3 position_{0, 0, 0};
  Quat orientation_ = Quat::Identity();
  WallMotion motion_;
  Vec3 pivot_{0, 0, 0};
  void set_orientation(const Quat& q) {
    orientation_ = q.normalized();
    unrotated_ = orientation_.coeffs() == Quat::Identity().coeffs();
  }
  bool unrotated_ = true;  // orientation_ is exactly the identity
  bool moving_ = false;    // motion_ is not zero
};

}  // namespace demcal::dem
