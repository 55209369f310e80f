#include "dem/geometry/mesh_builders.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace demcal::dem {
namespace {

// Collects vertices and triangles; orients each triangle so its normal agrees with a hint of where
// "outside" is, which keeps the builders free of winding bookkeeping.
class MeshAssembler {
 public:
  int vertex(const Vec3& p) {
    vertices_.push_back(p);
    return static_cast<int>(vertices_.size()) - 1;
  }
  void triangle(int a, int b, int c, const Vec3& outward) {
    const Vec3 n = (vertices_[b] - vertices_[a]).cross(vertices_[c] - vertices_[a]);
    if (n.dot(outward) < 0.0) std::swap(b, c);
    triangles_.push_back({a, b, c});
  }
  // Quad a-b-c-d in cyclic order, split along a-c.
  void quad(int a, int b, int c, int d, const Vec3& outward) {
    triangle(a, b, c, outward);
    triangle(a, c, d, outward);
  }
  const Vec3& at(int i) const { return vertices_[i]; }
  TriangleMesh build() { return TriangleMesh(std::move(vertices_), std::move(triangles_)); }

 private:
  std::vector<Vec3> vertices_;
  std::vector<std::array<int, 3>> triangles_;
};

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}

Vec3 radial(double phi) { return {std::cos(phi), std::sin(phi), 0.0}; }

// Ring of `segments` vertices at radius r and height z (a single apex when r == 0).
std::vector<int> ring(MeshAssembler& mesh, double r, double z, int segments) {
  if (r == 0.0) return std::vector<int>(segments, mesh.vertex({0.0, 0.0, z}));
  std::vector<int> ids(segments);
  for (int i = 0; i < segments; ++i)
    ids[i] = mesh.vertex(Vec3(0, 0, z) + r * radial(2.0 * kPi * i / segments));
  return ids;
}

// Joins two rings; `outward(i)` says which side faces out at segment i. Collapsed (apex) rings give
// single triangles.
template <typename Outward>
void join_rings(MeshAssembler& mesh, const std::vector<int>& lower, const std::vector<int>& upper,
                Outward outward) {
  const int n = static_cast<int>(lower.size());
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    const Vec3 out = outward(i);
    if (lower[i] == lower[j]) {
      mesh.triangle(lower[i], upper[i], upper[j], out);
    } else if (upper[i] == upper[j]) {
      mesh.triangle(lower[i], lower[j], upper[i], out);
    } else {
      mesh.quad(lower[i], lower[j], upper[j], upper[i], out);
    }
  }
}

void add_cap(MeshAssembler& mesh, const std::vector<int>& rim, double z, bool facing_up) {
  const int centre = mesh.vertex({0.0, 0.0, z});
  const Vec3 out(0.0, 0.0, facing_up ? 1.0 : -1.0);
  const int n = static_cast<int>(rim.size());
  for (int i = 0; i < n; ++i) mesh.triangle(centre, rim[i], rim[(i + 1) % n], out);
}

void check_screw(const ScrewSpec& s) {
  require(s.shaft_diameter > 0.0, "ScrewSpec: shaft_diameter must be positive");
  require(s.blade_outer_diameter > s.shaft_diameter,
          "ScrewSpec: blade_outer_diameter must exceed shaft_diameter");
  require(s.pitch > 0.0, "ScrewSpec: pitch must be positive");
  require(s.blade_thickness > 0.0 && s.blade_thickness < s.pitch,
          "ScrewSpec: blade_thickness must be positive and below the pitch");
  require(s.length > s.blade_thickness, "ScrewSpec: length must exceed blade_thickness");
  require(s.segments_per_turn >= 3, "ScrewSpec: segments_per_turn must be >= 3");
  require(s.radial_segments >= 1, "ScrewSpec: radial_segments must be >= 1");
}

void add_shaft(MeshAssembler& mesh, const ScrewSpec& s) {
  const double r = 0.5 * s.shaft_diameter;
  const int n = s.segments_per_turn;
  // Facets along a cylinder's axis are exact, so rows only need to be short enough for the grid:
  // as long as the blade's radial step, matching the blade's triangle size.
  const double row = 0.5 * (s.blade_outer_diameter - s.shaft_diameter) / s.radial_segments;
  const int rows = std::max(1, static_cast<int>(std::ceil(s.length / row - 1e-9)));
  std::vector<int> below = ring(mesh, r, 0.0, n);
  const std::vector<int> bottom = below;
  for (int k = 1; k <= rows; ++k) {
    std::vector<int> above = ring(mesh, r, s.length * k / rows, n);
    join_rings(mesh, below, above, [n](int i) { return radial(2.0 * kPi * (i + 0.5) / n); });
    below = std::move(above);
  }
  if (s.shaft_caps) {
    add_cap(mesh, bottom, 0.0, false);
    add_cap(mesh, below, s.length, true);
  }
}

void add_blade(MeshAssembler& mesh, const ScrewSpec& s) {
  const double r_in = 0.5 * s.shaft_diameter;
  const double r_out = 0.5 * s.blade_outer_diameter;
  const double lead = s.pitch / (2.0 * kPi);  // axial advance per radian
  const double half_t = 0.5 * s.blade_thickness;
  const double hand = s.right_handed ? 1.0 : -1.0;
  const double phi_begin = half_t / lead;
  const double phi_end = (s.length - half_t) / lead;
  const int steps = std::max(
      1, static_cast<int>(std::ceil((phi_end - phi_begin) / (2.0 * kPi) * s.segments_per_turn - 1e-9)));
  const int m = s.radial_segments;

  // ids[face][i][j]: face 0 upper (+t/2), 1 lower (-t/2); i angular step; j radial step.
  std::vector<std::vector<int>> ids[2];
  for (int face = 0; face < 2; ++face) {
    ids[face].assign(steps + 1, std::vector<int>(m + 1));
    const double offset = face == 0 ? half_t : -half_t;
    for (int i = 0; i <= steps; ++i) {
      const double phi = phi_begin + (phi_end - phi_begin) * i / steps;
      const Vec3 dir = radial(hand * phi);
      for (int j = 0; j <= m; ++j) {
        const double r = r_in + (r_out - r_in) * j / m;
        ids[face][i][j] = mesh.vertex(r * dir + Vec3(0.0, 0.0, lead * phi + offset));
      }
    }
  }
  const auto mid_phi = [&](int i) { return phi_begin + (phi_end - phi_begin) * (i + 0.5) / steps; };
  for (int i = 0; i < steps; ++i) {
    const Vec3 out_rim = radial(hand * mid_phi(i));
    for (int j = 0; j < m; ++j) {
      mesh.quad(ids[0][i][j], ids[0][i + 1][j], ids[0][i + 1][j + 1], ids[0][i][j + 1], Vec3::UnitZ());
      mesh.quad(ids[1][i][j], ids[1][i + 1][j], ids[1][i + 1][j + 1], ids[1][i][j + 1], -Vec3::UnitZ());
    }
    mesh.quad(ids[0][i][m], ids[0][i + 1][m], ids[1][i + 1][m], ids[1][i][m], out_rim);
  }
  // End faces lie in planes through the axis; they face away from the blade along the helix.
  const auto tangent = [hand](double phi) {
    return Vec3(hand * Vec3(-std::sin(hand * phi), std::cos(hand * phi), 0));
  };
  for (int j = 0; j < m; ++j) {
    mesh.quad(ids[0][0][j], ids[0][0][j + 1], ids[1][0][j + 1], ids[1][0][j], -tangent(phi_begin));
    mesh.quad(ids[0][steps][j], ids[0][steps][j + 1], ids[1][steps][j + 1], ids[1][steps][j],
              tangent(phi_end));
  }
}

}  // namespace

TriangleMesh box_mesh(const Vec3& lo, const Vec3& hi, bool open_top) {
  require((hi - lo).minCoeff() > 0.0, "box_mesh: hi must exceed lo along every axis");
  MeshAssembler mesh;
  int corner[2][2][2];
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j)
      for (int k = 0; k < 2; ++k)
        corner[i][j][k] = mesh.vertex({i ? hi.x() : lo.x(), j ? hi.y() : lo.y(), k ? hi.z() : lo.z()});
  for (int side = 0; side < 2; ++side) {
    const double s = side ? 1.0 : -1.0;
    mesh.quad(corner[side][0][0], corner[side][1][0], corner[side][1][1], corner[side][0][1], {s, 0, 0});
    mesh.quad(corner[0][side][0], corner[1][side][0], corner[1][side][1], corner[0][side][1], {0, s, 0});
    if (side == 1 && open_top) continue;
    mesh.quad(corner[0][0][side], corner[1][0][side], corner[1][1][side], corner[0][1][side], {0, 0, s});
  }
  return mesh.build();
}

TriangleMesh rectangle_mesh(const Vec3& centre, const Vec3& normal, const Vec3& u_axis, double half_u,
                            double half_v, int segments_u, int segments_v) {
  require(normal.norm() > 0.0, "rectangle_mesh: normal must be non-zero");
  const Vec3 n = normal.normalized();
  const Vec3 in_plane = u_axis - u_axis.dot(n) * n;
  require(in_plane.norm() > 1e-9 * u_axis.norm(),
          "rectangle_mesh: u_axis must not be parallel to the normal");
  require(half_u > 0.0 && half_v > 0.0, "rectangle_mesh: half_u and half_v must be positive");
  require(segments_u >= 1 && segments_v >= 1, "rectangle_mesh: segment counts must be >= 1");
  const Vec3 u = in_plane.normalized();
  const Vec3 v = n.cross(u);
  MeshAssembler mesh;
  std::vector<int> ids(static_cast<size_t>(segments_u + 1) * static_cast<size_t>(segments_v + 1));
  for (int b = 0; b <= segments_v; ++b)
    for (int a = 0; a <= segments_u; ++a)
      ids[b * (segments_u + 1) + a] = mesh.vertex(centre + (-1.0 + 2.0 * a / segments_u) * half_u * u +
                                                  (-1.0 + 2.0 * b / segments_v) * half_v * v);
  for (int b = 0; b < segments_v; ++b)
    for (int a = 0; a < segments_u; ++a) {
      const int i0 = b * (segments_u + 1) + a;
      const int i1 = i0 + segments_u + 1;
      mesh.quad(ids[i0], ids[i0 + 1], ids[i1 + 1], ids[i1], n);
    }
  return mesh.build();
}

TriangleMesh cylinder_shell_mesh(double radius, double z_min, double z_max, int segments,
                                 int axial_segments) {
  require(radius > 0.0, "cylinder_shell_mesh: radius must be positive");
  require(z_max > z_min, "cylinder_shell_mesh: z_max must exceed z_min");
  require(segments >= 3 && axial_segments >= 1,
          "cylinder_shell_mesh: need segments >= 3 and axial_segments >= 1");
  MeshAssembler mesh;
  std::vector<int> below = ring(mesh, radius, z_min, segments);
  for (int k = 1; k <= axial_segments; ++k) {
    std::vector<int> above = ring(mesh, radius, z_min + (z_max - z_min) * k / axial_segments, segments);
    join_rings(mesh, below, above, [segments](int i) { return radial(2.0 * kPi * (i + 0.5) / segments); });
    below = std::move(above);
  }
  return mesh.build();
}

TriangleMesh cone_shell_mesh(double radius_bottom, double radius_top, double z_bottom, double z_top,
                             int segments) {
  require(radius_bottom >= 0.0 && radius_top >= 0.0 && radius_bottom + radius_top > 0.0,
          "cone_shell_mesh: radii must be non-negative and not both zero");
  require(z_top > z_bottom, "cone_shell_mesh: z_top must exceed z_bottom");
  require(segments >= 3, "cone_shell_mesh: segments must be >= 3");
  MeshAssembler mesh;
  const std::vector<int> bottom = ring(mesh, radius_bottom, z_bottom, segments);
  const std::vector<int> top = ring(mesh, radius_top, z_top, segments);
  // Outward normal of a frustum: radial, tilted up where the shell narrows upwards.
  const double slope = (radius_bottom - radius_top) / (z_top - z_bottom);
  join_rings(mesh, bottom, top, [segments, slope](int i) {
    return Vec3(radial(2.0 * kPi * (i + 0.5) / segments) + Vec3(0, 0, slope));
  });
  return mesh.build();
}

TriangleMesh disc_mesh(double radius, double z, int segments, bool facing_up) {
  require(radius > 0.0, "disc_mesh: radius must be positive");
  require(segments >= 3, "disc_mesh: segments must be >= 3");
  MeshAssembler mesh;
  add_cap(mesh, ring(mesh, radius, z, segments), z, facing_up);
  return mesh.build();
}

TriangleMesh screw_blade_mesh(const ScrewSpec& spec) {
  check_screw(spec);
  MeshAssembler mesh;
  add_blade(mesh, spec);
  return mesh.build();
}

TriangleMesh screw_shaft_mesh(const ScrewSpec& spec) {
  check_screw(spec);
  MeshAssembler mesh;
  add_shaft(mesh, spec);
  return mesh.build();
}

TriangleMesh screw_auger_mesh(const ScrewSpec& spec) {
  check_screw(spec);
  MeshAssembler mesh;
  add_shaft(mesh, spec);
  add_blade(mesh, spec);
  return mesh.build();
}

}  // namespace demcal::dem
