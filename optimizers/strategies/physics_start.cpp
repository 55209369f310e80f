#include "optimizers/strategies/physics_start.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <functional>
#include <optional>

#include "experiments/rig.hpp"
#include "optimizers/direct/closed_form_inverses.hpp"

namespace demcal::optimizers {

namespace {

// What the start needs of a rig's config: its kind and the geometry the inverses use. The defaults are
// the rigs' own (experiments/rigs/*.cpp), used when the study was loaded without its rig configs.
struct RigFacts {
  std::string kind;
  std::string piece_material = "stem";
  std::string plate_material = "steel";
  double drop_height = 0.200;       // m
  double incline_deg = 20.0;        // degrees
  double incline_distance = 0.030;  // m
};

RigFacts facts_of(const StudyDefinition& def, const std::string& rig_id) {
  RigFacts f;
  f.kind = rig_id;
  const auto it = def.rig_configs.find(rig_id);
  if (it == def.rig_configs.end()) return f;
  const experiments::Config& cfg = it->second;
  try {
    f.kind = experiments::rig_name(cfg);
  } catch (const std::exception&) {
    return f;  // a config without a rig name: the rig's id stands for its kind
  }
  if (f.kind != "drop" && f.kind != "slide" && f.kind != "roll" && f.kind != "repose") return f;
  f.piece_material = cfg.get_string("particle.material", f.piece_material);
  f.plate_material = cfg.get_string("rig.plate_material", f.plate_material);
  if (f.kind == "drop") f.drop_height = cfg.get_double("rig.drop_height", f.drop_height);
  if (f.kind == "roll") {
    f.incline_deg = cfg.get_double("rig.incline_deg", f.incline_deg);
    f.incline_distance = cfg.get_double("rig.incline_distance", f.incline_distance);
  }
  return f;
}

// Index of the free parameter at contact.<a>-<b>.<property> (either order of the pair).
std::optional<std::size_t> free_parameter_at(const objectives::ParameterSpace& space, const std::string& a,
                                             const std::string& b, const std::string& property) {
  const std::string k1 = "contact." + a + "-" + b + "." + property;
  const std::string k2 = "contact." + b + "-" + a + "." + property;
  for (std::size_t i = 0; i < space.free_size(); ++i) {
    const auto& key = space.free_parameter(i).key;
    if (key == k1 || key == k2) return i;
  }
  return std::nullopt;
}

struct Inverse {
  std::string pair_of;  // "plate": piece-plate contact; "piece": piece-piece
  std::string property;
  std::string formula;
  std::function<double(double measured, const RigFacts&)> invert;
};

// By rig kind and observable.
std::optional<Inverse> inverse_for(const std::string& kind, const std::string& observable) {
  if (kind == "drop" && observable == "rebound_height_mm")
    return Inverse{"plate", "restitution", "e = sqrt(h'/h)", [](double mm, const RigFacts& f) {
                     return restitution_from_rebound(std::max(0.0, mm) * 1e-3, f.drop_height);
                   }};
  if (kind == "slide" && observable == "sliding_angle_deg")
    return Inverse{"plate", "static_friction", "mu_s = tan(alpha)", [](double deg, const RigFacts&) {
                     return static_friction_from_sliding_angle(std::clamp(deg, 0.0, 89.0));
                   }};
  if (kind == "roll" && observable == "rolling_distance_mm")
    return Inverse{"plate", "rolling_friction", "mu_r = S sin(beta) / (S cos(beta) + L)",
                   [](double mm, const RigFacts& f) {
                     return rolling_friction_from_rolling_distance(std::max(0.0, mm) * 1e-3, f.incline_deg,
                                                                   f.incline_distance);
                   }};
  if (kind == "repose" && observable == "repose_angle_deg")
    return Inverse{"piece", "static_friction", "mu_s = tan(theta)", [](double deg, const RigFacts&) {
                     return static_friction_from_repose_angle(std::clamp(deg, 0.0, 89.0));
                   }};
  return std::nullopt;
}

std::string number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.4g", v);
  return text;
}

}  // namespace

std::string to_string(StartKind kind) { return kind == StartKind::physics ? "physics" : "centre"; }

StartPoint physics_start(const StudyDefinition& def, const objectives::Study& study) {
  const auto& space = study.space;
  StartPoint start;
  start.x = space.centre();
  start.sources.assign(space.free_size(), "centre of the range");
  for (const auto& m : study.measurements) {
    if (!std::isfinite(m.value)) continue;
    const RigFacts facts = facts_of(def, m.rig);
    const auto inverse = inverse_for(facts.kind, m.observable);
    if (!inverse) continue;
    const std::string& other = inverse->pair_of == "plate" ? facts.plate_material : facts.piece_material;
    const auto i = free_parameter_at(space, facts.piece_material, other, inverse->property);
    if (!i) continue;
    const auto& p = space.free_parameter(*i);
    const double raw = inverse->invert(m.value, facts);
    const double value = std::clamp(raw, p.lower, p.upper);
    start.x[static_cast<Eigen::Index>(*i)] = value;
    start.sources[*i] = m.label() + " = " + number(m.value) + ": " + inverse->formula + " = " + number(raw) +
                        (value != raw ? ", clamped to " + number(value) : "");
  }
  return start;
}

StartPoint direct_start(const StudyDefinition& def, const objectives::Study& study, StartKind kind,
                        const objectives::ParameterMap& values) {
  const auto& space = study.space;
  StartPoint start;
  if (kind == StartKind::physics) {
    start = physics_start(def, study);
  } else {
    start.x = space.centre();
    start.sources.assign(space.free_size(), "centre of the range");
  }
  for (std::size_t i = 0; i < space.free_size(); ++i) {
    const auto& p = space.free_parameter(i);
    if (auto it = values.find(p.name); it != values.end()) {
      start.x[static_cast<Eigen::Index>(i)] = it->second;
      start.sources[i] = "given in the study";
    }
  }
  return start;
}

}  // namespace demcal::optimizers
