#include "dem/geometry/closest_point_triangle.hpp"

namespace demcal::dem {
namespace {

TriangleClosestPoint on_vertex(const Vec3& point, int corner) {
  return {point, TriangleRegion::kVertex, corner, -1};
}

// Point at parameter t in [0, 1] along the edge from corner i to corner j.
TriangleClosestPoint on_edge(const Vec3& from, const Vec3& to, double t, int i, int j, double snap) {
  if (t <= snap) return on_vertex(from, i);
  if (t >= 1.0 - snap) return on_vertex(to, j);
  return {from + t * (to - from), TriangleRegion::kEdge, i, j};
}

}  // namespace

TriangleClosestPoint closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c,
                                               double snap) {
  const Vec3 ab = b - a;
  const Vec3 ac = c - a;
  const Vec3 ap = p - a;
  const double d1 = ab.dot(ap);
  const double d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return on_vertex(a, 0);

  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp);
  const double d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return on_vertex(b, 1);

  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return on_edge(a, b, d1 / (d1 - d3), 0, 1, snap);

  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp);
  const double d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return on_vertex(c, 2);

  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return on_edge(a, c, d2 / (d2 - d6), 0, 2, snap);

  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    return on_edge(b, c, (d4 - d3) / ((d4 - d3) + (d5 - d6)), 1, 2, snap);
  }

  // Inside the face: barycentric (u, v, w) for (a, b, c).
  const double denom = 1.0 / (va + vb + vc);
  const double v = vb * denom;
  const double w = vc * denom;
  const double u = 1.0 - v - w;
  // Snap near-boundary projections onto the boundary so that both triangles of a shared edge report
  // the edge rather than one of them claiming its face.
  if (u <= snap) {
    if (v <= snap) return on_vertex(c, 2);
    if (w <= snap) return on_vertex(b, 1);
    return {b + (w / (v + w)) * (c - b), TriangleRegion::kEdge, 1, 2};
  }
  if (v <= snap) {
    if (w <= snap) return on_vertex(a, 0);
    return {a + (w / (u + w)) * ac, TriangleRegion::kEdge, 0, 2};
  }
  if (w <= snap) return {a + (v / (u + v)) * ab, TriangleRegion::kEdge, 0, 1};
  return {a + ab * v + ac * w, TriangleRegion::kFace, -1, -1};
}

}  // namespace demcal::dem
