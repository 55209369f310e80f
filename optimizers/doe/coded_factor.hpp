#pragma once
// A design factor measured on two scales: the coded scale of the design (-1, 0, +1, +-alpha) and the
// natural scale of the simulation parameter. Response surfaces are fitted on the coded scale because
// there the terms are of comparable size and the linear and interaction columns are orthogonal.
#include <Eigen/Dense>
#include <string>
#include <vector>

namespace demcal::optimizers {

struct CodedFactor {
  std::string name;
  double centre = 0.0;  // natural value at coded 0
  double step = 1.0;    // natural change per coded unit

  double to_natural(double coded) const { return centre + coded * step; }
  double to_coded(double natural) const;
};

// Row-wise mapping of a design matrix (runs x factors); the column count must match the factors.
Eigen::MatrixXd to_natural(const Eigen::MatrixXd& coded, const std::vector<CodedFactor>& factors);
Eigen::MatrixXd to_coded(const Eigen::MatrixXd& natural, const std::vector<CodedFactor>& factors);
Eigen::VectorXd natural_point(const Eigen::VectorXd& coded, const std::vector<CodedFactor>& factors);
Eigen::VectorXd coded_point(const Eigen::VectorXd& natural, const std::vector<CodedFactor>& factors);

}  // namespace demcal::optimizers
