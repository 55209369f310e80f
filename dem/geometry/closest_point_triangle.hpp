#pragma once
// Closest point on a triangle with the Voronoi region it falls in (Ericson, Real-Time Collision
// Detection, 5.1.5). The region tells a mesh which triangles see the same physical contact.
#include "dem/math.hpp"

namespace demcal::dem {

enum class TriangleRegion { kFace = 0, kEdge = 1, kVertex = 2 };

struct TriangleClosestPoint {
  Vec3 point;
  TriangleRegion region;
  // Local corner indices (0, 1, 2) of the feature: an edge is (first, second), a vertex is `first`
  // (second = -1), a face has both -1.
  int first;
  int second;
};

// `snap` is a barycentric tolerance: a point that far from an edge or vertex is classified as lying
// on it, so two triangles sharing an edge agree on the region despite rounding.
TriangleClosestPoint closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c,
                                               double snap = 1e-9);

}  // namespace demcal::dem
