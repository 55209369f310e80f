#pragma once
// Progress of one strategy on a stream (stderr in the CLI): rig runs done (simulated / reused), the
// best error so far and an estimate of the time left from the planned number of runs and the mean
// time of the runs simulated so far. Lines are throttled so that cheap runs do not flood the terminal.
#include <chrono>
#include <cstddef>
#include <functional>
#include <mutex>
#include <optional>
#include <ostream>
#include <string>

namespace demcal::optimizers {

class ProgressReporter {
 public:
  // `out` may be null (silent). `threads`: concurrent runs, for the time estimate.
  ProgressReporter(std::ostream* out, std::string strategy, int threads, double min_interval_s = 1.0);

  // Upper bound (or exact count) of the runs the strategy will request; 0 = unknown.
  void set_planned(std::size_t runs, bool exact);
  void set_stage(const std::string& stage);
  // Polled for the best error so far when a line is printed; called from worker threads while the
  // strategy waits for its batch, so it must only read state that the batch does not change.
  void set_best_error_source(std::function<std::optional<double>()> source);
  void set_best_error(double error);

  // Called by the ledger after every run (thread-safe).
  void record_run(bool simulated, double wall_s, std::size_t runs_done);
  void finish(std::size_t runs_done, const std::string& note);

 private:
  void print_locked(std::size_t runs_done, bool force);

  std::ostream* out_;
  std::string strategy_;
  int threads_;
  double min_interval_s_;
  std::mutex mutex_;
  std::size_t planned_ = 0;
  bool planned_exact_ = false;
  std::string stage_;
  std::function<std::optional<double>()> best_source_;
  std::optional<double> best_;
  std::size_t simulated_ = 0;
  double simulated_seconds_ = 0.0;
  std::chrono::steady_clock::time_point last_print_{};
};

}  // namespace demcal::optimizers
