#pragma once
// Finite flat plate (two-sided). Contacts use the closest point on the rectangle, so a sphere beyond
// a rim touches the edge or corner with a normal pointing from that point to the sphere centre.
#include "dem/geometry/wall_geometry.hpp"

namespace demcal::dem {

class RectangleGeometry final : public WallGeometry {
 public:
  // `u_axis` need not be unit or exactly perpendicular to `normal`: its in-plane part is used.
  // The plate spans centre + a*u + b*v with |a| <= half_u, |b| <= half_v, v = normal x u.
  RectangleGeometry(const Vec3& centre, const Vec3& normal, const Vec3& u_axis, double half_u, double half_v);

  void query(const Vec3& centre, double radius, double range, std::vector<WallHit>& out) const override;
  Aabb bounds() const override;
  std::string kind() const override { return "rectangle"; }
  void triangulate(std::vector<Vec3>& vertices, std::vector<std::array<int, 3>>& triangles) const override;

  const Vec3& centre() const { return centre_; }
  const Vec3& normal() const { return normal_; }
  const Vec3& u_axis() const { return u_; }
  const Vec3& v_axis() const { return v_; }
  double half_u() const { return half_u_; }
  double half_v() const { return half_v_; }

 private:
  Vec3 centre_;
  Vec3 normal_;
  Vec3 u_;
  Vec3 v_;
  double half_u_;
  double half_v_;
};

}  // namespace demcal::dem
