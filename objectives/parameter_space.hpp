#pragma once
// The calibrated parameters: each has a name for reports, the config key it sets in a rig, bounds, and
// optionally a fixed value (kept out of the optimisation) or a design coding (centre and step of a CCD).
// Optimizers work on the free vector; rigs see the full map of config values.
#include <Eigen/Core>
#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace demcal::objectives {

// name -> value, or config key -> value (see ParameterSpace::named / ParameterSpace::config_values).
using ParameterMap = std::map<std::string, double>;

struct Parameter {
  std::string name;
  std::string key;  // dotted config key, e.g. "contact.stem-stem.static_friction"
  double lower = 0.0;
  double upper = 1.0;
  std::optional<double> fixed;
  // Design coding coded = (x - centre) / step; without it the box [lower, upper] maps to [-1, 1].
  std::optional<double> coded_centre;
  std::optional<double> coded_step;
};

class ParameterSpace {
 public:
  ParameterSpace() = default;
  explicit ParameterSpace(std::vector<Parameter> parameters);

  // Throws std::invalid_argument naming the parameter when its definition is inconsistent.
  void add(Parameter p);

  const std::vector<Parameter>& parameters() const { return parameters_; }
  std::size_t size() const { return parameters_.size(); }
  std::size_t free_size() const { return free_.size(); }
  const std::vector<std::size_t>& free_indices() const { return free_; }
  std::vector<std::string> free_names() const;
  const Parameter& parameter(const std::string& name) const;  // throws naming the unknown parameter
  const Parameter& free_parameter(std::size_t i) const { return parameters_[free_[i]]; }

  Eigen::VectorXd lower() const;  // free parameters only
  Eigen::VectorXd upper() const;
  Eigen::VectorXd centre() const;  // design centre if coded, else the middle of the box

  // Free vector -> every parameter (fixed ones at their value), keyed by name or by config key.
  ParameterMap named(const Eigen::VectorXd& free) const;
  ParameterMap config_values(const Eigen::VectorXd& free) const;
  // Named map -> free vector; fixed parameters may be absent, free ones must be present.
  Eigen::VectorXd free_vector(const ParameterMap& named_values) const;

  // Natural <-> unit box [0, 1]^n (what the optimizers search, so steps are comparable).
  Eigen::VectorXd to_unit(const Eigen::VectorXd& natural) const;
  Eigen::VectorXd from_unit(const Eigen::VectorXd& unit) const;
  // Natural <-> coded: design coding where given, else [-1, 1] over the bounds.
  Eigen::VectorXd to_coded(const Eigen::VectorXd& natural) const;
  Eigen::VectorXd from_coded(const Eigen::VectorXd& coded) const;

  Eigen::VectorXd clamp(const Eigen::VectorXd& natural) const;
  bool contains(const Eigen::VectorXd& natural) const;
  // Throws std::invalid_argument naming the first parameter outside its bounds (or a size mismatch).
  void check_inside(const Eigen::VectorXd& natural) const;

 private:
  void check_size(const Eigen::VectorXd& v, const char* what) const;
  double coded_centre(const Parameter& p) const;
  double coded_step(const Parameter& p) const;

  std::vector<Parameter> parameters_;
  std::vector<std::size_t> free_;
};

}  // namespace demcal::objectives
