#include "experiments/rigs/builtin_rigs.hpp"

#include "experiments/rigs/drop.hpp"
#include "experiments/rigs/repose.hpp"
#include "experiments/rigs/roll.hpp"
#include "experiments/rigs/screw.hpp"
#include "experiments/rigs/slide.hpp"

namespace demcal::experiments {

void register_builtin_rigs() {
  register_drop_rig();
  register_slide_rig();
  register_roll_rig();
  register_repose_rig();
  register_screw_rig();
}

}  // namespace demcal::experiments
