#include "dem/clump_template.hpp"

#include <algorithm>
#include <limits>

namespace demcal::dem {

void ClumpTemplate::update_bounding_radius() {
  bounding_radius = 0.0;
  for (const auto& m : members) bounding_radius = std::max(bounding_radius, m.offset.norm() + m.radius);
}

double ClumpTemplate::min_member_radius() const {
  double r = std::numeric_limits<double>::infinity();
  for (const auto& m : members) r = std::min(r, m.radius);
  return r;
}

ClumpTemplate sphere_template(double radius, double density, std::string name) {
  ClumpTemplate t;
  t.name = std::move(name);
  t.members.push_back({Vec3::Zero(), radius});
  t.mass = density * 4.0 / 3.0 * kPi * radius * radius * radius;
  const double i = 0.4 * t.mass * radius * radius;
  t.principal_inertia = Vec3(i, i, i);
  t.update_bounding_radius();
  return t;
}

}  // namespace demcal::dem
