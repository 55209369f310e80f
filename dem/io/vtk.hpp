#pragma once
// ParaView output: XML PolyData (.vtp, ASCII) for spheres and wall meshes, and a .pvd collection
// that strings the per-step files into a time series.
#include <array>
#include <map>
#include <string>
#include <vector>

#include "dem/math.hpp"

namespace demcal::dem {

// Spheres as points (with vertex cells, so they draw without a filter) carrying a "radius" array
// for Glyph scaling, plus any named per-sphere scalars ("body_id", "speed") and vectors ("velocity").
void write_spheres_vtp(const std::string& path, const std::vector<Vec3>& centres,
                       const std::vector<double>& radii,
                       const std::map<std::string, std::vector<double>>& scalars = {},
                       const std::map<std::string, std::vector<Vec3>>& vectors = {});

void write_mesh_vtp(const std::string& path, const std::vector<Vec3>& vertices,
                    const std::vector<std::array<int, 3>>& triangles);

struct PvdEntry {
  double time;
  std::string file;  // as ParaView should open it, usually relative to the .pvd's directory
  int part = 0;      // distinguishes data sets of the same time (spheres, each wall)
};

void write_pvd(const std::string& path, const std::vector<PvdEntry>& entries);

}  // namespace demcal::dem
