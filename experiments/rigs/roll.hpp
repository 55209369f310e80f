#pragma once
// The rolling-incline rig (paper section 3.3, eq. 14): a piece released at rest on a steel incline of
// angle beta, with its axis across the slope, rolls the distance S down to the foot and onto a level
// steel plate; the observable is the distance L it rolls on the plate, from the foot, until it stops.
//
// Under constant-torque rolling resistance the energy balance m g S sin(beta) = m g (S cos(beta) + L) mu_r
// bounds L <= L_max = S sin(beta) / mu_r - S cos(beta); the kink at the foot costs some of the speed (and
// may throw the piece into a short hop, during which nothing resists its rolling), so a round piece rolls
// a little less than L_max.
//
// The incline is a rectangle whose lower edge is the foot line (x = 0, z = 0); it rises towards -x. The
// plate is the plane z = 0 (it reaches under the incline, where no piece can touch it). The piece starts
// with its lowest point on the incline S up the slope from the foot; L is the x coordinate of its centre
// of mass when it has stopped (over the plate the centre stands straight above the contact).
//
// Config (`[rig]`, lengths in m, times in s of simulated time):
//   name = "roll"
//   incline_deg        angle of the incline (20)
//   incline_distance   S, distance rolled down the incline to the foot (0.030)
//   shape, length      the piece (see rig_util.hpp); length defaults to the middle class, 0.015
//   random_roll        turn the piece about its own axis by an angle drawn from the seed (true)
//   incline_material, plate_material   ("steel", "steel")
//   plate_width        width of the incline across the slope (0.1)
//   rest_speed, rest_time   the piece has stopped once its points stay slower than rest_speed for
//                      rest_time (1e-3 m/s, 0.02 s)
//   start_time         a piece that has not started to move within this time stays on the incline (0.2)
//   max_time           cap on the simulated time (5)
//   check_interval     simulated time between checks (2e-4)
//   vtk_interval       time between VTK snapshots when the run context asks for them (0.01)
//
// Observables: rolling_distance_mm (0 when the piece stopped on the incline). Info: speed of the centre
// of mass as it passes over the foot line, whether the kink at the foot threw the piece into a hop (lost
// all contact near the foot), how long and how high (rise of the centre of mass), all losses of
// contact elsewhere (bumps of a shell skin), and the energy-balance bound L_max.
#include "experiments/config.hpp"
#include "experiments/rig.hpp"

namespace demcal::experiments {

RigResult run_roll(const Config& cfg, const RunContext& ctx);

// Registers run_roll as rig "roll"; safe to call more than once.
void register_roll_rig();

}  // namespace demcal::experiments
