#pragma once
// Which parameter directions the residuals cannot see: the singular value decomposition of a Jacobian.
// A direction v with J v ~ 0 moves the parameters without changing any residual, so the measurements
// cannot pin it down (e.g. three stem-stem parameters against one repose angle).
#include <Eigen/Core>

namespace demcal::optimizers {

struct JacobianRank {
  Eigen::VectorXd singular_values;  // descending
  int rank = 0;                     // singular values above tolerance * largest
  Eigen::MatrixXd null_directions;  // columns: unit right singular vectors of the dropped values
  bool full_rank() const { return rank == singular_values.size(); }
};

// tolerance: relative to the largest singular value. A zero Jacobian has rank 0.
JacobianRank analyse_jacobian(const Eigen::MatrixXd& J, double tolerance);

}  // namespace demcal::optimizers
