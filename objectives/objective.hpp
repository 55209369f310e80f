#pragma once
// The study objective: parameter point -> rig runs (replicates with seeds) -> replicate means ->
// residuals against the bench measurements -> weighted sum of squares. A small value type in the
// spirit of a pagmo problem: bounds from the parameter space, `evaluate` for one point and `batch` for
// many points whose runs all go to one thread pool. Every run goes through the evaluation store, so a
// run already made (in this process or journaled by an earlier one) is reused, not repeated.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "objectives/evaluation_store.hpp"
#include "objectives/measurement.hpp"
#include "objectives/parameter_space.hpp"
#include "objectives/run_request.hpp"

namespace demcal::objectives {

struct StudyRig {
  std::string id;
  int replicates = 1;  // 1 .. 999 (replicate seeds of different rigs must not collide)
  // Config keys this rig depends on; empty = every parameter. Leaving out keys the rig ignores lets a
  // point that changes only them reuse the rig's earlier runs.
  std::vector<std::string> parameter_keys;
};

enum class SeedPolicy {
  // The same replicate seeds at every point: derive_seed(seed, rig_index * 1000 + i). Differences
  // between points are then not blurred by seed noise, which finite differences and local search need.
  common_random_numbers,
  // Seeds also mixed with the point, so that replicates at different points are independent samples.
  independent,
};

std::string to_string(SeedPolicy policy);
SeedPolicy parse_seed_policy(const std::string& text);  // "crn" / "common" or "independent"

struct Study {
  ParameterSpace space;
  std::vector<StudyRig> rigs;
  std::vector<Measurement> measurements;
  std::uint64_t seed = 1;
  SeedPolicy seed_policy = SeedPolicy::common_random_numbers;
};

struct ObjectiveOptions {
  int threads = 0;  // concurrent rig runs in a batch; <= 0: OpenMP default
  // Residual used when an observable was not measurable in any replicate, so that optimizers are
  // pushed away from such regions instead of receiving NaN.
  double unmeasurable_residual = 10.0;
  std::shared_ptr<EvaluationStore> store;  // null: a private in-memory store
  ConfigHashFunction config_hash;          // empty: hash_rig_and_parameters
};

// Same conventions as experiments::ObservableSummary.
struct ObservableStats {
  double mean = 0.0;           // over measurable (finite) replicates; NaN if none
  double std = 0.0;            // sample standard deviation (n - 1); NaN if n < 2
  int n = 0;                   // measurable replicates
  int invalid = 0;             // replicates that returned NaN or infinity, or lacked the observable
  std::vector<double> values;  // replicate order, NaN kept
};

// Statistics of one observable over its replicate values (replicate order, NaN for unmeasurable ones).
ObservableStats summarise_values(std::vector<double> values);

struct Evaluation {
  Eigen::VectorXd x;        // free parameters, natural units
  ParameterMap parameters;  // every parameter by name
  std::map<std::string, std::map<std::string, ObservableStats>> observables;  // rig -> name -> stats
  Eigen::VectorXd simulated;  // replicate mean per measurement
  Eigen::VectorXd residuals;  // per measurement, weighted
  double scalar = 0.0;        // sum of squared residuals
  std::size_t runs = 0;       // rig runs this point needs
  std::size_t new_runs = 0;   // of which were simulated for it (not reused)
};

struct HistoryEntry {
  std::size_t rig_runs = 0;  // new rig runs spent by the objective up to and including this evaluation
  double scalar = 0.0;
  Eigen::VectorXd x;
};

class StudyObjective {
 public:
  // Throws std::invalid_argument naming the offending rig, measurement or parameter key.
  StudyObjective(Study study, RunFunction run, ObjectiveOptions options = {});

  const Study& study() const { return study_; }
  const ParameterSpace& space() const { return study_.space; }
  std::size_t dimension() const { return study_.space.free_size(); }
  std::size_t residual_count() const { return study_.measurements.size(); }
  const ObjectiveOptions& options() const { return options_; }
  void set_threads(int threads) { options_.threads = threads; }
  EvaluationStore& store() const { return *store_; }

  // The rig runs a point needs, rigs in study order, replicates in seed order.
  std::vector<RunRequest> runs_for(const Eigen::VectorXd& x) const;
  RunKey key_for(const RunRequest& request) const;

  Evaluation evaluate(const Eigen::VectorXd& x);
  // All runs of all points (deduplicated) in parallel; results in point order, independent of the
  // thread count. Points must lie inside the bounds (std::invalid_argument names the parameter).
  std::vector<Evaluation> batch(const std::vector<Eigen::VectorXd>& points);
  // Distinct runs of these points this objective has not made yet: what batch(points) would spend.
  std::size_t new_runs_for(const std::vector<Eigen::VectorXd>& points) const;
  double scalar(const Eigen::VectorXd& x) { return evaluate(x).scalar; }
  Eigen::VectorXd residuals(const Eigen::VectorXd& x) { return evaluate(x).residuals; }

  std::size_t evaluations() const { return evaluations_; }
  std::size_t rig_runs() const { return rig_runs_; }  // new runs spent through this objective
  const std::vector<HistoryEntry>& history() const { return history_; }

 private:
  std::uint64_t replicate_seed(std::size_t rig_index, int replicate, const Eigen::VectorXd& x) const;
  Evaluation gather(const Eigen::VectorXd& x, const std::vector<const Observables*>& run_results) const;

  Study study_;
  RunFunction run_;
  ObjectiveOptions options_;
  std::shared_ptr<EvaluationStore> store_;
  std::size_t evaluations_ = 0;
  std::size_t rig_runs_ = 0;
  std::vector<HistoryEntry> history_;
};

}  // namespace demcal::objectives
