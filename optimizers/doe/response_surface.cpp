#include "optimizers/doe/response_surface.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace demcal::optimizers {

double ResponseSurface::predict(const Eigen::VectorXd& x) const {
  if (x.size() != factor_count())
    throw std::invalid_argument("response surface '" + response_name + "': point has " +
                                std::to_string(x.size()) + " coordinates, expected " +
                                std::to_string(factor_count()));
  double value = 0.0;
  for (size_t t = 0; t < terms.size(); ++t)
    value += coefficients[static_cast<Eigen::Index>(t)] * terms[t].evaluate(x);
  return value;
}

Eigen::VectorXd ResponseSurface::gradient(const Eigen::VectorXd& x) const {
  if (x.size() != factor_count())
    throw std::invalid_argument("response surface '" + response_name + "': point has " +
                                std::to_string(x.size()) + " coordinates, expected " +
                                std::to_string(factor_count()));
  Eigen::VectorXd g = Eigen::VectorXd::Zero(factor_count());
  for (int j = 0; j < factor_count(); ++j)
    for (size_t t = 0; t < terms.size(); ++t)
      g[j] += coefficients[static_cast<Eigen::Index>(t)] * terms[t].derivative(x, j);
  return g;
}

double ResponseSurface::coefficient(const std::string& term_name) const {
  for (size_t t = 0; t < terms.size(); ++t)
    if (terms[t].name == term_name) return coefficients[static_cast<Eigen::Index>(t)];
  throw std::out_of_range("response surface '" + response_name + "': no term '" + term_name + "'");
}

std::string format_coefficient(double value) {
  const double magnitude = std::abs(value);
  int decimals = 2;
  if (magnitude > 0.0 && magnitude < 0.1) decimals = 1 - static_cast<int>(std::floor(std::log10(magnitude)));
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
  return buffer;
}

std::string ResponseSurface::equation() const {
  bool single_letters = true;
  for (const auto& name : factor_names) single_letters = single_letters && name.size() == 1;
  std::string text = response_name + " =";
  for (size_t t = 0; t < terms.size(); ++t) {
    const double b = coefficients[static_cast<Eigen::Index>(t)];
    const std::string magnitude = format_coefficient(std::abs(b));
    if (t == 0 && terms[t].is_intercept()) {
      text += " " + (b < 0 ? "-" + magnitude : magnitude);
      continue;
    }
    std::string label = terms[t].name;
    if (single_letters) {
      std::erase(label, '*');
    } else {
      label = "*" + label;
    }
    text += (b < 0 ? " - " : " + ") + magnitude + label;
  }
  return text;
}

ResponseSurface make_response_surface(const std::vector<std::string>& factor_names, ModelKind kind,
                                      const Eigen::VectorXd& coefficients, const std::string& response_name) {
  ResponseSurface surface;
  surface.factor_names = factor_names;
  surface.response_name = response_name;
  surface.kind = kind;
  surface.terms = model_terms(factor_names, kind);
  if (coefficients.size() != static_cast<Eigen::Index>(surface.terms.size()))
    throw std::invalid_argument("response surface '" + response_name +
                                "': " + std::to_string(coefficients.size()) + " coefficients given, the " +
                                to_string(kind) + " model in " + std::to_string(factor_names.size()) +
                                " factors has " + std::to_string(surface.terms.size()) + " terms");
  surface.coefficients = coefficients;
  return surface;
}

}  // namespace demcal::optimizers
