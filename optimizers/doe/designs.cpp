#include "optimizers/doe/designs.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace demcal::optimizers {

namespace {
void require_factor_count(int factors, int minimum, int maximum, const char* design) {
  if (factors < minimum || factors > maximum)
    throw std::invalid_argument(std::string(design) + ": factor count " + std::to_string(factors) +
                                " outside the supported range " + std::to_string(minimum) + ".." +
                                std::to_string(maximum));
}

void require_non_negative(int centre_points, const char* design) {
  if (centre_points < 0)
    throw std::invalid_argument(std::string(design) + ": centre point count must be >= 0, got " +
                                std::to_string(centre_points));
}
}  // namespace

Eigen::MatrixXd full_factorial(const std::vector<std::vector<double>>& levels_per_factor) {
  if (levels_per_factor.empty()) throw std::invalid_argument("full_factorial: no factors given");
  Eigen::Index runs = 1;
  for (size_t j = 0; j < levels_per_factor.size(); ++j) {
    if (levels_per_factor[j].empty())
      throw std::invalid_argument("full_factorial: factor " + std::to_string(j) + " has no levels");
    runs *= static_cast<Eigen::Index>(levels_per_factor[j].size());
  }
  const auto k = static_cast<Eigen::Index>(levels_per_factor.size());
  Eigen::MatrixXd design(runs, k);
  for (Eigen::Index run = 0; run < runs; ++run) {
    Eigen::Index rest = run;
    for (Eigen::Index j = 0; j < k; ++j) {
      const auto& levels = levels_per_factor[j];
      const auto count = static_cast<Eigen::Index>(levels.size());
      design(run, j) = levels[rest % count];
      rest /= count;
    }
  }
  return design;
}

Eigen::MatrixXd two_level_factorial(int factors) {
  require_factor_count(factors, 1, 20, "two_level_factorial");
  return full_factorial(std::vector<std::vector<double>>(factors, {-1.0, 1.0}));
}

double rotatable_alpha(int factors) {
  require_factor_count(factors, 1, 20, "rotatable_alpha");
  return std::pow(std::pow(2.0, factors), 0.25);
}

Eigen::MatrixXd central_composite(int factors, double alpha, int centre_points) {
  require_factor_count(factors, 2, 20, "central_composite");
  require_non_negative(centre_points, "central_composite");
  if (!(alpha > 0.0)) throw std::invalid_argument("central_composite: alpha must be > 0");
  const Eigen::MatrixXd cube = two_level_factorial(factors);
  const Eigen::Index axial = 2 * Eigen::Index{factors};
  Eigen::MatrixXd design = Eigen::MatrixXd::Zero(cube.rows() + axial + centre_points, factors);
  design.topRows(cube.rows()) = cube;
  for (int j = 0; j < factors; ++j) {
    design(cube.rows() + 2 * Eigen::Index{j}, j) = -alpha;
    design(cube.rows() + 2 * Eigen::Index{j} + 1, j) = alpha;
  }
  return design;
}

Eigen::MatrixXd rotatable_central_composite(int factors, int centre_points) {
  return central_composite(factors, rotatable_alpha(factors), centre_points);
}

Eigen::MatrixXd face_centred_central_composite(int factors, int centre_points) {
  return central_composite(factors, 1.0, centre_points);
}

Eigen::MatrixXd snap_to_rotatable_alpha(const Eigen::MatrixXd& coded, double tolerance) {
  const double alpha = rotatable_alpha(static_cast<int>(coded.cols()));
  Eigen::MatrixXd snapped = coded;
  for (Eigen::Index i = 0; i < snapped.size(); ++i)
    if (std::abs(std::abs(snapped(i)) - alpha) <= tolerance) snapped(i) = std::copysign(alpha, snapped(i));
  return snapped;
}

Eigen::MatrixXd box_behnken(int factors, int centre_points) {
  // Beyond five factors the classical designs use incomplete blocks of three factors, not pairs.
  require_factor_count(factors, 3, 5, "box_behnken");
  require_non_negative(centre_points, "box_behnken");
  const Eigen::MatrixXd square = two_level_factorial(2);
  const int pairs = factors * (factors - 1) / 2;
  Eigen::MatrixXd design = Eigen::MatrixXd::Zero(4 * pairs + centre_points, factors);
  Eigen::Index run = 0;
  for (int a = 0; a < factors; ++a)
    for (int b = a + 1; b < factors; ++b)
      for (Eigen::Index r = 0; r < square.rows(); ++r, ++run) {
        design(run, a) = square(r, 0);
        design(run, b) = square(r, 1);
      }
  return design;
}

}  // namespace demcal::optimizers
