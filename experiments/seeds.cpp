#include "experiments/seeds.hpp"

namespace demcal::experiments {

namespace {
constexpr std::uint64_t kGoldenGamma = 0x9E3779B97F4A7C15ULL;

constexpr std::uint64_t mix(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}
}  // namespace

std::uint64_t splitmix64_next(std::uint64_t& state) {
  state += kGoldenGamma;
  return mix(state);
}

std::uint64_t derive_seed(std::uint64_t base, std::uint64_t stream) {
  // Jump straight to the requested output: the state after stream + 1 steps.
  return mix(mix(base) + (stream + 1) * kGoldenGamma);
}

}  // namespace demcal::experiments
