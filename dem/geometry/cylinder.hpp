#pragma once
// Open cylindrical shell without caps (the lifted repose cylinder, the screw conveyor tube).
// One-sided by default: it holds spheres inside (or outside) and lets go of a sphere whose centre has
// crossed the surface by more than its radius. Two-sided, it is a thin sheet touched from whichever
// side the centre is on (a lifted cylinder whose outflow heaps up against its outer face).
// Beyond either end the closest point is on the rim circle, so spheres slipping past an end touch the
// rim edge.
#include "dem/geometry/wall_geometry.hpp"

namespace demcal::dem {

class CylinderGeometry final : public WallGeometry {
 public:
  // The shell is axis_point + z*axis + radius*(radial unit), z_min <= z <= z_max, z along the unit
  // axis. `inside` = true keeps spheres within the radius; with `two_sided` it only decides the side
  // of a centre lying exactly on the shell.
  CylinderGeometry(const Vec3& axis_point, const Vec3& axis_dir, double radius, double z_min, double z_max,
                   bool inside = true, bool two_sided = false, int display_segments = 64);

  void query(const Vec3& centre, double radius, double range, std::vector<WallHit>& out) const override;
  Aabb bounds() const override;
  std::string kind() const override { return "cylinder"; }
  void triangulate(std::vector<Vec3>& vertices, std::vector<std::array<int, 3>>& triangles) const override;

  const Vec3& axis_point() const { return axis_point_; }
  const Vec3& axis() const { return axis_; }
  double radius() const { return radius_; }
  double z_min() const { return z_min_; }
  double z_max() const { return z_max_; }
  bool inside() const { return inside_; }
  bool two_sided() const { return two_sided_; }

 private:
  Vec3 axis_point_;
  Vec3 axis_;
  Vec3 perpendicular_;  // fallback radial direction for a centre on the axis
  double radius_;
  double z_min_;
  double z_max_;
  bool inside_;
  bool two_sided_;
  int display_segments_;
};

}  // namespace demcal::dem
