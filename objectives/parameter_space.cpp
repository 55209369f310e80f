#include "objectives/parameter_space.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace demcal::objectives {

namespace {

std::string describe(const Parameter& p) { return "parameter '" + p.name + "'"; }

std::string format(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

}  // namespace

ParameterSpace::ParameterSpace(std::vector<Parameter> parameters) {
  for (auto& p : parameters) add(std::move(p));
}

void ParameterSpace::add(Parameter p) {
  if (p.name.empty()) throw std::invalid_argument("parameter with config key '" + p.key + "' has no name");
  if (p.key.empty()) throw std::invalid_argument(describe(p) + " has no config key");
  for (const auto& q : parameters_) {
    if (q.name == p.name) throw std::invalid_argument(describe(p) + " is defined twice");
    if (q.key == p.key)
      throw std::invalid_argument(describe(p) + " sets config key '" + p.key +
                                  "' already set by parameter '" + q.name + "'");
  }
  if (!std::isfinite(p.lower) || !std::isfinite(p.upper) || !(p.lower < p.upper))
    throw std::invalid_argument(describe(p) + ": expected finite bounds with lower < upper, got [" +
                                format(p.lower) + ", " + format(p.upper) + "]");
  if (p.fixed && !(*p.fixed >= p.lower && *p.fixed <= p.upper))
    throw std::invalid_argument(describe(p) + ": fixed value " + format(*p.fixed) + " is outside [" +
                                format(p.lower) + ", " + format(p.upper) + "]");
  if (p.coded_centre.has_value() != p.coded_step.has_value())
    throw std::invalid_argument(describe(p) + ": a design coding needs both centre and step");
  if (p.coded_step && !(std::isfinite(*p.coded_step) && *p.coded_step > 0.0))
    throw std::invalid_argument(describe(p) + ": coded step must be positive, got " + format(*p.coded_step));
  if (p.coded_centre && !std::isfinite(*p.coded_centre))
    throw std::invalid_argument(describe(p) + ": coded centre must be finite");
  if (!p.fixed) free_.push_back(parameters_.size());
  parameters_.push_back(std::move(p));
}

std::vector<std::string> ParameterSpace::free_names() const {
  std::vector<std::string> names;
  for (auto i : free_) names.push_back(parameters_[i].name);
  return names;
}

const Parameter& ParameterSpace::parameter(const std::string& name) const {
  for (const auto& p : parameters_)
    if (p.name == name) return p;
  std::string known;
  for (const auto& p : parameters_) known += (known.empty() ? "" : ", ") + p.name;
  throw std::invalid_argument("unknown parameter '" + name + "' (known: " + known + ")");
}

Eigen::VectorXd ParameterSpace::lower() const {
  Eigen::VectorXd v(free_.size());
  for (std::size_t i = 0; i < free_.size(); ++i) v[i] = parameters_[free_[i]].lower;
  return v;
}

Eigen::VectorXd ParameterSpace::upper() const {
  Eigen::VectorXd v(free_.size());
  for (std::size_t i = 0; i < free_.size(); ++i) v[i] = parameters_[free_[i]].upper;
  return v;
}

Eigen::VectorXd ParameterSpace::centre() const {
  Eigen::VectorXd v(free_.size());
  for (std::size_t i = 0; i < free_.size(); ++i) v[i] = coded_centre(parameters_[free_[i]]);
  return v;
}

void ParameterSpace::check_size(const Eigen::VectorXd& v, const char* what) const {
  if (static_cast<std::size_t>(v.size()) != free_.size())
    throw std::invalid_argument(std::string(what) + ": expected " + std::to_string(free_.size()) +
                                " free parameter values, got " + std::to_string(v.size()));
}

ParameterMap ParameterSpace::named(const Eigen::VectorXd& free) const {
  check_size(free, "ParameterSpace::named");
  ParameterMap m;
  std::size_t k = 0;
  for (const auto& p : parameters_) m[p.name] = p.fixed ? *p.fixed : free[static_cast<Eigen::Index>(k++)];
  return m;
}

ParameterMap ParameterSpace::config_values(const Eigen::VectorXd& free) const {
  check_size(free, "ParameterSpace::config_values");
  ParameterMap m;
  std::size_t k = 0;
  for (const auto& p : parameters_) m[p.key] = p.fixed ? *p.fixed : free[static_cast<Eigen::Index>(k++)];
  return m;
}

Eigen::VectorXd ParameterSpace::free_vector(const ParameterMap& named_values) const {
  for (const auto& [name, value] : named_values) {
    (void)value;
    parameter(name);  // rejects names that are not parameters
  }
  Eigen::VectorXd v(free_.size());
  for (std::size_t i = 0; i < free_.size(); ++i) {
    const auto& p = parameters_[free_[i]];
    auto it = named_values.find(p.name);
    if (it == named_values.end()) throw std::invalid_argument("no value given for free " + describe(p));
    v[static_cast<Eigen::Index>(i)] = it->second;
  }
  return v;
}

Eigen::VectorXd ParameterSpace::to_unit(const Eigen::VectorXd& natural) const {
  check_size(natural, "ParameterSpace::to_unit");
  Eigen::VectorXd u(natural.size());
  for (std::size_t i = 0; i < free_.size(); ++i) {
    const auto& p = parameters_[free_[i]];
    u[i] = (natural[i] - p.lower) / (p.upper - p.lower);
  }
  return u;
}

Eigen::VectorXd ParameterSpace::from_unit(const Eigen::VectorXd& unit) const {
  check_size(unit, "ParameterSpace::from_unit");
  Eigen::VectorXd x(unit.size());
  for (std::size_t i = 0; i < free_.size(); ++i) {
    const auto& p = parameters_[free_[i]];
    x[i] = p.lower + unit[i] * (p.upper - p.lower);
  }
  return x;
}

double ParameterSpace::coded_centre(const Parameter& p) const {
  return p.coded_centre ? *p.coded_centre : 0.5 * (p.lower + p.upper);
}

double ParameterSpace::coded_step(const Parameter& p) const {
  return p.coded_step ? *p.coded_step : 0.5 * (p.upper - p.lower);
}

Eigen::VectorXd ParameterSpace::to_coded(const Eigen::VectorXd& natural) const {
  check_size(natural, "ParameterSpace::to_coded");
  Eigen::VectorXd c(natural.size());
  for (std::size_t i = 0; i < free_.size(); ++i) {
    const auto& p = parameters_[free_[i]];
    c[i] = (natural[i] - coded_centre(p)) / coded_step(p);
  }
  return c;
}

Eigen::VectorXd ParameterSpace::from_coded(const Eigen::VectorXd& coded) const {
  check_size(coded, "ParameterSpace::from_coded");
  Eigen::VectorXd x(coded.size());
  for (std::size_t i = 0; i < free_.size(); ++i) {
    const auto& p = parameters_[free_[i]];
    x[i] = coded_centre(p) + coded[i] * coded_step(p);
  }
  return x;
}

Eigen::VectorXd ParameterSpace::clamp(const Eigen::VectorXd& natural) const {
  check_size(natural, "ParameterSpace::clamp");
  Eigen::VectorXd x(natural.size());
  for (std::size_t i = 0; i < free_.size(); ++i) {
    const auto& p = parameters_[free_[i]];
    x[i] = std::clamp(natural[i], p.lower, p.upper);
  }
  return x;
}

bool ParameterSpace::contains(const Eigen::VectorXd& natural) const {
  if (static_cast<std::size_t>(natural.size()) != free_.size()) return false;
  for (std::size_t i = 0; i < free_.size(); ++i) {
    const auto& p = parameters_[free_[i]];
    if (!(natural[i] >= p.lower && natural[i] <= p.upper)) return false;
  }
  return true;
}

void ParameterSpace::check_inside(const Eigen::VectorXd& natural) const {
  check_size(natural, "ParameterSpace::check_inside");
  for (std::size_t i = 0; i < free_.size(); ++i) {
    const auto& p = parameters_[free_[i]];
    if (!(natural[i] >= p.lower && natural[i] <= p.upper))
      throw std::invalid_argument(describe(p) + " = " + format(natural[i]) + " is outside its bounds [" +
                                  format(p.lower) + ", " + format(p.upper) + "]");
  }
}

}  // namespace demcal::objectives
