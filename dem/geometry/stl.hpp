#pragma once
// STL input and output. Binary and ASCII files are told apart by size (a binary file is exactly
// 84 + 50 n bytes for the n its header declares), since binary headers may also begin with "solid".
// Corners are welded into shared vertices, which the mesh needs to report a contact over a shared
// edge once.
#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "dem/geometry/triangle_mesh.hpp"
#include "dem/math.hpp"

namespace demcal::dem {

struct StlData {
  std::vector<Vec3> vertices;
  std::vector<std::array<int, 3>> triangles;
  bool binary = false;
  std::size_t facets_in_file = 0;
  std::size_t degenerate_dropped = 0;  // facets that collapsed to a line or point when welding
};

// `scale` multiplies every coordinate (0.001 reads a file drawn in mm as metres). Corners closer than
// `weld_tolerance` (after scaling; < 0 picks 1e-9 of the bounding-box diagonal) become one vertex.
StlData read_stl_data(const std::string& path, double scale = 1.0, double weld_tolerance = -1.0);
TriangleMesh read_stl(const std::string& path, double scale = 1.0, double cell_size = 0.0);

void write_stl_ascii(const std::string& path, const std::vector<Vec3>& vertices,
                     const std::vector<std::array<int, 3>>& triangles,
                     const std::string& solid_name = "demcal");
void write_stl_binary(const std::string& path, const std::vector<Vec3>& vertices,
                      const std::vector<std::array<int, 3>>& triangles);

// Merges points closer than `tolerance` (tolerance 0 merges exact duplicates only). Returns the new
// index of every input point; `welded` receives the distinct points.
std::vector<int> weld_points(const std::vector<Vec3>& points, double tolerance, std::vector<Vec3>& welded);

}  // namespace demcal::dem
