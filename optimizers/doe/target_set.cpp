#include "optimizers/doe/target_set.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace demcal::optimizers {

namespace {

void validate(const Eigen::VectorXd& lower, const Eigen::VectorXd& upper, const TargetSetOptions& options) {
  if (lower.size() == 0 || lower.size() != upper.size())
    throw std::invalid_argument("target set: lower bounds have " + std::to_string(lower.size()) +
                                " entries, upper bounds " + std::to_string(upper.size()));
  for (Eigen::Index j = 0; j < lower.size(); ++j)
    if (!(lower[j] < upper[j]))
      throw std::invalid_argument("target set: factor " + std::to_string(j) +
                                  " has lower bound >= upper bound");
  if (options.grid_points < 2)
    throw std::invalid_argument("target set: grid_points must be >= 2, got " +
                                std::to_string(options.grid_points));
  if (options.centre && options.centre->size() != lower.size())
    throw std::invalid_argument("target set: centre has the wrong number of factors");
  if (options.scale && (options.scale->size() != lower.size() || (options.scale->array() <= 0.0).any()))
    throw std::invalid_argument("target set: scale needs one positive entry per factor");
}

// Root of g along [a, b] on one coordinate of x, given a sign change of g between the ends.
Eigen::VectorXd bisect(const ScalarField& g, Eigen::VectorXd x, Eigen::Index axis, double a, double b) {
  x[axis] = a;
  const bool negative_at_a = g(x) < 0.0;
  for (int iteration = 0; iteration < 200; ++iteration) {
    const double m = 0.5 * (a + b);
    if (m <= a || m >= b) break;
    x[axis] = m;
    const double gm = g(x);
    if (gm == 0.0) return x;
    if ((gm < 0.0) == negative_at_a) {
      a = m;
    } else {
      b = m;
    }
  }
  x[axis] = 0.5 * (a + b);
  return x;
}

Eigen::VectorXd grid_node(const Eigen::VectorXd& lower, const Eigen::VectorXd& upper, int points,
                          const std::vector<int>& index) {
  Eigen::VectorXd x(lower.size());
  for (Eigen::Index j = 0; j < lower.size(); ++j)
    x[j] = lower[j] + (upper[j] - lower[j]) * index[static_cast<size_t>(j)] / (points - 1);
  return x;
}

// Sequential linearisation toward the point of {f = target} nearest the centre, in scaled coordinates
// z = (x - c) / s: the nearest point of the tangent plane is g (target - f + g.z) / |g|^2.
std::optional<Eigen::VectorXd> nearest_on_surface(const ScalarField& f, const GradientField& gradient,
                                                  double target, Eigen::VectorXd x,
                                                  const Eigen::VectorXd& centre, const Eigen::VectorXd& scale,
                                                  const Eigen::VectorXd& lower,
                                                  const Eigen::VectorXd& upper) {
  for (int iteration = 0; iteration < 100; ++iteration) {
    const Eigen::VectorXd z = (x - centre).cwiseQuotient(scale);
    const Eigen::VectorXd g = gradient(x).cwiseProduct(scale);
    const double g2 = g.squaredNorm();
    if (!(g2 > 0.0) || !std::isfinite(g2)) return std::nullopt;
    const Eigen::VectorXd z_next = g * ((target - f(x) + g.dot(z)) / g2);
    x = centre + z_next.cwiseProduct(scale);
    if ((z_next - z).norm() < 1e-14 * (1.0 + z.norm())) break;
  }
  const double tolerance = 1e-12 * (1.0 + std::abs(target));
  if ((x.array() < lower.array()).any() || (x.array() > upper.array()).any()) return std::nullopt;
  if (!(std::abs(f(x) - target) <= tolerance)) return std::nullopt;
  return x;
}

}  // namespace

TargetSet solve_target_set(const ScalarField& response, const Eigen::VectorXd& lower,
                           const Eigen::VectorXd& upper, double target, const TargetSetOptions& options,
                           const GradientField& gradient) {
  validate(lower, upper, options);
  if (!response) throw std::invalid_argument("target set: no response function given");
  const Eigen::Index k = lower.size();
  const int n = options.grid_points;
  const ScalarField offset = [&](const Eigen::VectorXd& x) { return response(x) - target; };
  TargetSet set;
  set.target = target;

  // Scanning lines parallel to every axis catches the parts of the surface that are nearly parallel
  // to any single axis, which a scan along one axis would sample sparsely.
  for (Eigen::Index axis = 0; axis < k; ++axis) {
    std::vector<int> index(static_cast<size_t>(k), 0);
    while (true) {
      Eigen::VectorXd x = grid_node(lower, upper, n, index);
      double previous_value = 0.0, previous_coordinate = 0.0;
      for (int i = 0; i < n; ++i) {
        x[axis] = lower[axis] + (upper[axis] - lower[axis]) * i / (n - 1);
        const double value = offset(x);
        if (value == 0.0 && axis == 0) set.points.push_back({x, response(x)});
        if (i > 0 && value != 0.0 && previous_value != 0.0 && (value < 0.0) != (previous_value < 0.0)) {
          const Eigen::VectorXd root = bisect(offset, x, axis, previous_coordinate, x[axis]);
          set.points.push_back({root, response(root)});
        }
        previous_value = value;
        previous_coordinate = x[axis];
      }
      // Next line: odometer over the other axes.
      Eigen::Index j = 0;
      for (; j < k; ++j) {
        if (j == axis) continue;
        if (++index[static_cast<size_t>(j)] < n) break;
        index[static_cast<size_t>(j)] = 0;
      }
      if (j == k) break;
    }
  }
  if (set.points.empty()) return set;

  set.extent_min = set.points.front().x;
  set.extent_max = set.points.front().x;
  for (const auto& p : set.points) {
    set.extent_min = set.extent_min.cwiseMin(p.x);
    set.extent_max = set.extent_max.cwiseMax(p.x);
  }
  set.unique =
      ((set.extent_max - set.extent_min).array() <= options.uniqueness_fraction * (upper - lower).array())
          .all();

  const Eigen::VectorXd centre = options.centre.value_or(0.5 * (lower + upper));
  const Eigen::VectorXd scale = options.scale.value_or(0.5 * (upper - lower));
  const auto scaled_distance = [&](const Eigen::VectorXd& x) {
    return (x - centre).cwiseQuotient(scale).norm();
  };
  const TargetPoint* nearest = &set.points.front();
  for (const auto& p : set.points)
    if (scaled_distance(p.x) < scaled_distance(nearest->x)) nearest = &p;
  set.closest_to_centre = *nearest;

  const GradientField numeric_gradient = [&](const Eigen::VectorXd& x) {
    Eigen::VectorXd g(k);
    for (Eigen::Index j = 0; j < k; ++j) {
      const double h = 1e-6 * (upper[j] - lower[j]);
      Eigen::VectorXd forward = x, backward = x;
      forward[j] += h;
      backward[j] -= h;
      g[j] = (response(forward) - response(backward)) / (2.0 * h);
    }
    return g;
  };
  const auto polished = nearest_on_surface(response, gradient ? gradient : numeric_gradient, target,
                                           nearest->x, centre, scale, lower, upper);
  if (polished && scaled_distance(*polished) <= scaled_distance(nearest->x))
    set.closest_to_centre = TargetPoint{*polished, response(*polished)};
  return set;
}

TargetSet solve_target_set(const ResponseSurface& surface, const Eigen::VectorXd& lower,
                           const Eigen::VectorXd& upper, double target, const TargetSetOptions& options) {
  return solve_target_set([&](const Eigen::VectorXd& x) { return surface.predict(x); }, lower, upper, target,
                          options, [&](const Eigen::VectorXd& x) { return surface.gradient(x); });
}

}  // namespace demcal::optimizers
