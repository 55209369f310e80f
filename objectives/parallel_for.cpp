#include "objectives/parallel_for.hpp"

#include <omp.h>

#include <algorithm>
#include <exception>
#include <vector>

namespace demcal::objectives {

int resolve_thread_count(int threads) { return threads > 0 ? threads : std::max(1, omp_get_max_threads()); }

void parallel_for(std::size_t n, int threads, const std::function<void(std::size_t)>& job) {
  if (n == 0) return;
  const int team =
      static_cast<int>(std::min<std::size_t>(n, static_cast<std::size_t>(resolve_thread_count(threads))));
  std::vector<std::exception_ptr> errors(n);
  const auto count = static_cast<long long>(n);
  // Dynamic scheduling: rig runs differ widely in cost, so a static split would leave threads idle.
#pragma omp parallel for schedule(dynamic, 1) num_threads(team) if (team > 1)
  for (long long j = 0; j < count; ++j) {
    try {
      job(static_cast<std::size_t>(j));
    } catch (...) {
      errors[static_cast<std::size_t>(j)] = std::current_exception();
    }
  }
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace demcal::objectives
