#include "experiments/rigs/builtin_rigs.hpp"

namespace demcal::experiments {

void register_builtin_rigs() {}

}  // namespace demcal::experiments
