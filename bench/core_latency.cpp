#include "bench/core_latency.hpp"

#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace demcal::bench {

namespace {

// The first two CPUs this process may run on.
std::vector<int> two_cpus() {
  cpu_set_t allowed;
  CPU_ZERO(&allowed);
  if (sched_getaffinity(0, sizeof allowed, &allowed) != 0)
    throw std::runtime_error("sched_getaffinity failed");
  std::vector<int> cpus;
  for (int c = 0; c < CPU_SETSIZE && cpus.size() < 2; ++c)
    if (CPU_ISSET(c, &allowed)) cpus.push_back(c);
  if (cpus.size() < 2) throw std::runtime_error("bench cores: the process may run on one CPU only");
  return cpus;
}

void pin_to(int cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  if (pthread_setaffinity_np(pthread_self(), sizeof set, &set) != 0)
    throw std::runtime_error("bench cores: cannot pin a thread to CPU " + std::to_string(cpu));
}

// One batch of ping-pong: the first thread writes an odd value, the second answers with the next even one;
// each round trip moves the line twice.
double one_way_ns(int first, int second, int round_trips) {
  alignas(64) std::atomic<int> line{0};
  std::thread answer([&] {
    pin_to(second);
    for (int i = 0; i < round_trips; ++i) {
      while (line.load(std::memory_order_acquire) != 2 * i + 1) {
      }
      line.store(2 * i + 2, std::memory_order_release);
    }
  });
  pin_to(first);
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < round_trips; ++i) {
    line.store(2 * i + 1, std::memory_order_release);
    while (line.load(std::memory_order_acquire) != 2 * i + 2) {
    }
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  answer.join();
  return seconds / round_trips / 2 * 1e9;
}

}  // namespace

nlohmann::json run_core_latency(const CoreLatencyOptions& o) {
  if (o.round_trips < 1) throw std::invalid_argument("bench cores: round trips must be positive");
  const std::vector<int> cpus = two_cpus();
  std::vector<double> batches;
  // Run on a thread of its own, so that the caller's affinity is left as it was.
  std::thread probe([&] {
    for (int b = 0; b < 5; ++b) batches.push_back(one_way_ns(cpus[0], cpus[1], o.round_trips));
  });
  probe.join();
  std::vector<double> sorted = batches;
  std::sort(sorted.begin(), sorted.end());
  return {{"one_way_ns", sorted[sorted.size() / 2]},
          {"one_way_ns_batches", batches},
          {"cpus", cpus},
          {"round_trips", o.round_trips}};
}

}  // namespace demcal::bench
