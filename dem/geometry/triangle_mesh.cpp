#include "dem/geometry/triangle_mesh.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "dem/geometry/closest_point_triangle.hpp"

namespace demcal::dem {
namespace {

// Keeps the grid's memory bounded for meshes whose triangles are tiny compared with their extent.
constexpr double kMaxCells = 4.0e6;

struct Candidate {
  Vec3 point;
  Vec3 normal;
  double distance;
  int triangle;
  TriangleRegion region;
  int vertex_a;  // global vertex ids of the touched edge or vertex (-1 when unused)
  int vertex_b;
};

bool has_vertex(const std::array<int, 3>& tri, int v) { return tri[0] == v || tri[1] == v || tri[2] == v; }

bool share_vertex(const std::array<int, 3>& a, const std::array<int, 3>& b) {
  return has_vertex(b, a[0]) || has_vertex(b, a[1]) || has_vertex(b, a[2]);
}

}  // namespace

TriangleMesh::TriangleMesh(std::vector<Vec3> vertices, std::vector<std::array<int, 3>> triangles,
                           double cell_size, double smooth_angle)
    : vertices_(std::move(vertices)),
      triangles_(std::move(triangles)),
      smooth_angle_(smooth_angle),
      smooth_cos_(std::cos(smooth_angle)) {
  if (triangles_.empty()) throw std::invalid_argument("TriangleMesh: the mesh has no triangles");
  if (!(smooth_angle >= 0.0 && smooth_angle < 0.5 * kPi)) {
    throw std::invalid_argument("TriangleMesh: smooth_angle must be in [0, pi/2) radians, got " +
                                std::to_string(smooth_angle));
  }
  const int n_vertices = static_cast<int>(vertices_.size());
  for (std::size_t t = 0; t < triangles_.size(); ++t) {
    for (int corner : triangles_[t]) {
      if (corner < 0 || corner >= n_vertices) {
        throw std::invalid_argument("TriangleMesh: triangle " + std::to_string(t) + " refers to vertex " +
                                    std::to_string(corner) + " but the mesh has " +
                                    std::to_string(n_vertices) + " vertices");
      }
    }
  }
  for (std::size_t v = 0; v < vertices_.size(); ++v) {
    if (!vertices_[v].allFinite()) {
      throw std::invalid_argument("TriangleMesh: vertex " + std::to_string(v) + " is not finite");
    }
  }

  records_.resize(triangles_.size());
  double size_sum = 0.0;
  for (std::size_t t = 0; t < triangles_.size(); ++t) {
    const Vec3& a = vertices_[triangles_[t][0]];
    const Vec3& b = vertices_[triangles_[t][1]];
    const Vec3& c = vertices_[triangles_[t][2]];
    const double longest = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
    size_sum += longest;
    const Vec3 n = (b - a).cross(c - a);
    const double area2 = n.norm();
    records_[t].normal = area2 > 1e-14 * longest * longest ? Vec3(n / area2) : Vec3::Zero();
    records_[t].offset = records_[t].normal.dot(a);
    records_[t].centre = (a + b + c) / 3.0;
    records_[t].bound_radius =
        std::sqrt(std::max({(a - records_[t].centre).squaredNorm(), (b - records_[t].centre).squaredNorm(),
                            (c - records_[t].centre).squaredNorm()}));
  }
  length_scale_ = size_sum / static_cast<double>(triangles_.size());
  if (!(length_scale_ > 0.0)) length_scale_ = 1.0;

  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 hi = -lo;
  for (const auto& tri : triangles_) {
    for (int corner : tri) {
      lo = lo.cwiseMin(vertices_[corner]);
      hi = hi.cwiseMax(vertices_[corner]);
    }
  }
  bounds_ = {lo, hi};
  build_grid(cell_size);
}

std::array<int, 3> TriangleMesh::cell_of(const Vec3& p) const {
  std::array<int, 3> cell{};
  for (int axis = 0; axis < 3; ++axis) {
    const double x = std::floor((p[axis] - origin_[axis]) / cell_size_);
    cell[axis] = static_cast<int>(std::clamp(x, 0.0, static_cast<double>(dims_[axis] - 1)));
  }
  return cell;
}

void TriangleMesh::build_grid(double cell_size) {
  const Vec3 extent = bounds_.hi - bounds_.lo;
  double h = cell_size > 0.0 ? cell_size : length_scale_;
  const auto cells_for = [&](double size) {
    double count = 1.0;
    for (int axis = 0; axis < 3; ++axis) count *= std::max(1.0, std::ceil(extent[axis] / size));
    return count;
  };
  while (cells_for(h) > kMaxCells) h *= 1.25;
  cell_size_ = h;
  origin_ = bounds_.lo;
  for (int axis = 0; axis < 3; ++axis) {
    dims_[axis] = static_cast<int>(std::max(1.0, std::ceil(extent[axis] / h)));
  }
  const std::size_t n_cells = static_cast<std::size_t>(dims_[0]) * dims_[1] * dims_[2];

  std::vector<std::array<int, 3>> last_cell(triangles_.size());
  std::vector<int> count(n_cells, 0);
  const auto for_each_cell = [&](std::size_t t, auto&& visit) {
    for (int k = records_[t].first_cell[2]; k <= last_cell[t][2]; ++k)
      for (int j = records_[t].first_cell[1]; j <= last_cell[t][1]; ++j)
        for (int i = records_[t].first_cell[0]; i <= last_cell[t][0]; ++i)
          visit((static_cast<std::size_t>(k) * dims_[1] + j) * dims_[0] + i);
  };
  for (std::size_t t = 0; t < triangles_.size(); ++t) {
    const Vec3& a = vertices_[triangles_[t][0]];
    const Vec3& b = vertices_[triangles_[t][1]];
    const Vec3& c = vertices_[triangles_[t][2]];
    records_[t].first_cell = cell_of(a.cwiseMin(b).cwiseMin(c));
    last_cell[t] = cell_of(a.cwiseMax(b).cwiseMax(c));
    for_each_cell(t, [&](std::size_t cell) { ++count[cell]; });
  }
  cell_start_.assign(n_cells + 1, 0);
  for (std::size_t cell = 0; cell < n_cells; ++cell) cell_start_[cell + 1] = cell_start_[cell] + count[cell];
  cell_triangles_.resize(cell_start_[n_cells]);
  std::vector<int> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t t = 0; t < triangles_.size(); ++t) {
    for_each_cell(t, [&](std::size_t cell) { cell_triangles_[fill[cell]++] = static_cast<int>(t); });
  }
}

void TriangleMesh::query(const Vec3& centre, double radius, double range, std::vector<WallHit>& out) const {
  const double reach = radius + range;
  if (!(reach > 0.0)) return;
  const Vec3 lo = centre.array() - reach;
  const Vec3 hi = centre.array() + reach;
  // Written so that a NaN centre also leaves here.
  for (int axis = 0; axis < 3; ++axis) {
    if (!(lo[axis] <= bounds_.hi[axis] && hi[axis] >= bounds_.lo[axis])) return;
  }
  const std::array<int, 3> q_lo = cell_of(lo);
  const std::array<int, 3> q_hi = cell_of(hi);

  // Reused per thread: the engine queries many spheres per step, possibly from several threads.
  static thread_local std::vector<Candidate> candidates;
  candidates.clear();
  const double reach_sq = reach * reach;
  const double snap = 1e-9;

  for (int k = q_lo[2]; k <= q_hi[2]; ++k) {
    for (int j = q_lo[1]; j <= q_hi[1]; ++j) {
      for (int i = q_lo[0]; i <= q_hi[0]; ++i) {
        const std::size_t cell = (static_cast<std::size_t>(k) * dims_[1] + j) * dims_[0] + i;
        for (int s = cell_start_[cell]; s < cell_start_[cell + 1]; ++s) {
          const int t = cell_triangles_[s];
          const TriangleRecord& record = records_[t];
          const auto& first = record.first_cell;
          // Test a triangle only in the first visited cell it occupies.
          if (i != std::max(first[0], q_lo[0]) || j != std::max(first[1], q_lo[1]) ||
              k != std::max(first[2], q_lo[2])) {
            continue;
          }
          const Vec3& n = record.normal;
          // The plane's distance bounds the triangle's from below; degenerate slivers (n = 0) fail here.
          if (!(std::abs(centre.dot(n) - record.offset) < reach) || n.squaredNorm() == 0.0) continue;
          const double bound = reach + record.bound_radius;
          if ((centre - record.centre).squaredNorm() >= bound * bound) continue;
          const auto& tri = triangles_[t];
          const TriangleClosestPoint cp = closest_point_on_triangle(
              centre, vertices_[tri[0]], vertices_[tri[1]], vertices_[tri[2]], snap);
          const double dist_sq = (centre - cp.point).squaredNorm();
          if (dist_sq >= reach_sq) continue;
          const double distance = std::sqrt(dist_sq);
          // A centre lying on the surface has no direction of its own: use the face's.
          const Vec3 normal = distance > 0.0 ? Vec3((centre - cp.point) / distance) : n;
          candidates.push_back({cp.point, normal, distance, t, cp.region, cp.first >= 0 ? tri[cp.first] : -1,
                                cp.second >= 0 ? tri[cp.second] : -1});
        }
      }
    }
  }

  // Distances that agree to this much are the same closest point computed from two triangles.
  const double tie = 1e-8 * length_scale_;
  const auto beats = [tie](const Candidate& x, const Candidate& y) {
    if (x.distance < y.distance - tie) return true;
    if (x.distance > y.distance + tie) return false;
    if (x.region != y.region) return x.region < y.region;
    return x.triangle < y.triangle;
  };
  for (const Candidate& h : candidates) {
    const auto& own = triangles_[h.triangle];
    bool dropped = false;
    for (const Candidate& other : candidates) {
      if (&other == &h || !beats(other, h)) continue;
      const auto& tri = triangles_[other.triangle];
      // An edge or vertex point is a contact only if no triangle around that edge or vertex comes
      // closer; among equal ones (the same point seen from each neighbour) one is kept.
      const bool closer_around_feature = h.region != TriangleRegion::kFace && has_vertex(tri, h.vertex_a) &&
                                         (h.region == TriangleRegion::kVertex || has_vertex(tri, h.vertex_b));
      // Facets of one smooth surface (whose creases, concave or convex, are shallow): the sphere
      // touches it once, where it comes closest.
      const bool closer_on_smooth_neighbour =
          share_vertex(own, tri) && other.normal.dot(h.normal) > smooth_cos_;
      dropped = closer_around_feature || closer_on_smooth_neighbour;
      if (dropped) break;
    }
    if (!dropped) out.push_back({h.point, h.normal, h.distance - radius, h.triangle});
  }
}

void TriangleMesh::triangulate(std::vector<Vec3>& vertices,
                               std::vector<std::array<int, 3>>& triangles) const {
  const int base = static_cast<int>(vertices.size());
  vertices.insert(vertices.end(), vertices_.begin(), vertices_.end());
  for (const auto& tri : triangles_) triangles.push_back({tri[0] + base, tri[1] + base, tri[2] + base});
}

TriangleMesh TriangleMesh::transformed(const Mat3& rotation, const Vec3& translation, double scale) const {
  std::vector<Vec3> moved;
  moved.reserve(vertices_.size());
  for (const Vec3& v : vertices_) moved.push_back(rotation * (scale * v) + translation);
  return TriangleMesh(std::move(moved), triangles_, 0.0, smooth_angle_);
}

TriangleMesh merge_meshes(const std::vector<const TriangleMesh*>& parts, double cell_size,
                          double smooth_angle) {
  std::vector<Vec3> vertices;
  std::vector<std::array<int, 3>> triangles;
  for (const TriangleMesh* part : parts) {
    if (part == nullptr) throw std::invalid_argument("merge_meshes: null mesh in the list of parts");
    part->triangulate(vertices, triangles);
  }
  return TriangleMesh(std::move(vertices), std::move(triangles), cell_size, smooth_angle);
}

}  // namespace demcal::dem
