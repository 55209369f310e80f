#include "dem/geometry/rectangle.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace demcal::dem {

RectangleGeometry::RectangleGeometry(const Vec3& centre, const Vec3& normal, const Vec3& u_axis,
                                     double half_u, double half_v)
    : centre_(centre), half_u_(half_u), half_v_(half_v) {
  const double n_length = normal.norm();
  if (!(n_length > 0.0) || !std::isfinite(n_length)) {
    throw std::invalid_argument("RectangleGeometry: normal must be a finite non-zero vector");
  }
  normal_ = normal / n_length;
  const Vec3 in_plane = u_axis - u_axis.dot(normal_) * normal_;
  if (!(in_plane.norm() > 1e-9 * u_axis.norm())) {
    throw std::invalid_argument("RectangleGeometry: u_axis must not be parallel to the normal");
  }
  u_ = in_plane.normalized();
  v_ = normal_.cross(u_);
  if (!(half_u > 0.0) || !(half_v > 0.0)) {
    throw std::invalid_argument("RectangleGeometry: half_u and half_v must be positive");
  }
}

void RectangleGeometry::query(const Vec3& centre, double radius, double range,
                              std::vector<WallHit>& out) const {
  const Vec3 d = centre - centre_;
  const double height = d.dot(normal_);
  // The plane distance bounds the distance to the plate from below: cheap early out.
  if (std::abs(height) - radius >= range) return;
  const double a = std::clamp(d.dot(u_), -half_u_, half_u_);
  const double b = std::clamp(d.dot(v_), -half_v_, half_v_);
  const Vec3 point = centre_ + a * u_ + b * v_;
  const Vec3 offset = centre - point;
  const double distance = offset.norm();
  const double gap = distance - radius;
  if (gap >= range) return;
  // A centre lying on the plate has no direction of its own: push along the plate normal.
  const Vec3 n = distance > 0.0 ? Vec3(offset / distance) : normal_;
  out.push_back({point, n, gap, 0});
}

Aabb RectangleGeometry::bounds() const {
  const Vec3 extent = (u_ * half_u_).cwiseAbs() + (v_ * half_v_).cwiseAbs();
  return {centre_ - extent, centre_ + extent};
}

void RectangleGeometry::triangulate(std::vector<Vec3>& vertices,
                                    std::vector<std::array<int, 3>>& triangles) const {
  const Vec3 u = u_ * half_u_;
  const Vec3 v = v_ * half_v_;
  const int base = static_cast<int>(vertices.size());
  vertices.push_back(centre_ - u - v);
  vertices.push_back(centre_ + u - v);
  vertices.push_back(centre_ + u + v);
  vertices.push_back(centre_ - u + v);
  triangles.push_back({base, base + 1, base + 2});
  triangles.push_back({base, base + 2, base + 3});
}

}  // namespace demcal::dem
