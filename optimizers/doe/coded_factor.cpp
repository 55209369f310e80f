#include "optimizers/doe/coded_factor.hpp"

#include <stdexcept>

namespace demcal::optimizers {

double CodedFactor::to_coded(double natural) const {
  if (step == 0.0) throw std::invalid_argument("coded factor '" + name + "': step must be non-zero");
  return (natural - centre) / step;
}

namespace {
void require_columns(Eigen::Index columns, const std::vector<CodedFactor>& factors, const char* what) {
  if (columns != static_cast<Eigen::Index>(factors.size()))
    throw std::invalid_argument(std::string(what) + ": " + std::to_string(columns) + " columns but " +
                                std::to_string(factors.size()) + " coded factors");
}
}  // namespace

Eigen::MatrixXd to_natural(const Eigen::MatrixXd& coded, const std::vector<CodedFactor>& factors) {
  require_columns(coded.cols(), factors, "to_natural");
  Eigen::MatrixXd natural(coded.rows(), coded.cols());
  for (Eigen::Index j = 0; j < coded.cols(); ++j)
    for (Eigen::Index i = 0; i < coded.rows(); ++i) natural(i, j) = factors[j].to_natural(coded(i, j));
  return natural;
}

Eigen::MatrixXd to_coded(const Eigen::MatrixXd& natural, const std::vector<CodedFactor>& factors) {
  require_columns(natural.cols(), factors, "to_coded");
  Eigen::MatrixXd coded(natural.rows(), natural.cols());
  for (Eigen::Index j = 0; j < natural.cols(); ++j)
    for (Eigen::Index i = 0; i < natural.rows(); ++i) coded(i, j) = factors[j].to_coded(natural(i, j));
  return coded;
}

Eigen::VectorXd natural_point(const Eigen::VectorXd& coded, const std::vector<CodedFactor>& factors) {
  return to_natural(Eigen::MatrixXd(coded.transpose()), factors).row(0).transpose();
}

Eigen::VectorXd coded_point(const Eigen::VectorXd& natural, const std::vector<CodedFactor>& factors) {
  return to_coded(Eigen::MatrixXd(natural.transpose()), factors).row(0).transpose();
}

}  // namespace demcal::optimizers
