#include "optimizers/direct/jacobian_rank.hpp"

#include <Eigen/SVD>

namespace demcal::optimizers {

JacobianRank analyse_jacobian(const Eigen::MatrixXd& J, double tolerance) {
  const auto n = J.cols();
  JacobianRank out;
  // Full V even when J has fewer rows than columns: those extra directions are null by construction.
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeFullV);
  out.singular_values = Eigen::VectorXd::Zero(n);
  out.singular_values.head(svd.singularValues().size()) = svd.singularValues();
  const double largest = n > 0 ? out.singular_values[0] : 0.0;
  for (Eigen::Index i = 0; i < n; ++i)
    if (largest > 0.0 && out.singular_values[i] > tolerance * largest) ++out.rank;
  out.null_directions = svd.matrixV().rightCols(n - out.rank);
  return out;
}

}  // namespace demcal::optimizers
