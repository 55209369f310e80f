#include "optimizers/strategies/identifiability.hpp"

#include <cmath>
#include <cstdio>
#include <set>

#include "optimizers/direct/jacobian_rank.hpp"

namespace demcal::optimizers {

namespace {

std::string list_names(const std::vector<std::string>& names) {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0) out += i + 1 == names.size() ? " and " : ", ";
    out += names[i];
  }
  return out;
}

std::string number(double v, const char* format = "%.3g") {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, format, v);
  return buffer;
}

// "contact.stem-stem.static_friction" -> "stem-stem"; anything else -> "".
std::string contact_pair(const std::string& key) {
  const std::string prefix = "contact.";
  if (key.rfind(prefix, 0) != 0) return "";
  const auto dot = key.find('.', prefix.size());
  return dot == std::string::npos ? "" : key.substr(prefix.size(), dot - prefix.size());
}

std::string property(const std::string& key) {
  const auto dot = key.rfind('.');
  return dot == std::string::npos ? key : key.substr(dot + 1);
}

}  // namespace

std::vector<std::string> suggest_observables(const std::vector<std::string>& parameter_keys) {
  std::set<std::string> pairs;
  std::set<std::string> steel_properties;
  bool other = false;
  for (const auto& key : parameter_keys) {
    const std::string pair = contact_pair(key);
    if (pair.empty()) {
      other = true;
      continue;
    }
    pairs.insert(pair);
    if (pair == "stem-steel") steel_properties.insert(property(key));
  }
  std::vector<std::string> out;
  if (pairs.count("stem-stem"))
    out.push_back(
        "stem-stem: a second repose condition (another cylinder lift speed or cylinder size, which changes "
        "the impact energy in the heap and so the weight of restitution against friction), a shear-box test "
        "or an angle-of-emptying (discharge) test, which loads the stem-stem contacts in sliding rather than "
        "in heaping, or the screw conveyor's mass flow (rig 'screw', observable mass_flow_kg_s)");
  if (pairs.count("stem-steel")) {
    std::string text = "stem-steel: a test that isolates ";
    std::vector<std::string> tests;
    if (steel_properties.count("restitution"))
      tests.push_back("restitution (rebound from a second drop height)");
    if (steel_properties.count("static_friction"))
      tests.push_back("static friction (sliding angle at another tilt rate or with a heavier piece)");
    if (steel_properties.count("rolling_friction"))
      tests.push_back("rolling friction (rolling distance from another incline length or angle)");
    out.push_back(text + (tests.empty() ? "one parameter at a time" : list_names(tests)));
  }
  for (const auto& pair : pairs)
    if (pair != "stem-stem" && pair != "stem-steel")
      out.push_back(pair + ": a test whose response depends on these " + pair +
                    " parameters in another ratio");
  if (other)
    out.push_back("a measurement whose response depends on the remaining parameters in another ratio");
  return out;
}

Identifiability assess_identifiability(const Eigen::MatrixXd& jacobian_unit,
                                       const objectives::ParameterSpace& space, double rank_tolerance) {
  Identifiability id;
  id.assessed = true;
  id.parameters = space.free_names();
  const JacobianRank rank = analyse_jacobian(jacobian_unit, rank_tolerance);
  id.singular_values = rank.singular_values;
  id.rank = rank.rank;
  id.identifiable = rank.full_rank();
  id.null_directions = rank.null_directions;

  const auto n = static_cast<Eigen::Index>(space.free_size());
  const Eigen::Index m = jacobian_unit.rows();
  std::vector<std::string> keys;
  for (Eigen::Index i = 0; i < n; ++i) {
    double share = 0.0;
    for (Eigen::Index k = 0; k < id.null_directions.cols(); ++k)
      share = std::max(share, std::abs(id.null_directions(i, k)));
    if (share > kNullShare) {
      id.unidentified.push_back(id.parameters[static_cast<std::size_t>(i)]);
      keys.push_back(space.free_parameter(static_cast<std::size_t>(i)).key);
    }
  }

  // Directions that the data see, but barely: reported, not counted as unseen.
  const double largest = id.singular_values.size() > 0 ? id.singular_values[0] : 0.0;
  const bool weak = largest > 0.0 && id.rank > 0 && id.singular_values[id.rank - 1] < kWeakRatio * largest;

  std::string s;
  if (id.identifiable) {
    s = "All " + std::to_string(n) + " free parameters are locally identifiable from the " +
        std::to_string(m) + " measurements (Jacobian rank " + std::to_string(id.rank) + " of " +
        std::to_string(n) + ").";
    if (weak)
      s += " The smallest singular value is only " + number(id.singular_values[id.rank - 1] / largest) +
           " of the largest, so at least one combination is weakly determined.";
  } else {
    const Eigen::Index unseen = n - id.rank;
    s = "Not identifiable: " + std::to_string(m) + " measurements against " + std::to_string(n) +
        " free parameters; the Jacobian has rank " + std::to_string(id.rank) + ", so " +
        std::to_string(unseen) + " parameter direction" + (unseen == 1 ? "" : "s") + " change" +
        (unseen == 1 ? "s" : "") + " no residual.";
    if (!id.unidentified.empty()) {
      const long seen = static_cast<long>(id.unidentified.size()) - static_cast<long>(unseen);
      s += " The measurements cannot fix " + list_names(id.unidentified) + " separately: " +
           (seen > 0 ? "they fix only " + std::to_string(seen) + " combination" + (seen == 1 ? "" : "s") +
                           " of them"
                     : "they do not see them at all") +
           ", and the reported values are one member of a whole set of equally good settings.";
    }
    for (Eigen::Index k = 0; k < id.null_directions.cols(); ++k) {
      s += " Unseen direction " + std::to_string(k + 1) + " (unit box):";
      for (Eigen::Index i = 0; i < n; ++i) {
        if (std::abs(id.null_directions(i, k)) <= 0.05) continue;
        s.append(" ").append(number(id.null_directions(i, k), "%+.2f"));
        s.append(" ").append(id.parameters[static_cast<std::size_t>(i)]);
      }
      s += ".";
    }
    id.suggestions = suggest_observables(keys);
  }
  id.statement = s;
  return id;
}

Identifiability identifiability_from_solution_set(const objectives::ParameterSpace& space,
                                                  const std::vector<std::string>& factor_parameters,
                                                  bool unique, bool empty, const Eigen::VectorXd& extent_min,
                                                  const Eigen::VectorXd& extent_max,
                                                  const std::string& response_label, double target) {
  Identifiability id;
  id.assessed = true;
  id.parameters = factor_parameters;
  id.identifiable = unique && !empty;
  id.rank = -1;  // no Jacobian: judged from the solution set
  std::vector<std::string> keys;
  if (empty) {
    id.statement =
        "The response surface reaches " + response_label + " = " + number(target, "%.4g") +
        " nowhere inside the design's range, so the stem-stem stage found no solution; the pick is the "
        "design run closest to the target.";
    return id;
  }
  if (unique) {
    id.statement = "The settings that reproduce " + response_label + " = " + number(target, "%.4g") +
                   " form a single point within the design's range.";
    return id;
  }
  std::string s = "Not identifiable: one response (" + response_label + " = " + number(target, "%.4g") +
                  ") for " + std::to_string(factor_parameters.size()) +
                  " parameters. The settings on the fitted response surface that reproduce it form a whole "
                  "surface spanning";
  for (std::size_t j = 0; j < factor_parameters.size(); ++j) {
    const auto i = static_cast<Eigen::Index>(j);
    s += std::string(j == 0 ? " " : (j + 1 == factor_parameters.size() ? " and " : ", ")) +
         factor_parameters[j] + " " + number(extent_min[i], "%.3g") + ".." + number(extent_max[i], "%.3g");
    id.unidentified.push_back(factor_parameters[j]);
    keys.push_back(space.parameter(factor_parameters[j]).key);
  }
  s += "; the pick (closest to the design centre) is one member of that set, not the answer.";
  id.statement = s;
  id.suggestions = suggest_observables(keys);
  return id;
}

}  // namespace demcal::optimizers
