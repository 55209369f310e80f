#pragma once
// Infinite one-sided plane: spheres live on the +normal side. A sphere whose centre has gone behind
// the plane by more than its radius has passed through and is no longer in contact.
#include "dem/geometry/wall_geometry.hpp"

namespace demcal::dem {

class PlaneGeometry final : public WallGeometry {
 public:
  // `display_half_extent` only sizes the square drawn by `triangulate`.
  PlaneGeometry(const Vec3& point, const Vec3& normal, double display_half_extent = 0.5);

  void query(const Vec3& centre, double radius, double range, std::vector<WallHit>& out) const override;
  Aabb bounds() const override;
  std::string kind() const override { return "plane"; }
  void triangulate(std::vector<Vec3>& vertices, std::vector<std::array<int, 3>>& triangles) const override;

  const Vec3& point() const { return point_; }
  const Vec3& normal() const { return normal_; }

 private:
  Vec3 point_;
  Vec3 normal_;
  double display_half_extent_;
};

// Huge but finite extent, so that box arithmetic on it cannot overflow to inf or nan.
inline constexpr double kUnboundedExtent = 1e30;

// Any unit vector perpendicular to the unit vector `n`.
Vec3 any_perpendicular(const Vec3& n);

}  // namespace demcal::dem
