#pragma once
// Direct minimisation of the study objective's weighted sum of squares with any derivative-free NLopt
// algorithm, named as NLopt names it ("LN_BOBYQA", "GN_DIRECT_L", ...). The search runs in the unit box
// [0, 1]^n over the free parameters so that tolerances and initial steps mean the same for a friction
// coefficient and a restitution.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "objectives/objective.hpp"

namespace demcal::optimizers {

struct NloptOptions {
  std::string algorithm = "LN_BOBYQA";
  std::string local_algorithm = "LN_BOBYQA";  // for the MLSL family, which needs a local search
  int max_evaluations = 200;                  // objective evaluations
  std::size_t max_rig_runs = 0;               // new rig runs; 0 = no limit
  // Tolerances; x tolerances are in the unit box (fractions of each parameter's range).
  double xtol_rel = 0.0;
  double xtol_abs = 1e-8;
  double ftol_rel = 0.0;
  double ftol_abs = 0.0;
  double stopval = -std::numeric_limits<double>::infinity();
  double initial_step = 0.1;          // unit box; <= 0 lets NLopt choose
  std::optional<Eigen::VectorXd> x0;  // natural units; default: the parameter space's centre
  int population = 0;                 // 0 = NLopt's default (CRS2, ISRES, MLSL, ESCH)
  std::uint64_t random_seed = 1;      // for the stochastic algorithms
};

struct NloptResult {
  std::string algorithm;
  Eigen::VectorXd x;                    // best point found, natural units
  objectives::ParameterMap parameters;  // every parameter by name at x
  double f = std::numeric_limits<double>::infinity();
  std::size_t evaluations = 0;
  std::size_t rig_runs = 0;                       // new rig runs spent by this minimisation
  std::vector<objectives::HistoryEntry> history;  // this minimisation's evaluations, rig_runs from its start
  std::string result_code;  // NLopt's result name, e.g. "XTOL_REACHED", "MAXEVAL_REACHED", "FORCED_STOP"
  std::string stop_reason;  // one readable sentence
  bool success = false;     // NLopt reported success (including budget limits)
};

// The derivative-free algorithms available in the linked NLopt.
std::vector<std::string> nlopt_algorithm_names();
// Throws std::invalid_argument listing nlopt_algorithm_names() for an unknown or unusable name.
int nlopt_algorithm_by_name(const std::string& name);

// Evaluation errors inside the objective are rethrown unchanged after NLopt has been stopped.
NloptResult minimize_nlopt(objectives::StudyObjective& objective, const NloptOptions& options = {});

}  // namespace demcal::optimizers
