#pragma once
// Fits a response surface to a design and its responses and analyses it.
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "optimizers/doe/anova.hpp"
#include "optimizers/doe/response_surface.hpp"

namespace demcal::optimizers {

struct RsmFit {
  ResponseSurface surface;
  AnovaTable anova;
  Eigen::VectorXd fitted;     // predictions at the runs
  Eigen::VectorXd residuals;  // responses minus predictions
};

// runs: one row per run in the units the surface should use (the study fits coded units).
RsmFit fit_response_surface(const Eigen::MatrixXd& runs, const Eigen::VectorXd& y,
                            const std::vector<std::string>& factor_names,
                            ModelKind kind = ModelKind::quadratic, const std::string& response_name = "y");

}  // namespace demcal::optimizers
