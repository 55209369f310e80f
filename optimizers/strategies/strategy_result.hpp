#pragma once
// What every calibration strategy reports, in one shape so that strategies can be compared: the
// parameters, their uncertainty, how well the simulation then matches each measurement, what it cost
// in rig runs, how the error fell with the runs spent, and which parameters the data could not fix.
#include <Eigen/Core>
#include <cstddef>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "objectives/parameter_space.hpp"
#include "optimizers/strategies/paper_details.hpp"

namespace demcal::optimizers {

struct ConvergencePoint {
  std::size_t rig_runs = 0;  // runs the strategy had requested when this point was evaluated
  double error = 0.0;        // the study objective (weighted sum of squared residuals)
};

struct ObservableMatch {
  std::string rig;
  std::string observable;
  double simulated = 0.0;  // replicate mean at the strategy's parameters (NaN: not measurable)
  double simulated_std = 0.0;
  double measured = 0.0;
  double rel_error = 0.0;  // (simulated - measured) / measured
  std::string label() const { return rig + "." + observable; }
};

struct Identifiability {
  bool assessed = false;
  bool identifiable = false;
  int rank = 0;
  std::vector<std::string> parameters;    // free parameters, the Jacobian's column order
  Eigen::VectorXd singular_values;        // of the Jacobian in unit-box coordinates, descending
  Eigen::MatrixXd null_directions;        // unit-box coordinates, one unit column per unseen direction
  std::vector<std::string> unidentified;  // parameters that move along an unseen direction
  std::string statement;                  // plain sentences for the report
  std::vector<std::string> suggestions;   // observables that would pin the unidentified ones down
};

struct StrategyResult {
  std::string strategy;
  std::size_t rig_runs = 0;  // distinct rig runs the strategy needed (its cost)
  std::size_t simulated_runs = 0;
  std::size_t reused_runs = 0;  // found in the evaluation store (earlier session or other strategy)
  std::map<std::string, std::size_t> runs_per_rig;
  double rig_seconds = 0.0;                   // summed run times as recorded when each run was made
  double wall_s = 0.0;                        // elapsed time of this session's strategy run
  objectives::ParameterMap parameters;        // every parameter by name
  std::map<std::string, double> uncertainty;  // standard deviation, NaN = not available
  std::string uncertainty_note;
  double error = 0.0;  // study objective at `parameters`
  // Twin studies: the same objective at the true parameters (NaN otherwise); error <= noise_floor means
  // the strategy fits the data as well as the truth does.
  double noise_floor = std::numeric_limits<double>::quiet_NaN();
  std::vector<ObservableMatch> observables;
  std::vector<ConvergencePoint> history;
  Identifiability identifiability;
  std::string stop_reason;
  std::vector<std::string> warnings;
  std::optional<PaperDetails> paper;  // the paper path's intermediate data
  nlohmann::json details = nlohmann::json::object();
};

}  // namespace demcal::optimizers
