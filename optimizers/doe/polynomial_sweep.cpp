#include "optimizers/doe/polynomial_sweep.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "optimizers/doe/least_squares.hpp"

namespace demcal::optimizers {

namespace {

double evaluate(const std::vector<double>& c, double x) {
  double value = 0.0;
  for (auto it = c.rbegin(); it != c.rend(); ++it) value = value * x + *it;
  return value;
}

// Size of the terms at x: the yardstick for deciding that a value is zero up to rounding.
double magnitude(const std::vector<double>& c, double x) {
  double sum = 0.0, power = 1.0;
  for (double ci : c) {
    sum += std::abs(ci) * power;
    power *= std::abs(x);
  }
  return sum;
}

std::vector<double> derivative_of(const std::vector<double>& c) {
  std::vector<double> d;
  for (size_t i = 1; i < c.size(); ++i) d.push_back(static_cast<double>(i) * c[i]);
  return d;
}

std::string format_number(double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.6g", value);
  return buffer;
}

}  // namespace

double PolynomialFit::operator()(double x) const { return evaluate(coefficients, x); }

double PolynomialFit::derivative(double x) const { return evaluate(derivative_of(coefficients), x); }

std::string PolynomialFit::equation(const std::string& variable, const std::string& response) const {
  std::string text = response + " =";
  bool first = true;
  for (int power = degree(); power >= 0; --power) {
    const double c = coefficients[static_cast<size_t>(power)];
    text.append(first ? (c < 0 ? " -" : " ") : (c < 0 ? " - " : " + "));
    text.append(format_number(std::abs(c)));
    if (power >= 1) text.append(variable);
    if (power >= 2) text.append("^").append(std::to_string(power));
    first = false;
  }
  return text;
}

PolynomialFit polynomial_from_coefficients(std::vector<double> ascending, double x_min, double x_max) {
  if (ascending.empty()) throw std::invalid_argument("polynomial: no coefficients given");
  if (!(x_min <= x_max)) throw std::invalid_argument("polynomial: range minimum exceeds maximum");
  PolynomialFit fit;
  fit.coefficients = std::move(ascending);
  fit.x_min = x_min;
  fit.x_max = x_max;
  fit.r2 = 1.0;
  return fit;
}

PolynomialFit fit_polynomial(const Eigen::VectorXd& x, const Eigen::VectorXd& y, int degree) {
  if (degree < 0)
    throw std::invalid_argument("fit_polynomial: degree must be >= 0, got " + std::to_string(degree));
  if (x.size() != y.size())
    throw std::invalid_argument("fit_polynomial: " + std::to_string(x.size()) + " x values but " +
                                std::to_string(y.size()) + " responses");
  if (x.size() <= degree)
    throw std::invalid_argument("fit_polynomial: a degree-" + std::to_string(degree) +
                                " fit needs more than " + std::to_string(degree) + " points, got " +
                                std::to_string(x.size()));
  Eigen::MatrixXd vandermonde(x.size(), degree + 1);
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    double power = 1.0;
    for (int p = 0; p <= degree; ++p, power *= x[i]) vandermonde(i, p) = power;
  }
  const LeastSquaresFit solution = least_squares(vandermonde, y);
  PolynomialFit fit;
  fit.coefficients.assign(solution.coefficients.data(),
                          solution.coefficients.data() + solution.coefficients.size());
  fit.x_min = x.minCoeff();
  fit.x_max = x.maxCoeff();
  const double total_ss = (y.array() - y.mean()).matrix().squaredNorm();
  fit.r2 = total_ss > 0.0 ? 1.0 - solution.residual_ss / total_ss : 1.0;
  return fit;
}

std::vector<double> polynomial_roots_in(const std::vector<double>& ascending, double lower, double upper) {
  if (!(lower <= upper)) throw std::invalid_argument("polynomial roots: lower bound exceeds upper bound");
  std::vector<double> c = ascending;
  while (c.size() > 1 && c.back() == 0.0) c.pop_back();
  std::vector<double> roots;
  if (c.size() <= 1) return roots;  // a constant has no isolated roots
  if (c.size() == 2) {
    const double root = -c[0] / c[1];
    if (root >= lower && root <= upper) roots.push_back(root);
    return roots;
  }
  // Between consecutive critical points the polynomial is monotone, so each piece holds at most one
  // root and bisection finds it; critical points that touch zero are double roots.
  std::vector<double> knots{lower};
  for (double critical : polynomial_roots_in(derivative_of(c), lower, upper))
    if (critical > lower && critical < upper) knots.push_back(critical);
  knots.push_back(upper);
  const auto is_zero = [&](double x) { return std::abs(evaluate(c, x)) <= 1e-13 * magnitude(c, x); };
  for (size_t i = 0; i + 1 < knots.size(); ++i) {
    double a = knots[i], b = knots[i + 1];
    if (is_zero(a)) roots.push_back(a);
    double fa = evaluate(c, a);
    const double fb = evaluate(c, b);
    if (is_zero(a) || is_zero(b) || (fa < 0) == (fb < 0)) continue;
    for (int iteration = 0; iteration < 200 && b - a > 0.0; ++iteration) {
      const double m = 0.5 * (a + b);
      if (m <= a || m >= b) break;
      const double fm = evaluate(c, m);
      if ((fm < 0) == (fa < 0)) {
        a = m;
        fa = fm;
      } else {
        b = m;
      }
    }
    roots.push_back(0.5 * (a + b));
  }
  if (is_zero(upper)) roots.push_back(upper);
  std::sort(roots.begin(), roots.end());
  const double merge = 1e-12 * std::max(1.0, upper - lower);
  roots.erase(
      std::unique(roots.begin(), roots.end(), [&](double p, double q) { return std::abs(p - q) <= merge; }),
      roots.end());
  return roots;
}

SweepInversion invert_polynomial(const PolynomialFit& fit, double target) {
  return invert_polynomial(fit, target, fit.x_min, fit.x_max);
}

SweepInversion invert_polynomial(const PolynomialFit& fit, double target, double lower, double upper) {
  std::vector<double> shifted = fit.coefficients;
  shifted[0] -= target;
  SweepInversion result;
  result.roots = polynomial_roots_in(shifted, lower, upper);
  std::ostringstream message;
  message << std::setprecision(6);
  if (result.roots.size() == 1) {
    result.status = InversionStatus::unique_root;
    message << "fit = " << target << " at x = " << result.roots.front();
  } else if (result.roots.empty()) {
    result.status = InversionStatus::no_root_in_range;
    const bool lower_closer = std::abs(fit(lower) - target) <= std::abs(fit(upper) - target);
    result.nearest_end = lower_closer ? lower : upper;
    result.nearest_end_response = fit(result.nearest_end);
    message << "fit never reaches " << target << " in [" << lower << ", " << upper
            << "]; nearest end x = " << result.nearest_end << " gives " << result.nearest_end_response;
  } else {
    result.status = InversionStatus::several_roots;
    message << "fit = " << target << " at " << result.roots.size() << " points in [" << lower << ", " << upper
            << "]:";
    for (double r : result.roots) message << " " << r;
  }
  result.message = message.str();
  return result;
}

}  // namespace demcal::optimizers
