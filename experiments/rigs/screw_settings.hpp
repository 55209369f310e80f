#pragma once
// Settings of the screw-conveyor rig, read from the `[rig]` table (keys listed in screw.hpp).
#include <string>

#include "experiments/config.hpp"
#include "experiments/rigs/screw_feed.hpp"
#include "experiments/rigs/screw_geometry.hpp"

namespace demcal::experiments {

struct ScrewSettings {
  ScrewConveyorGeometry geometry;
  std::string tube_material, screw_material;
  double speed_rpm = 0;
  double duration = 0, steady_after = 0, flow_bin = 0;  // s
  double outlet_margin = 0;                             // m
  double fill_ratio = 0, bulk_solid_fraction = 0;
  double prefill_time = 0;  // s; top-ups fill the whole tube until then (0 = start empty)
  // Rate limit and placement; the region (x range, tube radius) and the target mass are set by the
  // rig from the geometry and the stem density.
  ScrewFeedSettings feed;
  double piece_length = 0;                      // m, 0 = the [particle] mixture
  double check_interval = 0, vtk_interval = 0;  // s
};

// Reads every rig.* key of the screw rig; throws ConfigError naming the key and what was expected.
ScrewSettings read_screw_settings(const Config& cfg);

}  // namespace demcal::experiments
