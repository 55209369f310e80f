#include "optimizers/doe/rsm_fit.hpp"

#include <stdexcept>

#include "optimizers/doe/least_squares.hpp"

namespace demcal::optimizers {

RsmFit fit_response_surface(const Eigen::MatrixXd& runs, const Eigen::VectorXd& y,
                            const std::vector<std::string>& factor_names, ModelKind kind,
                            const std::string& response_name) {
  if (runs.cols() != static_cast<Eigen::Index>(factor_names.size()))
    throw std::invalid_argument("fit_response_surface: design has " + std::to_string(runs.cols()) +
                                " columns but " + std::to_string(factor_names.size()) +
                                " factor names were given");
  if (runs.rows() != y.size())
    throw std::invalid_argument("fit_response_surface: " + std::to_string(runs.rows()) + " runs but " +
                                std::to_string(y.size()) + " responses");
  RsmFit fit;
  const auto terms = model_terms(factor_names, kind);
  const Eigen::MatrixXd x = model_matrix(runs, terms);
  const LeastSquaresFit solution = least_squares(x, y);
  fit.surface = make_response_surface(factor_names, kind, solution.coefficients, response_name);
  fit.anova = analyse_variance(runs, y, terms);
  fit.fitted = x * solution.coefficients;
  fit.residuals = solution.residuals;
  return fit;
}

}  // namespace demcal::optimizers
