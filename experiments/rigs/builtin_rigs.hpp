#pragma once
// The rigs shipped with demcal.
namespace demcal::experiments {
// Registers every built-in rig with the registry of experiments/rig.hpp (called once, on first lookup).
void register_builtin_rigs();
}  // namespace demcal::experiments
