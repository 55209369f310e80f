#include "optimizers/direct/finite_difference_residuals.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>
#include <vector>

namespace demcal::optimizers {

FiniteDifferenceResiduals::FiniteDifferenceResiduals(objectives::StudyObjective& objective,
                                                     FiniteDifferenceOptions options)
    : objective_(&objective), options_(std::move(options)) {
  if (!(options_.step_fraction_of_range > 0.0 && options_.step_fraction_of_range <= 0.5))
    throw std::invalid_argument(
        "finite-difference step_fraction_of_range: expected a value in (0, 0.5], got " +
        std::to_string(options_.step_fraction_of_range));
  if (!(options_.step_relative_to_value >= 0.0))
    throw std::invalid_argument("finite-difference step_relative_to_value: expected a value >= 0");
  set_num_residuals(static_cast<int>(objective.residual_count()));
  mutable_parameter_block_sizes()->push_back(static_cast<int>(objective.dimension()));
}

Eigen::VectorXd FiniteDifferenceResiduals::natural(const Eigen::VectorXd& u) const {
  const auto& space = objective_->space();
  return space.clamp(space.from_unit(u));
}

double FiniteDifferenceResiduals::step(std::size_t i, const Eigen::VectorXd& u) const {
  double h = options_.step_fraction_of_range;
  if (i < options_.step_fraction_per_parameter.size() &&
      std::isfinite(options_.step_fraction_per_parameter[i]))
    h = options_.step_fraction_per_parameter[i];
  if (options_.step_relative_to_value > 0.0) {
    const auto& p = objective_->space().free_parameter(i);
    const double x = p.lower + u[static_cast<Eigen::Index>(i)] * (p.upper - p.lower);
    h = std::max(h, options_.step_relative_to_value * std::abs(x) / (p.upper - p.lower));
  }
  return std::min(h, 0.5);
}

Eigen::VectorXd FiniteDifferenceResiduals::residuals_at(const Eigen::VectorXd& u) const {
  return objective_->evaluate(natural(u)).residuals;
}

void FiniteDifferenceResiduals::residuals_and_jacobian(const Eigen::VectorXd& u, Eigen::VectorXd& r,
                                                       Eigen::MatrixXd& J) const {
  const auto n = u.size();
  // Per parameter: the offsets (unit box) of its one or two difference points; near a bound the
  // scheme falls back to a one-sided difference that stays inside.
  struct Column {
    double plus = 0.0, minus = 0.0;  // minus == 0: one-sided between u and u + plus
  };
  std::vector<Column> columns(static_cast<std::size_t>(n));
  std::vector<Eigen::VectorXd> points{u};
  for (Eigen::Index i = 0; i < n; ++i) {
    const double h = step(static_cast<std::size_t>(i), u);
    const bool up_fits = u[i] + h <= 1.0;
    const bool down_fits = u[i] - h >= 0.0;
    auto& c = columns[static_cast<std::size_t>(i)];
    if (options_.scheme == DifferenceScheme::central && up_fits && down_fits) {
      c = {h, -h};
    } else {
      c = {up_fits ? h : -h, 0.0};
    }
    Eigen::VectorXd p = u;
    p[i] += c.plus;
    points.push_back(p);
    if (c.minus != 0.0) {
      p[i] = u[i] + c.minus;
      points.push_back(p);
    }
  }
  std::vector<Eigen::VectorXd> natural_points;
  natural_points.reserve(points.size());
  for (const auto& p : points) natural_points.push_back(natural(p));
  if (run_limit_ > 0 && last_jacobian_.size() > 0 &&
      objective_->rig_runs() + objective_->new_runs_for(natural_points) > run_limit_) {
    r = residuals_at(u);
    J = last_jacobian_;
    ++stale_jacobians_;
    last_stale_ = true;
    return;
  }
  const auto evaluations = objective_->batch(natural_points);

  r = evaluations[0].residuals;
  J.resize(r.size(), n);
  std::size_t k = 1;
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto& c = columns[static_cast<std::size_t>(i)];
    const Eigen::VectorXd& r_plus = evaluations[k++].residuals;
    if (c.minus == 0.0) {
      J.col(i) = (r_plus - r) / c.plus;
    } else {
      const Eigen::VectorXd& r_minus = evaluations[k++].residuals;
      J.col(i) = (r_plus - r_minus) / (c.plus - c.minus);
    }
  }
  last_jacobian_ = J;
  last_stale_ = false;
}

bool FiniteDifferenceResiduals::Evaluate(double const* const* parameters, double* residuals,
                                         double** jacobians) const {
  if (error_) return false;
  const auto n = static_cast<Eigen::Index>(objective_->dimension());
  const auto m = static_cast<Eigen::Index>(objective_->residual_count());
  const Eigen::VectorXd u = Eigen::Map<const Eigen::VectorXd>(parameters[0], n);
  try {
    Eigen::VectorXd r;
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      Eigen::MatrixXd J;
      residuals_and_jacobian(u, r, J);
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(jacobians[0], m, n) =
          J;
    } else {
      r = residuals_at(u);
    }
    Eigen::Map<Eigen::VectorXd>(residuals, m) = r;
    return r.allFinite();
  } catch (...) {
    error_ = std::current_exception();
    return false;
  }
}

}  // namespace demcal::optimizers
