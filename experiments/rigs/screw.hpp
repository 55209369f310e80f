#pragma once
// The screw-conveyor rig (paper section 4.2, Figure 14): a horizontal screw conveyor (blade outer
// diameter 80 mm, shaft 32 mm, pitch 80 mm, blade 3.5 mm thick) turning inside a steel tube along
// world x. The inlet section (the first pitch next to the closed end plate at x = 0) is kept filled by
// a feeder that drops pieces of the 10/15/20 mm mixture into its upper part; the auger carries them to
// the open outlet end at x = tube_length, where discharged pieces are weighed (their mass recorded
// with the time they left) and removed. Observables: the steady mass flow `mass_flow_kg_s` (the mean
// over (steady_after_s, duration_s]) and the series "mass_flow_kg_s" (bin centre s, kg/s per bin).
//
// Config (`[rig]`, lengths in m, times in s of simulated time):
//   name = "screw"
//   blade_outer_diameter, shaft_diameter, pitch, blade_thickness   the auger (study: 0.080, 0.032,
//                                       0.080, 0.0035)
//   right_handed, phase_deg             blade hand; initial turn of the auger
//   segments_per_turn, radial_segments  auger mesh resolution
//   tube_diameter                       inside diameter of the tube (> blade_outer_diameter)
//   tube_length                         the study's tube is 1.0 m; 0.24 (3 pitches) for calibration
//   inlet_length                        length of the feed section from the end plate (default: pitch)
//   tube_material, screw_material       materials under [materials] ("steel")
//   speed_rpm                           auger speed, turned so that it conveys towards the outlet
//   steady_after_s                      start of the steady window
//   window_turns | duration_s           steady window as a number of auger turns (the outlet flow
//                                       pulses once per turn), or the whole run length in s
//   flow_bin_s                          bin width of the mass-flow series
//   outlet_margin                       a piece is discharged once its centre is this far past the
//                                       tube end (or once it has fallen below the tube there)
//   fill_ratio, bulk_solid_fraction     the feed keeps fill_ratio * bulk_solid_fraction * (free volume
//                                       of the inlet section) of solid stem in the inlet section
//   prefill_s                           until then top-ups fill the whole tube to the inlet's fill
//                                       (0 = start empty), which skips most of the start-up
//   feed_rate_kg_s                      optional cap on the mean feed rate (0 = none: flood feeding)
//   feed_interval_s, max_pieces_per_feed, feed_attempts, feed_clearance, feed_min_height
//                                       rate limit and placement of the top-ups
//   piece_length                        > 0: every piece has this length (a single length class)
//                                       instead of the [particle] mixture
//   check_interval_s                    simulated time between outlet checks and feed top-ups
//   vtk_interval_s                      snapshot interval when RunContext::vtk_dir is set
#include "experiments/config.hpp"
#include "experiments/rig.hpp"

namespace demcal::experiments {

RigResult run_screw(const Config& cfg, const RunContext& ctx);

// Registers run_screw as rig "screw" (once; later calls do nothing).
void register_screw_rig();

}  // namespace demcal::experiments
