#pragma once
// Per-material elastic properties and the per-pair contact coefficients of the contact law.
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace demcal::dem {

struct Material {
  std::string name;
  double density = 0.0;         // kg/m^3
  double youngs_modulus = 0.0;  // Pa
  double shear_modulus = 0.0;   // Pa
  double poisson_ratio = 0.0;
  // Fills whichever of E and G is zero from the other via G = E / (2 (1 + nu)).
  void complete_elastic_constants();
};

// Coefficients of one material pair. The extension fields default to "off" so that the
// base Hertz-Mindlin law is unchanged unless a config enables an effect.
struct PairProperties {
  double restitution = 0.5;
  double static_friction = 0.5;
  double rolling_friction = 0.0;
  // Extensions (0 = off).
  double cohesion_energy_density = 0.0;     // J/m^3, linear cohesion F = k * contact area (EDEM-style)
  double restitution_velocity_scale = 0.0;  // m/s: e(v) = e0 / (1 + (v/v0)^2)^(1/4)... see contact_law.hpp
};

class MaterialTable {
 public:
  int add(Material m);
  int index(const std::string& name) const;  // throws std::out_of_range naming the material
  const Material& operator[](int i) const { return materials_.at(i); }
  int size() const { return static_cast<int>(materials_.size()); }
  void set_pair(int a, int b, const PairProperties& p);
  const PairProperties& pair(int a, int b) const;  // throws if the pair was never set
  bool has_pair(int a, int b) const;

 private:
  std::vector<Material> materials_;
  std::map<std::pair<int, int>, PairProperties> pairs_;
};

}  // namespace demcal::dem
