#pragma once
// The machine's core-to-core latency: how long a cache line written on one core takes to reach another.
// Two threads of the engine meet once per step and exchange the state of the bodies along their
// blocks' boundary, so the two-thread rate depends on this figure (a virtual machine's two vCPUs may sit
// on one core complex of the host or on two, and be moved between them).
#include <nlohmann/json.hpp>

namespace demcal::bench {

struct CoreLatencyOptions {
  int round_trips = 200000;
};

// {"one_way_ns": median over 5 batches, "one_way_ns_batches": [...], "cpus": [first, second]}. Throws if
// the process may run on fewer than two CPUs.
nlohmann::json run_core_latency(const CoreLatencyOptions& o);

}  // namespace demcal::bench
