#include "objectives/run_request.hpp"

#include <bit>
#include <cstring>

namespace demcal::objectives {

namespace {

constexpr std::uint64_t kFnvOffset = 14695981039346656037ull;
constexpr std::uint64_t kFnvPrime = 1099511628211ull;

void mix_bytes(std::uint64_t& h, const void* data, std::size_t n) {
  const auto* bytes = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) {
    h ^= bytes[i];
    h *= kFnvPrime;
  }
}

void mix_string(std::uint64_t& h, const std::string& s) {
  const std::uint64_t n = s.size();  // length prefix keeps ("ab","c") apart from ("a","bc")
  mix_bytes(h, &n, sizeof n);
  mix_bytes(h, s.data(), s.size());
}

}  // namespace

std::uint64_t hash_rig_and_parameters(const RunRequest& request) {
  std::uint64_t h = kFnvOffset;
  mix_string(h, request.rig);
  for (const auto& [key, value] : request.parameters) {
    mix_string(h, key);
    // -0.0 and 0.0 are the same simulation.
    const std::uint64_t bits = value == 0.0 ? 0 : std::bit_cast<std::uint64_t>(value);
    mix_bytes(h, &bits, sizeof bits);
  }
  return h;
}

}  // namespace demcal::objectives
