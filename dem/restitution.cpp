#include "dem/restitution.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

namespace demcal::dem {
namespace {

// RK4 on the dimensionless impact; the contact ends when the overlap returns to zero.
double integrate_impact(double beta_abs) {
  const double c = std::sqrt(5.0) * beta_abs;
  auto accel = [c](double x, double v) {
    if (x <= 0) return 0.0;
    const double sx = std::sqrt(x);
    const double f = -x * sx - c * std::sqrt(sx) * v;
    return std::min(f, 0.0);  // no attraction
  };
  double x = 0, v = 1;
  const double h = 1e-3;
  for (int i = 0; i < 10000000; ++i) {
    const double k1x = v, k1v = accel(x, v);
    const double k2x = v + 0.5 * h * k1v, k2v = accel(x + 0.5 * h * k1x, v + 0.5 * h * k1v);
    const double k3x = v + 0.5 * h * k2v, k3v = accel(x + 0.5 * h * k2x, v + 0.5 * h * k2v);
    const double k4x = v + h * k3v, k4v = accel(x + h * k3x, v + h * k3v);
    const double xn = x + h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
    const double vn = v + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    if (xn <= 0 && i > 0) return -vn;
    if (vn >= 0 && xn < 1e-12) return 0.0;  // stopped inside the contact: fully damped
    x = xn;
    v = vn;
  }
  return 0.0;
}

// Table of e over a grid of beta, monotonically decreasing in beta.
struct Table {
  std::vector<double> beta, e;
};

const Table& table() {
  static Table t;
  static std::once_flag once;
  std::call_once(once, [] {
    const int n = 200;
    for (int i = 0; i <= n; ++i) {
      // Dense near beta = 0 (e near 1); beta up to 8 covers e down to ~1e-4.
      const double s = static_cast<double>(i) / n;
      const double b = 8.0 * s * s;
      t.beta.push_back(b);
      t.e.push_back(b == 0 ? 1.0 : integrate_impact(b));
    }
  });
  return t;
}

}  // namespace

double hertz_restitution_for_damping(double beta_abs) { return integrate_impact(beta_abs); }

double damping_for_restitution(double e, RestitutionModel model) {
  if (!(e > 0 && e <= 1))
    throw std::invalid_argument("restitution must be in (0, 1], got " + std::to_string(e));
  if (e == 1) return 0.0;
  if (model == RestitutionModel::kLinearFormula) {
    const double l = std::log(e);
    return -l / std::sqrt(l * l + M_PI * M_PI);
  }
  // Calibration loops ask for the same few values over and over.
  static std::mutex cache_mutex;
  static std::map<double, double> cache;
  {
    std::lock_guard lock(cache_mutex);
    if (auto it = cache.find(e); it != cache.end()) return it->second;
  }
  const double beta = exact_damping_for_restitution(e);
  std::lock_guard lock(cache_mutex);
  cache.emplace(e, beta);
  return beta;
}

double exact_damping_for_restitution(double e) {
  const Table& t = table();
  // Bracket in the table, then refine by bisection on the exact solution.
  auto it = std::lower_bound(t.e.rbegin(), t.e.rend(), e);  // e ascending when reversed
  if (it == t.e.rend()) return t.beta.back();
  const size_t hi_idx = static_cast<size_t>(t.e.rend() - it) - 1;                   // index with e >= target
  double lo = t.beta[hi_idx];                                                       // e(lo) >= e
  double hi = hi_idx + 1 < t.beta.size() ? t.beta[hi_idx + 1] : t.beta.back() * 2;  // e(hi) < e
  for (int k = 0; k < 40; ++k) {
    const double mid = 0.5 * (lo + hi);
    if (integrate_impact(mid) > e)
      lo = mid;
    else
      hi = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace demcal::dem
