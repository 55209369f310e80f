#pragma once
// Runs job(0..n-1) on a pool of plain threads (the calling one among them). Each job writes only its
// own result slot, so what callers gather afterwards does not depend on the thread count. The first
// failing job (by index, not by time) has its exception rethrown once all jobs have ended.
#include <cstddef>
#include <functional>

namespace demcal::experiments {

// threads <= 0: the OpenMP default (OMP_NUM_THREADS or the core count).
int resolve_thread_count(int threads);

void parallel_for(std::size_t n, int threads, const std::function<void(std::size_t)>& job);

}  // namespace demcal::experiments
