#pragma once
// The free-fall drop rig (paper section 3.1, eq. 10): a piece released at rest with its lowest point
// drop_height above a steel plate falls, hits the plate and rebounds; the observable is the highest rise
// of its centre of mass after the first impact, above its height at first contact, so that for a
// frictionless normal impact rebound_height = e^2 * drop_height.
//
// Free fall without drag is exact, so the run starts start_gap above the plate with the speed
// sqrt(2 g (drop_height - start_gap)) instead of simulating the whole fall. For the same reason, once the
// rising piece's centre of mass stands higher than the piece's bounding radius (so that no point can
// reach the plate before the apex) the apex follows in closed form, z + v_z^2 / (2 g); without that (or
// when writing VTK snapshots) the run ends as soon as the piece falls again after the rebound apex, or
// rests on the plate when it did not rebound.
//
// Config (`[rig]`, lengths in m, times in s of simulated time):
//   name = "drop"
//   drop_height       height of the piece's lowest point above the plate at release (0.200)
//   shape, length     the piece (see rig_util.hpp); length defaults to the middle class, 0.015
//   tilt_deg          tilt of the piece's axis from the horizontal (0)
//   tilt_spread_deg   the tilt is drawn uniformly from tilt_deg +- tilt_spread_deg with the seed (0)
//   random_roll       turn the piece about its own axis by an angle drawn from the seed (true): a bench
//                     piece lands on whichever side it happens to, which matters for shell skins
//   plate_material    material of the plate ("steel")
//   start_gap         gap between the lowest point and the plate at the start of the run (1e-4)
//   max_time          cap on the simulated time after the start (1.0)
//   rest_speed, rest_time   a piece whose points stay slower than rest_speed for rest_time while on the
//                     plate has stopped without a rebound (1e-3 m/s, 0.01 s)
//   vtk_interval      time between VTK snapshots when the run context asks for them (0.002)
//
// Observables: rebound_height_mm. Info: restitution_from_rebound = sqrt(h'/h), impacts (contact spells
// before the apex), apex time, plus the common run information.
#include "experiments/config.hpp"
#include "experiments/rig.hpp"

namespace demcal::experiments {

RigResult run_drop(const Config& cfg, const RunContext& ctx);

// Registers run_drop as rig "drop"; safe to call more than once.
void register_drop_rig();

}  // namespace demcal::experiments
