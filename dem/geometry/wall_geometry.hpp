#pragma once
// Wall shapes. A geometry lives in its own local frame; the engine moves walls by a pose
// (see dem/wall.hpp) and queries geometries with sphere centres transformed into that frame,
// so a rotating screw mesh keeps a static broad-phase grid.
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "dem/math.hpp"

namespace demcal::dem {

// One touching (or nearly touching) feature of a wall for one sphere, in the wall's local frame. A line
// of its own: the engine's threads each write theirs over and over.
struct alignas(64) WallHit {
  Vec3 point;   // closest point on the wall surface
  Vec3 normal;  // unit vector from the wall towards the sphere centre
  double gap;   // |centre - point| - radius: negative means overlap
  int feature;  // stable id of the touched feature (triangle index, 0 for analytic shapes)
};

struct Aabb {
  Vec3 lo{0, 0, 0}, hi{0, 0, 0};
};

class WallGeometry {
 public:
  virtual ~WallGeometry() = default;
  // Appends to `out` every feature whose gap to the sphere (centre, radius) is below `range`
  // (range >= 0 lets the caller keep a skin). Features that are the same physical contact seen
  // twice (a sphere over a shared mesh edge or vertex) must be reported once.
  virtual void query(const Vec3& centre, double radius, double range, std::vector<WallHit>& out) const = 0;
  // Local-frame bounding box (infinite planes report huge extents).
  virtual Aabb bounds() const = 0;
  virtual std::string kind() const = 0;
  // Triangulation for output (VTK) in the local frame; analytic shapes return a finite tessellation.
  virtual void triangulate(std::vector<Vec3>& vertices, std::vector<std::array<int, 3>>& triangles) const = 0;
};

using WallGeometryPtr = std::shared_ptr<const WallGeometry>;

}  // namespace demcal::dem
