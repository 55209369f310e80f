#include "optimizers/strategies/progress.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace demcal::optimizers {

namespace {

std::string format_duration(double seconds) {
  char buffer[64];
  if (seconds < 90) {
    std::snprintf(buffer, sizeof buffer, "%.0f s", seconds);
  } else if (seconds < 5400) {
    std::snprintf(buffer, sizeof buffer, "%.1f min", seconds / 60.0);
  } else {
    std::snprintf(buffer, sizeof buffer, "%.1f h", seconds / 3600.0);
  }
  return buffer;
}

}  // namespace

ProgressReporter::ProgressReporter(std::ostream* out, std::string strategy, int threads,
                                   double min_interval_s)
    : out_(out),
      strategy_(std::move(strategy)),
      threads_(std::max(1, threads)),
      min_interval_s_(min_interval_s) {}

void ProgressReporter::set_planned(std::size_t runs, bool exact) {
  std::lock_guard lock(mutex_);
  planned_ = runs;
  planned_exact_ = exact;
}

void ProgressReporter::set_stage(const std::string& stage) {
  std::lock_guard lock(mutex_);
  stage_ = stage;
}

void ProgressReporter::set_best_error_source(std::function<std::optional<double>()> source) {
  std::lock_guard lock(mutex_);
  best_source_ = std::move(source);
}

void ProgressReporter::set_best_error(double error) {
  std::lock_guard lock(mutex_);
  if (!best_ || error < *best_) best_ = error;
}

void ProgressReporter::record_run(bool simulated, double wall_s, std::size_t runs_done) {
  std::lock_guard lock(mutex_);
  if (simulated) {
    ++simulated_;
    simulated_seconds_ += wall_s;
  }
  print_locked(runs_done, false);
}

void ProgressReporter::finish(std::size_t runs_done, const std::string& note) {
  std::lock_guard lock(mutex_);
  stage_ = note;
  planned_ = runs_done;
  planned_exact_ = true;
  print_locked(runs_done, true);
}

void ProgressReporter::print_locked(std::size_t runs_done, bool force) {
  if (!out_) return;
  const auto now = std::chrono::steady_clock::now();
  if (!force && last_print_ != std::chrono::steady_clock::time_point{} &&
      std::chrono::duration<double>(now - last_print_).count() < min_interval_s_)
    return;
  last_print_ = now;
  if (best_source_) {
    if (const auto b = best_source_(); b && (!best_ || *b < *best_)) best_ = b;
  }
  std::string line = "[" + strategy_ + "]";
  if (!stage_.empty()) line += " " + stage_ + ":";
  line += " rig runs " + std::to_string(runs_done);
  if (planned_ > 0) line += std::string(planned_exact_ ? "/" : "/<=") + std::to_string(planned_);
  line += " (" + std::to_string(simulated_) + " simulated, " +
          std::to_string(runs_done - std::min(runs_done, simulated_)) + " reused)";
  if (best_) {
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, ", best error %.4g", *best_);
    line += buffer;
  }
  if (planned_ > runs_done && simulated_ > 0) {
    const double per_run = simulated_seconds_ / static_cast<double>(simulated_);
    const double left = per_run * static_cast<double>(planned_ - runs_done) / threads_;
    line +=
        std::string(", ") + (planned_exact_ ? "about " : "at most about ") + format_duration(left) + " left";
  }
  *out_ << line << "\n" << std::flush;
}

}  // namespace demcal::optimizers
