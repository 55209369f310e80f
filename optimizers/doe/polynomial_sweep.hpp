#pragma once
// One-factor-at-a-time calibration as in the study's stem-steel rigs: sweep one parameter, fit a
// polynomial of the response against it, and read off the parameter that reproduces the measurement.
#include <Eigen/Dense>
#include <string>
#include <vector>

namespace demcal::optimizers {

struct PolynomialFit {
  std::vector<double> coefficients;  // ascending powers: c0 + c1 x + c2 x^2 + ...
  double r2 = 0.0;
  double x_min = 0.0;  // swept range
  double x_max = 0.0;

  int degree() const { return static_cast<int>(coefficients.size()) - 1; }
  double operator()(double x) const;
  double derivative(double x) const;
  // Highest power first, as the study prints its fits: "h = 218.47x^2 - 14.891x + 2.4286".
  std::string equation(const std::string& variable = "x", const std::string& response = "y") const;
};

// Least-squares polynomial of the given degree; needs more distinct x values than the degree.
PolynomialFit fit_polynomial(const Eigen::VectorXd& x, const Eigen::VectorXd& y, int degree = 2);
PolynomialFit polynomial_from_coefficients(std::vector<double> ascending, double x_min, double x_max);

enum class InversionStatus { unique_root, no_root_in_range, several_roots };

struct SweepInversion {
  InversionStatus status = InversionStatus::no_root_in_range;
  std::vector<double> roots;  // every x in range with fit(x) = target, ascending
  double nearest_end = 0.0;   // with no root: the range end whose prediction is closest to target
  double nearest_end_response = 0.0;
  std::string message;  // one line for the user: the root, or why there is none or several
};

// All real roots of fit(x) = target inside [lower, upper] (default: the swept range).
SweepInversion invert_polynomial(const PolynomialFit& fit, double target);
SweepInversion invert_polynomial(const PolynomialFit& fit, double target, double lower, double upper);

// Real roots of the polynomial (ascending coefficients) inside [lower, upper], ascending.
std::vector<double> polynomial_roots_in(const std::vector<double>& ascending, double lower, double upper);

}  // namespace demcal::optimizers
