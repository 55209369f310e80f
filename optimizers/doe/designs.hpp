#pragma once
// Experimental designs in coded units (runs x factors). Run order follows the convention of
// Design-Expert and of the reference study's Table 3: factorial points in standard order (first factor
// alternating fastest), then axial points (-a,0,..), (+a,0,..), (0,-a,..), ..., then centre points.
#include <Eigen/Dense>
#include <vector>

namespace demcal::optimizers {

// General full factorial: every combination of the given levels, first factor varying fastest.
Eigen::MatrixXd full_factorial(const std::vector<std::vector<double>>& levels_per_factor);

// 2^k factorial at coded levels -1/+1 in standard order.
Eigen::MatrixXd two_level_factorial(int factors);

// Axial distance that makes a central composite design with a full 2^k factorial core rotatable
// (prediction variance depends only on the distance from the centre): alpha = (2^k)^(1/4).
double rotatable_alpha(int factors);

Eigen::MatrixXd central_composite(int factors, double alpha, int centre_points);
Eigen::MatrixXd rotatable_central_composite(int factors, int centre_points);
Eigen::MatrixXd face_centred_central_composite(int factors, int centre_points);

// Coded levels printed with a rounded rotatable alpha (the study's Table 3 prints 1.682 for 8^(1/4) =
// 1.68179) replaced by the exact value for the design's factor count, so that a fit reproduces what the
// design software computed from the exact design.
Eigen::MatrixXd snap_to_rotatable_alpha(const Eigen::MatrixXd& coded, double tolerance = 5e-4);

// Box-Behnken design for 3 to 5 factors: a 2^2 factorial on every pair of factors (pairs in
// lexicographic order) with the other factors at 0, followed by the centre points.
Eigen::MatrixXd box_behnken(int factors, int centre_points);

}  // namespace demcal::optimizers
