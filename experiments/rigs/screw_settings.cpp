#include "experiments/rigs/screw_settings.hpp"

#include <cmath>

namespace demcal::experiments {

ScrewSettings read_screw_settings(const Config& cfg) {
  const Range length{1e-4, 10.0, "a length in m"};
  const Range duration{1e-4, 1e3, "a simulated time in s"};
  ScrewSettings s;
  dem::ScrewSpec& a = s.geometry.auger;
  a.blade_outer_diameter = cfg.get_double("rig.blade_outer_diameter", 0.080, length);
  a.shaft_diameter = cfg.get_double("rig.shaft_diameter", 0.032, length);
  a.pitch = cfg.get_double("rig.pitch", 0.080, length);
  a.blade_thickness = cfg.get_double("rig.blade_thickness", 0.0035, length);
  a.right_handed = cfg.get_bool("rig.right_handed", true);
  a.segments_per_turn =
      static_cast<int>(cfg.get_int("rig.segments_per_turn", 48, Range{8, 1e4, "a segment count >= 8"}));
  a.radial_segments =
      static_cast<int>(cfg.get_int("rig.radial_segments", 3, Range{1, 1e3, "a segment count >= 1"}));
  s.geometry.phase =
      cfg.get_double("rig.phase_deg", 0.0, Range{-360, 360, "an angle in degrees"}) * dem::kPi / 180;
  s.geometry.tube_diameter = cfg.get_double("rig.tube_diameter", 0.086, length);
  s.geometry.tube_length = cfg.get_double("rig.tube_length", 0.240, length);
  s.geometry.inlet_length = cfg.get_double("rig.inlet_length", a.pitch, length);
  s.tube_material = cfg.get_string("rig.tube_material", "steel");
  s.screw_material = cfg.get_string("rig.screw_material", "steel");
  s.speed_rpm = cfg.get_double("rig.speed_rpm", 60.0, Range{-1e4, 1e4, "a speed in rpm"});
  s.steady_after = cfg.get_double("rig.steady_after_s", 1.0, Range{0.0, 1e3, "a time in s >= 0"});
  // The outlet flow pulses once per turn (the blade's end sweeps the last compartment out), so the
  // steady window is a whole number of turns unless the run length is given outright.
  const auto fail = [&cfg](const std::string& what) { throw ConfigError(cfg.origin() + ": " + what); };
  if (cfg.has("rig.duration_s") && cfg.has("rig.window_turns"))
    fail("rig.duration_s and rig.window_turns: give one of them, not both");
  if (cfg.has("rig.duration_s")) {
    s.duration = cfg.get_double("rig.duration_s", duration);
  } else {
    const double turns = cfg.get_double("rig.window_turns", 1.0, Range{1e-3, 1e4, "a number of turns > 0"});
    if (s.speed_rpm == 0)
      fail("rig.speed_rpm = 0: give the run length as rig.duration_s (there are no turns)");
    s.duration = s.steady_after + turns * 60.0 / std::abs(s.speed_rpm);
  }
  s.flow_bin = cfg.get_double("rig.flow_bin_s", 0.25, duration);
  s.outlet_margin = cfg.get_double("rig.outlet_margin", 0.01, Range{0.0, 1.0, "a distance in m >= 0"});
  s.fill_ratio = cfg.get_double("rig.fill_ratio", 0.3, Range{0.0, 1.0, "a fill ratio in [0, 1]"});
  s.bulk_solid_fraction =
      cfg.get_double("rig.bulk_solid_fraction", 0.5, Range{0.05, 0.9, "a solid fraction in [0.05, 0.9]"});
  s.prefill_time = cfg.get_double("rig.prefill_s", 0.3, Range{0.0, 1e3, "a time in s >= 0 (0 = no prefill)"});
  s.feed.rate_cap = cfg.get_double("rig.feed_rate_kg_s", 0.0, Range{0.0, 1e3, "a mass rate in kg/s >= 0"});
  s.feed.interval = cfg.get_double("rig.feed_interval_s", 0.05, duration);
  s.feed.max_pieces_per_feed =
      static_cast<int>(cfg.get_int("rig.max_pieces_per_feed", 20, Range{1, 1e6, "a count >= 1"}));
  s.feed.attempts = static_cast<int>(cfg.get_int("rig.feed_attempts", 200, Range{1, 1e6, "a count >= 1"}));
  s.feed.clearance = cfg.get_double("rig.feed_clearance", 0.0005, Range{0.0, 0.1, "a gap in m >= 0"});
  s.feed.z_min = cfg.get_double("rig.feed_min_height", 0.0, Range{-1.0, 1.0, "a height above the axis in m"});
  s.piece_length = cfg.get_double("rig.piece_length", 0.0, Range{0.0, 1.0, "a length in m (0 = mixture)"});
  s.check_interval = cfg.get_double("rig.check_interval_s", 0.002, Range{1e-6, 10.0, "a time in s"});
  s.vtk_interval = cfg.get_double("rig.vtk_interval_s", 0.05, Range{1e-5, 100.0, "a time in s"});

  if (!(s.steady_after < s.duration)) fail("rig.steady_after_s must be below rig.duration_s");
  if (s.prefill_time > s.steady_after)
    fail("rig.prefill_s must not exceed rig.steady_after_s (the steady window would see pieces appear)");
  if (!(s.geometry.tube_diameter > a.blade_outer_diameter))
    fail("rig.tube_diameter must exceed rig.blade_outer_diameter (the blade turns inside the tube)");
  if (!(a.blade_outer_diameter > a.shaft_diameter))
    fail("rig.blade_outer_diameter must exceed rig.shaft_diameter");
  if (!(a.blade_thickness < a.pitch)) fail("rig.blade_thickness must be below rig.pitch");
  if (!(s.geometry.inlet_length < s.geometry.tube_length))
    fail("rig.inlet_length must be shorter than rig.tube_length");
  if (!(s.feed.z_min < 0.5 * s.geometry.tube_diameter))
    fail("rig.feed_min_height must lie below the top of the tube (rig.tube_diameter / 2)");
  return s;
}

}  // namespace demcal::experiments
