#include "dem/geometry/cylinder.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "dem/geometry/plane.hpp"

namespace demcal::dem {

CylinderGeometry::CylinderGeometry(const Vec3& axis_point, const Vec3& axis_dir, double radius, double z_min,
                                   double z_max, bool inside, bool two_sided, int display_segments)
    : axis_point_(axis_point),
      radius_(radius),
      z_min_(z_min),
      z_max_(z_max),
      inside_(inside),
      two_sided_(two_sided),
      display_segments_(display_segments) {
  const double length = axis_dir.norm();
  if (!(length > 0.0) || !std::isfinite(length)) {
    throw std::invalid_argument("CylinderGeometry: axis_dir must be a finite non-zero vector");
  }
  if (!(radius > 0.0)) throw std::invalid_argument("CylinderGeometry: radius must be positive");
  if (!(z_max > z_min)) throw std::invalid_argument("CylinderGeometry: z_max must exceed z_min");
  if (display_segments < 3) throw std::invalid_argument("CylinderGeometry: display_segments must be >= 3");
  axis_ = axis_dir / length;
  perpendicular_ = any_perpendicular(axis_);
}

void CylinderGeometry::query(const Vec3& centre, double radius, double range,
                             std::vector<WallHit>& out) const {
  const Vec3 d = centre - axis_point_;
  const double z = d.dot(axis_);
  const Vec3 radial = d - z * axis_;
  const double rho = radial.norm();
  const Vec3 e_r = rho > 0.0 ? Vec3(radial / rho) : perpendicular_;

  if (z >= z_min_ && z <= z_max_) {
    // Signed distance measured towards the side the wall holds this sphere on.
    bool holds_inside = inside_;
    if (two_sided_ && rho != radius_) holds_inside = rho < radius_;
    const double height = holds_inside ? radius_ - rho : rho - radius_;
    if (height < -radius) return;
    const double gap = height - radius;
    if (gap >= range) return;
    out.push_back({axis_point_ + z * axis_ + radius_ * e_r, holds_inside ? Vec3(-e_r) : e_r, gap, 0});
    return;
  }
  const double z_rim = z < z_min_ ? z_min_ : z_max_;
  const Vec3 point = axis_point_ + z_rim * axis_ + radius_ * e_r;
  const Vec3 offset = centre - point;
  const double distance = offset.norm();
  const double gap = distance - radius;
  if (gap >= range) return;
  // The centre cannot sit on the rim while outside [z_min, z_max], so distance > 0.
  out.push_back({point, offset / distance, gap, 0});
}

Aabb CylinderGeometry::bounds() const {
  // A circle of radius R normal to the unit axis a extends R*sqrt(1 - a_i^2) along coordinate i.
  const Vec3 circle = (Vec3::Ones() - axis_.cwiseProduct(axis_)).cwiseMax(0.0).cwiseSqrt() * radius_;
  const Vec3 p0 = axis_point_ + z_min_ * axis_;
  const Vec3 p1 = axis_point_ + z_max_ * axis_;
  return {p0.cwiseMin(p1) - circle, p0.cwiseMax(p1) + circle};
}

void CylinderGeometry::triangulate(std::vector<Vec3>& vertices,
                                   std::vector<std::array<int, 3>>& triangles) const {
  const Vec3 e1 = perpendicular_;
  const Vec3 e2 = axis_.cross(e1);
  const int base = static_cast<int>(vertices.size());
  const int n = display_segments_;
  for (int i = 0; i < n; ++i) {
    const double phi = 2.0 * kPi * i / n;
    const Vec3 radial = radius_ * (std::cos(phi) * e1 + std::sin(phi) * e2);
    vertices.push_back(axis_point_ + z_min_ * axis_ + radial);
    vertices.push_back(axis_point_ + z_max_ * axis_ + radial);
  }
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    const int b0 = base + 2 * i, t0 = b0 + 1, b1 = base + 2 * j, t1 = b1 + 1;
    triangles.push_back({b0, b1, t1});
    triangles.push_back({b0, t1, t0});
  }
}

}  // namespace demcal::dem
