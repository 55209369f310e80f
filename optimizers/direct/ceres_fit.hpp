#pragma once
// Bounded nonlinear least squares over the study objective's residual vector (Ceres trust region, in
// the unit box), followed by the parameters' covariance and an identifiability check of the Jacobian.
#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "objectives/objective.hpp"
#include "optimizers/direct/finite_difference_residuals.hpp"

namespace demcal::optimizers {

enum class TrustRegion { levenberg_marquardt, dogleg };
TrustRegion parse_trust_region(const std::string& text);  // "lm" / "levenberg_marquardt" / "dogleg"

struct CeresFitOptions {
  TrustRegion trust_region = TrustRegion::levenberg_marquardt;
  FiniteDifferenceOptions differences;
  int max_iterations = 50;
  // New rig runs; 0 = no limit. Never overrun: no iteration starts whose trial point would exceed it,
  // and a Jacobian that would is replaced by the last one (see FiniteDifferenceResiduals::set_run_limit).
  std::size_t max_rig_runs = 0;
  double function_tolerance = 1e-10;
  double gradient_tolerance = 1e-12;
  double parameter_tolerance = 1e-10;  // relative step size in the unit box
  std::optional<Eigen::VectorXd> x0;   // natural units; default: the parameter space's centre
  // Singular values of J below rank_tolerance * the largest count as zero: the parameters are then not
  // identifiable and the covariance is the pseudo-inverse.
  double rank_tolerance = 1e-6;
  // Scale (J'J)^-1 by the residual variance SSR / (m - n). Unset: scale unless every measurement is
  // standardised by its bench spread (then the residuals are already in units of their noise).
  std::optional<bool> scale_by_residual_variance;
  bool progress_to_stdout = false;
};

struct CeresFitResult {
  Eigen::VectorXd x;                    // natural units
  objectives::ParameterMap parameters;  // every parameter by name at x
  double cost = 0.0;                    // Ceres' cost, 1/2 sum r^2
  double sum_of_squares = 0.0;          // sum r^2: the objective's scalar
  Eigen::VectorXd residuals;

  // Uncertainty, natural units. NaN when it could not be computed (see covariance_note).
  bool covariance_available = false;
  Eigen::MatrixXd covariance;
  Eigen::VectorXd std;
  Eigen::MatrixXd correlation;
  bool scaled_by_residual_variance = false;
  double residual_variance = 0.0;  // SSR / (m - n); NaN if m <= n
  std::string covariance_note;

  // Identifiability from the SVD of the Jacobian at x (unit-box coordinates).
  Eigen::MatrixXd jacobian;  // d residual / d natural parameter
  Eigen::VectorXd singular_values;
  int rank = 0;
  bool identifiable = false;
  Eigen::MatrixXd null_directions;  // natural units, unit-norm columns

  std::size_t evaluations = 0;                       // objective points (finite-difference points included)
  std::size_t rig_runs = 0;                          // new rig runs spent by this fit
  std::vector<objectives::HistoryEntry> history;     // every evaluation, rig_runs from the fit's start
  std::vector<objectives::HistoryEntry> iterations;  // one per Ceres iteration (scalar = sum r^2)
  bool converged = false;
  std::string termination;  // Ceres' brief report
  std::string summary;      // Ceres' full report
};

CeresFitResult fit_ceres(objectives::StudyObjective& objective, const CeresFitOptions& options = {});

}  // namespace demcal::optimizers
