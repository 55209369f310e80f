#pragma once
// What every rig reads the same way from its config: materials, the contact-pair table, engine
// settings and the stem particle model. Keys:
//
//   [materials.<name>]   density, youngs_modulus and/or shear_modulus, poisson_ratio
//   [contact.<a>-<b>]    restitution, static_friction, rolling_friction,
//                        cohesion_energy_density (J/m^3, default 0), restitution_velocity_scale (m/s, 0 =
//                        off)
//   [engine]             rayleigh_fraction (0.2), timestep (s, 0 = from Rayleigh), force_timestep,
//                        rolling_model ("constant_torque" | "elastic_plastic" | "none"),
//                        rolling_arm ("across_spin" | "centre_of_mass"),
//                        restitution_model ("exact_hertz" | "linear_formula"), skin (m, 0 = auto)
//   [particle]           material ("stem"), resolution ("paper" | "fine" | "medium" | "coarse" | "chain"),
//                        diameter (m), lengths (m, list), length_weights, diameter_cv,
//                        skin_sphere_diameter (m, overrides the preset), flat_ends
#include <string>
#include <vector>

#include "dem/material.hpp"
#include "dem/stem_model.hpp"
#include "dem/system.hpp"
#include "experiments/config.hpp"

namespace demcal::experiments {

struct ParticleModel {
  std::string material = "stem";
  dem::StemResolution resolution = dem::StemResolution::coarse;
  dem::StemPopulation population;
  double skin_sphere_diameter = 0;  // 0 = preset
  bool flat_ends = true;
  // The stem template of a piece of this diameter and length.
  dem::ClumpTemplate stem(double diameter, double length, double density) const;
};

struct Scene {
  dem::MaterialTable materials;
  dem::SystemSettings settings;
  ParticleModel particle;
  int material(const std::string& name) const { return materials.index(name); }
};

// Reads the common tables; `threads` goes to the engine settings.
Scene read_scene(const Config& cfg, int threads);

}  // namespace demcal::experiments
