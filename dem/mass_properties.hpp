#pragma once
// Mass properties of rigid shapes: the analytic solid cylinder that stem templates take their mass
// from, and the union of overlapping spheres for arbitrary user clumps (overlaps counted once).
#include <string>
#include <vector>

#include "dem/clump_template.hpp"
#include "dem/math.hpp"

namespace demcal::dem {

struct MassProperties {
  double volume = 0.0;           // m^3
  double mass = 0.0;             // kg
  Vec3 centre_of_mass{0, 0, 0};  // m, in the frame of the input
  Mat3 inertia = Mat3::Zero();   // kg m^2 about the centre of mass, axes of the input frame
};

// Solid cylinder with its axis along z and its centre at the origin.
MassProperties solid_cylinder(double diameter, double length, double density);

// Union of the spheres: each point covered by one or more spheres counts once. Integrates on a
// regular grid of square columns of side `voxel` in x and y, exactly along z over the merged chords
// of the spheres that cross each column, so the result is deterministic and converges as voxel -> 0.
// voxel <= 0 picks a side from the smallest radius and the extent of the set (see the .cpp).
MassProperties union_of_spheres(const std::vector<MemberSphere>& spheres, double density, double voxel = 0.0);

// A rigid body made of the given spheres with mass properties of their union: members are moved to
// the principal frame (centre of mass at the origin, axes along the eigenvectors of the inertia
// tensor, principal moments in ascending order, right-handed).
ClumpTemplate make_clump_from_spheres(const std::vector<MemberSphere>& members, double density,
                                      std::string name = "clump", double voxel = 0.0);

}  // namespace demcal::dem
