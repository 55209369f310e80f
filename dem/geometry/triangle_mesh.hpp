#pragma once
// Triangulated wall (STL parts, the screw auger, boxes). A uniform grid over the triangles is built
// once in the local frame; the engine moves the mesh by its pose, so the grid never needs rebuilding.
#include <array>
#include <vector>

#include "dem/geometry/wall_geometry.hpp"

namespace demcal::dem {

class TriangleMesh final : public WallGeometry {
 public:
  // Faces that meet at less than this angle are facets of one smooth surface (a tube wall, the
  // helicoid), not a designed corner.
  static constexpr double kDefaultSmoothAngle = 20.0 * kPi / 180.0;

  // `cell_size` <= 0 chooses the grid cell from the mean triangle size. Vertices shared by adjacent
  // triangles must be shared indices: that is how a contact over a shared edge or vertex is
  // recognised and reported once. `smooth_angle` = 0 treats every concave crease as a corner.
  TriangleMesh(std::vector<Vec3> vertices, std::vector<std::array<int, 3>> triangles, double cell_size = 0.0,
               double smooth_angle = kDefaultSmoothAngle);

  // Reports one hit per distinct contact. A hit is dropped when
  // - it lies on an edge or vertex and a triangle around that edge or vertex comes closer (it is not
  //   a local minimum of the distance), or is the same point seen from a neighbour; or
  // - a triangle sharing a vertex comes closer with a normal within `smooth_angle`: the facets of
  //   a curved surface (tube wall, helicoid) are touched once, not once per shallow crease.
  // So a sphere in a designed concave corner touches each face, and over flat or convex parts once.
  void query(const Vec3& centre, double radius, double range, std::vector<WallHit>& out) const override;
  Aabb bounds() const override { return bounds_; }
  std::string kind() const override { return "mesh"; }
  void triangulate(std::vector<Vec3>& vertices, std::vector<std::array<int, 3>>& triangles) const override;

  const std::vector<Vec3>& vertices() const { return vertices_; }
  const std::vector<std::array<int, 3>>& triangles() const { return triangles_; }
  std::size_t triangle_count() const { return triangles_.size(); }
  // Unit normal by the right-hand rule on the vertex order; zero for a degenerate triangle.
  const Vec3& triangle_normal(int triangle) const { return records_[triangle].normal; }
  double cell_size() const { return cell_size_; }
  double smooth_angle() const { return smooth_angle_; }
  std::array<int, 3> grid_dimensions() const { return dims_; }

  // world = rotation * (scale * local) + translation; the grid is rebuilt with an automatic cell, the
  // smooth angle is kept.
  TriangleMesh transformed(const Mat3& rotation, const Vec3& translation, double scale = 1.0) const;

 private:
  void build_grid(double cell_size);
  std::array<int, 3> cell_of(const Vec3& p) const;

  std::vector<Vec3> vertices_;
  std::vector<std::array<int, 3>> triangles_;
  // Everything the broad phase reads to reject a candidate, in one record per triangle.
  struct TriangleRecord {
    Vec3 normal;    // zero for a degenerate triangle
    double offset;  // normal . (any vertex)
    Vec3 centre;    // centroid, with the radius of the sphere about it that holds the triangle
    double bound_radius;
    std::array<int, 3> first_cell;  // lowest grid cell of the triangle's box
  };
  std::vector<TriangleRecord> records_;
  Aabb bounds_;
  double length_scale_ = 1.0;  // mean triangle size, sets the tolerances
  double smooth_angle_;
  double smooth_cos_;

  // Broad phase: triangles listed per cell (compressed rows); a triangle spanning several visited
  // cells is tested only in the first of them, so no per-query visited set is needed.
  Vec3 origin_{0, 0, 0};
  double cell_size_ = 1.0;
  std::array<int, 3> dims_{1, 1, 1};
  std::vector<int> cell_start_;
  std::vector<int> cell_triangles_;
};

// Concatenates meshes (vertex indices are offset; nothing is welded).
TriangleMesh merge_meshes(const std::vector<const TriangleMesh*>& parts, double cell_size = 0.0,
                          double smooth_angle = TriangleMesh::kDefaultSmoothAngle);

}  // namespace demcal::dem
