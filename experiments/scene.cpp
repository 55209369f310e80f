#include "experiments/scene.hpp"

#include <limits>

namespace demcal::experiments {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

dem::MaterialTable read_materials(const Config& cfg) {
  dem::MaterialTable table;
  if (!cfg.has("materials")) throw ConfigError(cfg.origin() + ": missing table [materials]");
  for (const std::string& name : cfg.children("materials")) {
    const std::string k = "materials." + name + ".";
    dem::Material m;
    m.name = name;
    m.density = cfg.get_double(k + "density", Range{1e-3, 1e6, "a density in kg/m^3"});
    m.poisson_ratio = cfg.get_double(k + "poisson_ratio", Range{0.0, 0.5, "a Poisson ratio in [0, 0.5]"});
    m.youngs_modulus = cfg.get_double(k + "youngs_modulus", 0.0, Range{0.0, kInf, "a modulus in Pa >= 0"});
    m.shear_modulus = cfg.get_double(k + "shear_modulus", 0.0, Range{0.0, kInf, "a modulus in Pa >= 0"});
    if (m.youngs_modulus <= 0 && m.shear_modulus <= 0)
      throw ConfigError(cfg.origin() + ": materials." + name + " needs youngs_modulus or shear_modulus");
    table.add(m);
  }
  if (!cfg.has("contact")) throw ConfigError(cfg.origin() + ": missing table [contact]");
  for (const std::string& pair : cfg.children("contact")) {
    const auto dash = pair.find('-');
    if (dash == std::string::npos)
      throw ConfigError(cfg.origin() + ": contact." + pair +
                        ": expected a table named <materialA>-<materialB>");
    const std::string a = pair.substr(0, dash), b = pair.substr(dash + 1);
    int ia = 0, ib = 0;
    try {
      ia = table.index(a);
      ib = table.index(b);
    } catch (const std::out_of_range& e) {
      throw ConfigError(cfg.origin() + ": contact." + pair + ": " + e.what() +
                        " (define it under [materials])");
    }
    const std::string k = "contact." + pair + ".";
    dem::PairProperties p;
    p.restitution =
        cfg.get_double(k + "restitution", Range{1e-6, 1.0, "a restitution coefficient in (0, 1]"});
    p.static_friction =
        cfg.get_double(k + "static_friction", Range{0.0, 10.0, "a friction coefficient >= 0"});
    p.rolling_friction =
        cfg.get_double(k + "rolling_friction", Range{0.0, 10.0, "a rolling friction coefficient >= 0"});
    p.cohesion_energy_density =
        cfg.get_double(k + "cohesion_energy_density", 0.0, Range{0.0, kInf, "J/m^3 >= 0"});
    p.restitution_velocity_scale =
        cfg.get_double(k + "restitution_velocity_scale", 0.0, Range{0.0, kInf, "m/s >= 0"});
    table.set_pair(ia, ib, p);
  }
  return table;
}

dem::SystemSettings read_engine(const Config& cfg, int threads) {
  dem::SystemSettings s;
  s.threads = threads;
  s.rayleigh_fraction =
      cfg.get_double("engine.rayleigh_fraction", 0.2, Range{1e-4, 1.0, "a fraction in (0, 1]"});
  s.timestep =
      cfg.get_double("engine.timestep", 0.0, Range{0.0, 1.0, "a time step in s (0 = from Rayleigh)"});
  s.force_timestep = cfg.get_bool("engine.force_timestep", false);
  s.skin = cfg.get_double("engine.skin", 0.0, Range{0.0, 1.0, "a skin distance in m (0 = auto)"});
  const std::int64_t sort_every = cfg.get_int("engine.sort_every", 1000);
  if (sort_every < 0 || sort_every > 1000000000)
    throw ConfigError(cfg.origin() +
                      ": engine.sort_every: expected steps between spatial re-sorts, >= 0 (0 = never)");
  s.sort_every = static_cast<int>(sort_every);
  s.sphere_orientation = cfg.get_bool("engine.sphere_orientation", true);
  const std::string rolling = cfg.get_choice(
      "engine.rolling_model", {"constant_torque", "elastic_plastic", "none"}, "constant_torque");
  s.rolling = rolling == "none"              ? dem::RollingModel::kNone
              : rolling == "elastic_plastic" ? dem::RollingModel::kElasticPlastic
                                             : dem::RollingModel::kConstantTorque;
  const std::string arm =
      cfg.get_choice("engine.rolling_arm", {"across_spin", "centre_of_mass"}, "across_spin");
  s.rolling_arm = arm == "centre_of_mass" ? dem::RollingArm::kCentreOfMass : dem::RollingArm::kAcrossSpin;
  const std::string rest =
      cfg.get_choice("engine.restitution_model", {"exact_hertz", "linear_formula"}, "exact_hertz");
  s.restitution_model =
      rest == "linear_formula" ? dem::RestitutionModel::kLinearFormula : dem::RestitutionModel::kExactHertz;
  return s;
}

ParticleModel read_particle(const Config& cfg) {
  ParticleModel p;
  p.material = cfg.get_string("particle.material", "stem");
  const auto names = dem::stem_resolution_names();
  std::vector<std::string> allowed(names.begin(), names.end());
  p.resolution = dem::parse_stem_resolution(cfg.get_choice("particle.resolution", allowed, "coarse"));
  p.population.diameter_mean = cfg.get_double("particle.diameter", 7e-3, Range{1e-5, 1.0, "a diameter in m"});
  p.population.diameter_cv = cfg.get_double("particle.diameter_cv", 0.0, Range{0.0, 0.3, "a CV in [0, 0.3]"});
  p.population.lengths = cfg.get_double_array("particle.lengths", {0.010, 0.015, 0.020});
  p.population.weights =
      cfg.get_double_array("particle.length_weights", std::vector<double>(p.population.lengths.size(), 1.0));
  if (p.population.weights.size() != p.population.lengths.size())
    throw ConfigError(cfg.origin() +
                      ": particle.length_weights: expected one weight per entry of particle.lengths");
  for (double l : p.population.lengths)
    if (!(l > 0 && l < 1))
      throw ConfigError(cfg.origin() + ": particle.lengths: expected lengths in m in (0, 1)");
  p.skin_sphere_diameter =
      cfg.get_double("particle.skin_sphere_diameter", 0.0, Range{0.0, 0.1, "a diameter in m (0 = preset)"});
  p.flat_ends = cfg.get_bool("particle.flat_ends", true);
  return p;
}

}  // namespace

dem::ClumpTemplate ParticleModel::stem(double diameter, double length, double density) const {
  dem::StemModelSpec spec = dem::stem_preset(resolution, diameter, length, density);
  if (skin_sphere_diameter > 0) spec.skin_sphere_diameter = skin_sphere_diameter;
  if (resolution != dem::StemResolution::chain) spec.flat_ends = flat_ends;  // a chain's ends are its spheres
  return dem::make_stem(spec);
}

Scene read_scene(const Config& cfg, int threads) {
  Scene s;
  s.materials = read_materials(cfg);
  s.settings = read_engine(cfg, threads);
  s.particle = read_particle(cfg);
  s.materials.index(s.particle.material);  // must exist
  return s;
}

}  // namespace demcal::experiments
