#pragma once
// A rigid body's shape: member spheres in the body's principal frame plus the body's true mass
// properties. Mass and inertia come from the shape the members approximate (e.g. a solid cylinder),
// never from summing overlapping spheres.
#include <string>
#include <vector>

#include "dem/math.hpp"

namespace demcal::dem {

struct MemberSphere {
  Vec3 offset;    // centre in the body's principal frame (centre of mass at the origin), m
  double radius;  // m
};

struct ClumpTemplate {
  std::string name;
  std::vector<MemberSphere> members;
  double mass = 0.0;                // kg
  Vec3 principal_inertia{0, 0, 0};  // kg m^2 about the principal axes (body x, y, z)
  double bounding_radius = 0.0;     // max |offset| + radius, m

  void update_bounding_radius();
  double min_member_radius() const;
};

// A single sphere of density rho.
ClumpTemplate sphere_template(double radius, double density, std::string name = "sphere");

}  // namespace demcal::dem
