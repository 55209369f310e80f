#include "experiments/parallel_for.hpp"

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <exception>
#include <thread>
#include <vector>

namespace demcal::experiments {

int resolve_thread_count(int threads) { return threads > 0 ? threads : std::max(1, omp_get_max_threads()); }

void parallel_for(std::size_t n, int threads, const std::function<void(std::size_t)>& job) {
  if (n == 0) return;
  const std::size_t team = std::min<std::size_t>(n, static_cast<std::size_t>(resolve_thread_count(threads)));
  std::vector<std::exception_ptr> errors(n);
  // Plain threads pulling the next index (dynamic scheduling: rig runs differ widely in cost). Not an
  // OpenMP team: the engine inside each job runs its one-thread regions as plain calls only outside one
  // (dem/parallel.hpp).
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    for (std::size_t j = next++; j < n; j = next++) {
      try {
        job(j);
      } catch (...) {
        errors[j] = std::current_exception();
      }
    }
  };
  std::vector<std::thread> pool;
  for (std::size_t t = 1; t < team; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace demcal::experiments
