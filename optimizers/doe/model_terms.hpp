#pragma once
// Polynomial model terms of a response surface, named the way Design-Expert and the reference study
// name them: "1", "A", "B", "A*B", "A^2". Order: intercept, linear terms, two-factor interactions in
// lexicographic pair order, squares.
#include <Eigen/Dense>
#include <string>
#include <vector>

namespace demcal::optimizers {

enum class ModelKind { linear, two_factor_interaction, quadratic };

// Accepts "linear", "2fi" (or "two_factor_interaction") and "quadratic".
ModelKind parse_model_kind(const std::string& text);
std::string to_string(ModelKind kind);

struct ModelTerm {
  std::string name;
  std::vector<int> powers;  // one exponent per factor; all zero for the intercept

  bool is_intercept() const;
  double evaluate(const Eigen::VectorXd& x) const;
  double derivative(const Eigen::VectorXd& x, int factor) const;
};

std::vector<ModelTerm> model_terms(const std::vector<std::string>& factor_names, ModelKind kind);

// Model matrix: one row per run, one column per term.
Eigen::MatrixXd model_matrix(const Eigen::MatrixXd& runs, const std::vector<ModelTerm>& terms);

}  // namespace demcal::optimizers
