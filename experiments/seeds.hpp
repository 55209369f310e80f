#pragma once
// Seeds of independent replicates. Replicate i of a run with seed s uses derive_seed(s, i), so a
// replicate's random stream depends only on (s, i): not on the thread that runs it, nor on how many
// replicates run.
#include <cstdint>

namespace demcal::experiments {

// One step of the splitmix64 generator (Steele, Lea, Flood 2014; Vigna's reference code): advances
// `state` by the golden-ratio increment and returns the mixed state. From state 0 the outputs are
// 0xE220A8397B1DCDAF, 0x6E789E6AA1B965F4, 0x06C45D188009454F, ...
std::uint64_t splitmix64_next(std::uint64_t& state);

// Output number `stream` (0-based) of a splitmix64 generator whose state starts at mix(base). Mixing
// the base first keeps nearby bases (s and s + 1) from producing shifted copies of one sequence.
std::uint64_t derive_seed(std::uint64_t base, std::uint64_t stream);

}  // namespace demcal::experiments
