#pragma once
// Shared scene pieces for the engine validation tests: the study's stem and steel materials.
#include <memory>

#include "dem/geometry/plane.hpp"
#include "dem/material.hpp"
#include "dem/system.hpp"

namespace demcal::dem::testing {

inline Material stem_material() { return Material{"stem", 615.0, 28.59e6, 10.43e6, 0.37}; }
inline Material steel_material() { return Material{"steel", 7850.0, 0.0, 7.94e10, 0.30}; }

// Materials stem (0) and steel (1) with the same pair properties for stem-stem and stem-steel.
inline MaterialTable stem_steel_table(const PairProperties& p) {
  MaterialTable t;
  const int stem = t.add(stem_material());
  const int steel = t.add(steel_material());
  t.set_pair(stem, stem, p);
  t.set_pair(stem, steel, p);
  t.set_pair(steel, steel, p);
  return t;
}

inline int add_floor(System& s, int material = 1) {
  return s.add_wall(Wall("floor", std::make_shared<PlaneGeometry>(Vec3(0, 0, 0), Vec3(0, 0, 1)), material));
}

}  // namespace demcal::dem::testing
