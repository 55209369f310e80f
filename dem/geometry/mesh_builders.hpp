#pragma once
// Triangle meshes of the rigs' parts. Every builder shares vertices between adjacent triangles (so
// contacts over edges are reported once) and orients triangles outward (right-hand rule).
#include "dem/geometry/triangle_mesh.hpp"

namespace demcal::dem {

// Axis-aligned box [lo, hi]; `open_top` leaves out the face at z = hi.z (a container).
TriangleMesh box_mesh(const Vec3& lo, const Vec3& hi, bool open_top = false);

// Flat plate centre + a*u + b*v, |a| <= half_u, |b| <= half_v (as RectangleGeometry), facing `normal`.
TriangleMesh rectangle_mesh(const Vec3& centre, const Vec3& normal, const Vec3& u_axis, double half_u,
                            double half_v, int segments_u = 1, int segments_v = 1);

// Open shell about the local z axis, no caps.
TriangleMesh cylinder_shell_mesh(double radius, double z_min, double z_max, int segments = 64,
                                 int axial_segments = 1);

// Open frustum (a funnel) about the local z axis; a zero radius closes that end in an apex.
TriangleMesh cone_shell_mesh(double radius_bottom, double radius_top, double z_bottom, double z_top,
                             int segments = 64);

// Flat disc in the plane z = const, facing +z (or -z).
TriangleMesh disc_mesh(double radius, double z, int segments = 64, bool facing_up = true);

// Screw-conveyor auger along the local z axis from z = 0 to z = length. The blade is a thick
// helicoid: faces z = pitch*phi/(2 pi) +- thickness/2 between the shaft and the outer radius, joined by
// the outer rim strip and closed at both ends; phi runs so that the blade stays within [0, length].
// Thickness is measured along the axis.
struct ScrewSpec {
  double blade_outer_diameter = 0.080;  // m
  double shaft_diameter = 0.032;        // m
  double pitch = 0.080;                 // m per turn
  double blade_thickness = 0.0035;      // m
  double length = 1.0;                  // m
  int segments_per_turn = 72;
  int radial_segments = 4;
  bool right_handed = true;  // phi increases counter-clockwise about +z as z increases
  bool shaft_caps = true;
};

TriangleMesh screw_blade_mesh(const ScrewSpec& spec);
TriangleMesh screw_shaft_mesh(const ScrewSpec& spec);
TriangleMesh screw_auger_mesh(const ScrewSpec& spec);  // shaft and blade together

}  // namespace demcal::dem
