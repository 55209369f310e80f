#pragma once
// Parallel regions that cost nothing on one thread.
//
// libgomp (GCC 12) makes a futex system call for every parallel region it enters, even when the
// region's if clause is false and one thread runs it. A one-piece rig steps a few microseconds of
// physics at a time, and the call cost it more than the physics (about 600000 calls for one tilting-plate
// run; strace -c). On one thread the region therefore runs as a plain call, never entering OpenMP.
// The region may hold orphaned worksharing constructs (omp for, omp single, omp critical): outside a
// team they run as a team of one, with no synchronisation. Inside someone else's active team (a
// caller's own parallel loop over systems) they would bind to that team and split its work among
// threads that run other systems, so there a one-thread region is entered after all.
#include <omp.h>

namespace demcal::dem {

template <class Region>
void parallel_region(int threads, Region&& region) {
  if (threads <= 1 && !omp_in_parallel()) {
    region();
    return;
  }
#pragma omp parallel num_threads(threads > 1 ? threads : 1)
  region();
}

}  // namespace demcal::dem
