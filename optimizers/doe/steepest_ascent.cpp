#include "optimizers/doe/steepest_ascent.hpp"

#include <cmath>
#include <stdexcept>

namespace demcal::optimizers {

std::vector<CodedFactor> SteepestAscentResult::coded_factors(const std::vector<std::string>& names,
                                                             double axial_distance) const {
  if (static_cast<Eigen::Index>(names.size()) != centre.size())
    throw std::invalid_argument("steepest ascent: " + std::to_string(names.size()) + " factor names for " +
                                std::to_string(centre.size()) + " parameters");
  if (!(axial_distance > 0.0)) throw std::invalid_argument("steepest ascent: axial distance must be > 0");
  std::vector<CodedFactor> factors;
  for (size_t j = 0; j < names.size(); ++j) {
    const auto i = static_cast<Eigen::Index>(j);
    factors.push_back({names[j], centre[i], half_range[i] / axial_distance});
  }
  return factors;
}

SteepestAscentResult choose_steepest_ascent_step(const std::vector<Eigen::VectorXd>& parameters,
                                                 const std::vector<double>& responses, double target) {
  if (parameters.empty()) throw std::invalid_argument("steepest ascent: the path has no steps");
  if (parameters.size() != responses.size())
    throw std::invalid_argument("steepest ascent: " + std::to_string(parameters.size()) + " steps but " +
                                std::to_string(responses.size()) + " responses");
  if (target == 0.0)
    throw std::invalid_argument("steepest ascent: the target must be non-zero (relative error)");
  SteepestAscentResult result;
  result.target = target;
  for (size_t i = 0; i < parameters.size(); ++i) {
    if (parameters[i].size() != parameters.front().size())
      throw std::invalid_argument("steepest ascent: step " + std::to_string(i + 1) + " has " +
                                  std::to_string(parameters[i].size()) + " parameters, step 1 has " +
                                  std::to_string(parameters.front().size()));
    result.path.push_back({static_cast<int>(i) + 1, parameters[i], responses[i],
                           std::abs(responses[i] - target) / std::abs(target)});
    if (result.path[i].relative_error < result.path[result.best].relative_error) result.best = i;
  }
  const size_t best = result.best;
  if (best > 0) result.previous = best - 1;
  if (best + 1 < result.path.size()) result.next = best + 1;
  result.best_at_path_end = !result.previous || !result.next;
  result.centre = result.path[best].parameters;
  if (result.previous && result.next) {
    result.half_range =
        0.5 * (result.path[*result.next].parameters - result.path[*result.previous].parameters).cwiseAbs();
  } else if (result.previous || result.next) {
    const size_t neighbour = result.previous ? *result.previous : *result.next;
    result.half_range = (result.path[neighbour].parameters - result.centre).cwiseAbs();
  } else {
    result.half_range = Eigen::VectorXd::Zero(result.centre.size());
  }
  return result;
}

SteepestAscentResult run_steepest_ascent(const Eigen::VectorXd& start, const Eigen::VectorXd& step, int steps,
                                         const ResponseFunction& response, double target) {
  if (steps < 1)
    throw std::invalid_argument("steepest ascent: step count must be >= 1, got " + std::to_string(steps));
  if (start.size() != step.size())
    throw std::invalid_argument("steepest ascent: start has " + std::to_string(start.size()) +
                                " parameters, step has " + std::to_string(step.size()));
  if (!response) throw std::invalid_argument("steepest ascent: no response function given");
  std::vector<Eigen::VectorXd> parameters;
  std::vector<double> responses;
  for (int i = 0; i < steps; ++i) {
    parameters.push_back(start + static_cast<double>(i) * step);
    responses.push_back(response(parameters.back()));
  }
  return choose_steepest_ascent_step(parameters, responses, target);
}

}  // namespace demcal::optimizers
