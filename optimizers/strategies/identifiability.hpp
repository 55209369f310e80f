#pragma once
// Which parameters the measurements cannot fix, said in plain words, with the observables that would
// fix them. From a Jacobian (direct strategies) or from a solution set that is not a point (paper path).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "objectives/parameter_space.hpp"
#include "optimizers/strategies/strategy_result.hpp"

namespace demcal::optimizers {

// A parameter counts as unidentified when its share of an unseen unit-box direction exceeds this.
inline constexpr double kNullShare = 0.2;
// Singular values below this fraction of the largest mark a weakly identified direction.
inline constexpr double kWeakRatio = 1e-3;

// `jacobian_unit`: d residual / d unit-box coordinate of the free parameters.
Identifiability assess_identifiability(const Eigen::MatrixXd& jacobian_unit,
                                       const objectives::ParameterSpace& space, double rank_tolerance = 1e-6);

// Extra observables that would pin down the parameters with these config keys, grouped by contact pair
// ("contact.stem-stem.static_friction" -> a second repose condition, a shear or discharge test, ...).
std::vector<std::string> suggest_observables(const std::vector<std::string>& parameter_keys);

// The paper path's stem-stem stage: the solution set of the response surface, not unique when
// it spans more than a point. `extent_*` are natural units, one entry per factor parameter.
Identifiability identifiability_from_solution_set(const objectives::ParameterSpace& space,
                                                  const std::vector<std::string>& factor_parameters,
                                                  bool unique, bool empty, const Eigen::VectorXd& extent_min,
                                                  const Eigen::VectorXd& extent_max,
                                                  const std::string& response_label, double target);

}  // namespace demcal::optimizers
