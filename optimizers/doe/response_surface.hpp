#pragma once
// A fitted (or given) polynomial response surface y(x) over named factors.
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "optimizers/doe/model_terms.hpp"

namespace demcal::optimizers {

struct ResponseSurface {
  std::vector<std::string> factor_names;
  std::string response_name = "y";
  ModelKind kind = ModelKind::quadratic;
  std::vector<ModelTerm> terms;
  Eigen::VectorXd coefficients;  // one per term, same order

  int factor_count() const { return static_cast<int>(factor_names.size()); }
  double predict(const Eigen::VectorXd& x) const;
  Eigen::VectorXd gradient(const Eigen::VectorXd& x) const;
  // Throws when the model has no term of that name.
  double coefficient(const std::string& term_name) const;
  // "y = 27.80 - 0.24A + 1.36B + ... + 1.48AB - 0.031AC + ... - 0.79C^2"; single-letter factor names
  // are juxtaposed as in the reference study, longer names are joined with '*'.
  std::string equation() const;
};

// A surface from known coefficients (e.g. a published equation), in the order of model_terms().
ResponseSurface make_response_surface(const std::vector<std::string>& factor_names, ModelKind kind,
                                      const Eigen::VectorXd& coefficients,
                                      const std::string& response_name = "y");

// Coefficient printed with two decimals, or with two significant digits when smaller than 0.1 (the way
// the reference study prints -0.031).
std::string format_coefficient(double value);

}  // namespace demcal::optimizers
