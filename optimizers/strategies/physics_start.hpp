#pragma once
// The start of the direct strategies. "physics": each measurement whose closed-form inverse is known
// (closed_form_inverses.hpp) gives its contact parameter before any rig has run: the drop rebound the
// piece-plate restitution, the sliding angle the piece-plate static friction, the rolling distance the
// piece-plate rolling friction, the repose angle the piece-piece static friction. Every other free
// parameter starts at the centre of its range, and every value is clamped into its bounds. "centre":
// the centre of the box. Named values from the study replace either.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "objectives/objective.hpp"
#include "optimizers/study/study_definition.hpp"

namespace demcal::optimizers {

struct StartPoint {
  Eigen::VectorXd x;                 // free parameters, natural units, inside the bounds
  std::vector<std::string> sources;  // per free parameter: where its value came from
};

// `study` holds the measured values the strategy sees (in a twin study the synthetic ones). Rig
// geometry (drop height, incline) comes from the study's rig configs, or the rigs' defaults when they
// are not loaded. A measurement of a rig whose kind has no inverse is ignored.
StartPoint physics_start(const StudyDefinition& definition, const objectives::Study& study);

// `kind` with `values` (parameter name -> value) replacing the start's value of those parameters.
StartPoint direct_start(const StudyDefinition& definition, const objectives::Study& study, StartKind kind,
                        const objectives::ParameterMap& values);

// "physics" / "centre".
std::string to_string(StartKind kind);

}  // namespace demcal::optimizers
