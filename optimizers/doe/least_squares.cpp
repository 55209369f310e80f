#include "optimizers/doe/least_squares.hpp"

#include <stdexcept>
#include <string>

namespace demcal::optimizers {

LeastSquaresFit least_squares(const Eigen::MatrixXd& model_matrix, const Eigen::VectorXd& y) {
  if (model_matrix.rows() != y.size())
    throw std::invalid_argument("least_squares: " + std::to_string(model_matrix.rows()) + " model rows but " +
                                std::to_string(y.size()) + " responses");
  if (model_matrix.rows() < model_matrix.cols())
    throw std::invalid_argument("least_squares: " + std::to_string(model_matrix.rows()) +
                                " runs cannot estimate " + std::to_string(model_matrix.cols()) +
                                " model terms");
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(model_matrix);
  qr.setThreshold(1e-10);
  LeastSquaresFit fit;
  fit.rank = qr.rank();
  if (fit.rank < model_matrix.cols())
    throw std::invalid_argument("least_squares: the design cannot estimate the model (rank " +
                                std::to_string(fit.rank) + " < " + std::to_string(model_matrix.cols()) +
                                " terms; some terms are aliased)");
  fit.coefficients = qr.solve(y);
  fit.residuals = y - model_matrix * fit.coefficients;
  fit.residual_ss = fit.residuals.squaredNorm();
  return fit;
}

Eigen::VectorXd leverages(const Eigen::MatrixXd& model_matrix) {
  // With X P = Q R, the hat matrix is Q1 Q1' and Q1 = X P R^-1: its squared row norms are the leverages.
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(model_matrix);
  const Eigen::Index p = model_matrix.cols();
  const Eigen::MatrixXd r = qr.matrixR().topLeftCorner(p, p).triangularView<Eigen::Upper>();
  const Eigen::MatrixXd permuted = model_matrix * qr.colsPermutation();
  const Eigen::MatrixXd q1_transposed =
      r.transpose().triangularView<Eigen::Lower>().solve(permuted.transpose());
  return q1_transposed.colwise().squaredNorm().transpose();
}

}  // namespace demcal::optimizers
