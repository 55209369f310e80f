#pragma once
// Benchmark scenes: the settling bed of ../shared/bench/liggghts-settle.in (8000 spheres) and a box
// of falling multi-sphere stem pieces.
#include <cstdint>
#include <nlohmann/json.hpp>

namespace demcal::bench {

struct SettleOptions {
  int spheres = 8000;
  std::int64_t steps = 30000;
  std::int64_t warmup = 0;  // untimed steps before the timed ones (e.g. to profile the settled bed)
  int threads = 1;
  std::uint64_t seed = 15485863;
};

struct ClumpBoxOptions {
  int pieces = 300;
  std::int64_t steps = 80000;  // 0.5 s: the top layer of 300 pieces lands
  int threads = 1;
  std::uint64_t seed = 1;
  std::string resolution = "coarse";
};

// Both return {"sphere_steps_per_s", "threads", "wall_s", "final_kinetic_energy_J", "final_com_height_mm",
// ...}.
nlohmann::json run_settle(const SettleOptions& o);
nlohmann::json run_clump_box(const ClumpBoxOptions& o);

}  // namespace demcal::bench
