#include "optimizers/doe/model_terms.hpp"

#include <cmath>
#include <stdexcept>

namespace demcal::optimizers {

ModelKind parse_model_kind(const std::string& text) {
  if (text == "linear") return ModelKind::linear;
  if (text == "2fi" || text == "two_factor_interaction") return ModelKind::two_factor_interaction;
  if (text == "quadratic") return ModelKind::quadratic;
  throw std::invalid_argument("model '" + text + "': expected linear, 2fi or quadratic");
}

std::string to_string(ModelKind kind) {
  switch (kind) {
    case ModelKind::linear:
      return "linear";
    case ModelKind::two_factor_interaction:
      return "2fi";
    case ModelKind::quadratic:
      return "quadratic";
  }
  return "unknown";
}

bool ModelTerm::is_intercept() const {
  for (int p : powers)
    if (p != 0) return false;
  return true;
}

double ModelTerm::evaluate(const Eigen::VectorXd& x) const {
  double value = 1.0;
  for (size_t j = 0; j < powers.size(); ++j)
    if (powers[j] != 0) value *= std::pow(x[static_cast<Eigen::Index>(j)], powers[j]);
  return value;
}

double ModelTerm::derivative(const Eigen::VectorXd& x, int factor) const {
  const int p = powers[static_cast<size_t>(factor)];
  if (p == 0) return 0.0;
  double value = p;
  for (size_t j = 0; j < powers.size(); ++j) {
    const int exponent = static_cast<int>(j) == factor ? p - 1 : powers[j];
    if (exponent != 0) value *= std::pow(x[static_cast<Eigen::Index>(j)], exponent);
  }
  return value;
}

std::vector<ModelTerm> model_terms(const std::vector<std::string>& factor_names, ModelKind kind) {
  const size_t k = factor_names.size();
  if (k == 0) throw std::invalid_argument("model_terms: no factors given");
  for (size_t i = 0; i < k; ++i) {
    if (factor_names[i].empty())
      throw std::invalid_argument("model_terms: factor " + std::to_string(i) + " has no name");
    for (size_t j = 0; j < i; ++j)
      if (factor_names[i] == factor_names[j])
        throw std::invalid_argument("model_terms: factor name '" + factor_names[i] + "' appears twice");
  }
  std::vector<ModelTerm> terms;
  terms.push_back({"1", std::vector<int>(k, 0)});
  for (size_t i = 0; i < k; ++i) {
    std::vector<int> powers(k, 0);
    powers[i] = 1;
    terms.push_back({factor_names[i], powers});
  }
  if (kind == ModelKind::linear) return terms;
  for (size_t i = 0; i < k; ++i)
    for (size_t j = i + 1; j < k; ++j) {
      std::vector<int> powers(k, 0);
      powers[i] = powers[j] = 1;
      terms.push_back({factor_names[i] + "*" + factor_names[j], powers});
    }
  if (kind == ModelKind::two_factor_interaction) return terms;
  for (size_t i = 0; i < k; ++i) {
    std::vector<int> powers(k, 0);
    powers[i] = 2;
    terms.push_back({factor_names[i] + "^2", powers});
  }
  return terms;
}

Eigen::MatrixXd model_matrix(const Eigen::MatrixXd& runs, const std::vector<ModelTerm>& terms) {
  Eigen::MatrixXd matrix(runs.rows(), static_cast<Eigen::Index>(terms.size()));
  for (size_t t = 0; t < terms.size(); ++t) {
    if (static_cast<Eigen::Index>(terms[t].powers.size()) != runs.cols())
      throw std::invalid_argument("model_matrix: term '" + terms[t].name + "' expects " +
                                  std::to_string(terms[t].powers.size()) + " factors, design has " +
                                  std::to_string(runs.cols()) + " columns");
    for (Eigen::Index i = 0; i < runs.rows(); ++i)
      matrix(i, static_cast<Eigen::Index>(t)) = terms[t].evaluate(runs.row(i).transpose());
  }
  return matrix;
}

}  // namespace demcal::optimizers
