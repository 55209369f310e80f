#include "dem/geometry/plane.hpp"

#include <cmath>
#include <stdexcept>

namespace demcal::dem {

Vec3 any_perpendicular(const Vec3& n) {
  // Cross with the axis least aligned with n to stay well conditioned.
  const Vec3 helper = std::abs(n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  return n.cross(helper).normalized();
}

PlaneGeometry::PlaneGeometry(const Vec3& point, const Vec3& normal, double display_half_extent)
    : point_(point), display_half_extent_(display_half_extent) {
  const double length = normal.norm();
  if (!(length > 0.0) || !std::isfinite(length)) {
    throw std::invalid_argument("PlaneGeometry: normal must be a finite non-zero vector");
  }
  if (!(display_half_extent > 0.0)) {
    throw std::invalid_argument("PlaneGeometry: display_half_extent must be positive");
  }
  normal_ = normal / length;
}

void PlaneGeometry::query(const Vec3& centre, double radius, double range, std::vector<WallHit>& out) const {
  const double height = (centre - point_).dot(normal_);
  if (height < -radius) return;
  const double gap = height - radius;
  if (gap >= range) return;
  out.push_back({centre - height * normal_, normal_, gap, 0});
}

Aabb PlaneGeometry::bounds() const {
  const Vec3 huge = Vec3::Constant(kUnboundedExtent);
  return {-huge, huge};
}

void PlaneGeometry::triangulate(std::vector<Vec3>& vertices,
                                std::vector<std::array<int, 3>>& triangles) const {
  const Vec3 u = any_perpendicular(normal_) * display_half_extent_;
  const Vec3 v = normal_.cross(u);
  const int base = static_cast<int>(vertices.size());
  vertices.push_back(point_ - u - v);
  vertices.push_back(point_ + u - v);
  vertices.push_back(point_ + u + v);
  vertices.push_back(point_ - u + v);
  triangles.push_back({base, base + 1, base + 2});
  triangles.push_back({base, base + 2, base + 3});
}

}  // namespace demcal::dem
