#pragma once
// Ordinary least squares by column-pivoting QR, which stays accurate for the mildly correlated
// columns of quadratic designs (intercept and squared terms).
#include <Eigen/Dense>

namespace demcal::optimizers {

struct LeastSquaresFit {
  Eigen::VectorXd coefficients;
  Eigen::VectorXd residuals;
  double residual_ss = 0.0;
  Eigen::Index rank = 0;
};

// Throws when the model matrix is rank deficient (the design cannot estimate every column) or has
// fewer rows than columns.
LeastSquaresFit least_squares(const Eigen::MatrixXd& model_matrix, const Eigen::VectorXd& y);

// Diagonal of the hat matrix X (X'X)^-1 X' (the leverage of each run), from a QR of X; X must have
// full column rank.
Eigen::VectorXd leverages(const Eigen::MatrixXd& model_matrix);

}  // namespace demcal::optimizers
