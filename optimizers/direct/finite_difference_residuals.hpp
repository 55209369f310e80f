#pragma once
// The study objective's residual vector as a Ceres cost function over the unit-box parameters. The
// Jacobian is a finite difference with a step far above the seed noise of a DEM rig (Ceres' own numeric
// differentiation picks steps near machine precision, which would differentiate the noise), and all
// points of one Jacobian go to the objective as ONE batch so their rig runs share the thread pool.
#include <ceres/cost_function.h>

#include <Eigen/Core>
#include <cstddef>
#include <exception>
#include <vector>

#include "objectives/objective.hpp"

namespace demcal::optimizers {

enum class DifferenceScheme { forward, central };

struct FiniteDifferenceOptions {
  DifferenceScheme scheme = DifferenceScheme::forward;
  double step_fraction_of_range = 0.05;  // step as a fraction of each parameter's range
  double step_relative_to_value = 0.0;   // if > 0: step = max(range step, this * |x|)
  // Per free parameter (the space's free order; empty or NaN = step_fraction_of_range): a noisy rig needs
  // a step whose effect stands above its scatter, a smooth one a small step for an accurate slope.
  std::vector<double> step_fraction_per_parameter;
};

class FiniteDifferenceResiduals : public ceres::CostFunction {
 public:
  FiniteDifferenceResiduals(objectives::StudyObjective& objective, FiniteDifferenceOptions options);

  // Parameters are unit-box coordinates; a failing evaluation is stored (see error()) and reported to
  // Ceres as unusable, and every later call then fails at once without running anything.
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

  // Residuals and d residuals / d unit coordinates at u (rows: measurements). A column costs only the
  // runs of the rigs that depend on its parameter: the others' requests are those of u itself and come
  // from the objective's store.
  void residuals_and_jacobian(const Eigen::VectorXd& u, Eigen::VectorXd& r, Eigen::MatrixXd& J) const;

  // A Jacobian whose new runs would take the objective's rig_runs() above `limit` is not computed: the
  // last computed one stands in for it (a fit that has spent its budget still gets its last step's
  // residuals, and the solver stops there). 0 = no limit; the first Jacobian is always computed.
  void set_run_limit(std::size_t limit) { run_limit_ = limit; }
  std::size_t stale_jacobians() const { return stale_jacobians_; }  // times the last one stood in
  bool last_jacobian_stale() const { return last_stale_; }
  Eigen::VectorXd residuals_at(const Eigen::VectorXd& u) const;

  // Unit-box step of parameter i at u (before choosing its direction).
  double step(std::size_t i, const Eigen::VectorXd& u) const;

  std::exception_ptr error() const { return error_; }

 private:
  Eigen::VectorXd natural(const Eigen::VectorXd& u) const;

  objectives::StudyObjective* objective_;
  FiniteDifferenceOptions options_;
  std::size_t run_limit_ = 0;
  mutable std::exception_ptr error_;
  mutable Eigen::MatrixXd last_jacobian_;
  mutable std::size_t stale_jacobians_ = 0;
  mutable bool last_stale_ = false;
};

}  // namespace demcal::optimizers
