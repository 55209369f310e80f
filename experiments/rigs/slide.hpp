#pragma once
// The tilting-plate rig (paper section 3.2, eq. 12): a piece lies on a level steel plate with its axis
// along the slope-to-be, so that it can slide but not roll; the plate then tilts at a slow constant rate
// about a horizontal axis through the piece, and the observable is the plate angle at which the piece
// starts to slide, mu_s = tan(alpha) for a block.
//
// Sliding is slip at the contacts: the down-slope speed of the piece's material relative to the plate at
// the points where its members touch the plate, averaged over them and integrated over time, exceeds
// slide_threshold. A piece that tips end over end turns about its lower end (or rolls over a rounded
// end) without slipping there: once its axis has turned more than tip_angle_deg out of the plate, the run
// reports tipped = 1 and no sliding angle. A solid cylinder of length L and diameter d tips at
// tan(alpha) = L / d; a shell model pivots on its end ring, whose skin spheres reach L/2 - r_skin along
// the axis, so tan(alpha) = (L - 2 r_skin) / d; a rounded chain tips at tan(alpha) = (L - d) / d (all
// delayed a little by rolling resistance at the pivot).
//
// Saving time: a rigid piece whose contacts all lie on the plate cannot slide before tan(alpha) = mu_s,
// so the plate first tilts fast (approach_rate_deg_s) up to atan(mu_s) - approach_margin_deg, with mu_s
// the piece-plate static friction of the contact table, and only then at tilt_rate_deg_s. The piece
// sits on the tilt axis, so the change of rate hardly disturbs it. approach_margin_deg = 90 tilts at the
// slow rate from level, as the bench does.
//
// Detection lag: a block on a plate turning at rate w starts sliding at tan(alpha_s) = mu_s and then
// accelerates at g w t / cos(alpha_s), so it needs t = (6 s cos(alpha_s) / (g w))^(1/3) to slide s; with
// the defaults (2 deg/s, 0.5 mm) the reported angle lies about 0.4 deg above alpha_s at 30 deg.
//
// Config (`[rig]`, lengths in m, times in s of simulated time):
//   name = "slide"
//   tilt_rate_deg_s   constant tilting rate of the plate (2.0)
//   max_angle_deg     the run stops here if the piece has neither slid nor tipped (80)
//   approach_rate_deg_s, approach_margin_deg   fast approach (40 deg/s up to atan(mu_s) - 2 deg)
//   slide_threshold   slip down the slope that counts as sliding (5e-4)
//   tip_angle_deg     turn of the axis out of the plate that counts as tipping (10)
//   shape, length     the piece (see rig_util.hpp); length defaults to the middle class, 0.015
//   random_roll       turn the piece about its own axis by an angle drawn from the seed (true)
//   plate_material    material of the plate ("steel"); plate_length, plate_width: its size (0.2, 0.1)
//   settle_speed, settle_time, settle_max_time   before tilting, the piece settles on the level plate
//                     until its points stay slower than settle_speed for settle_time (1e-4 m/s, 0.005 s),
//                     at most settle_max_time (0.2)
//   check_interval    simulated time between checks for sliding and tipping (0.001)
//   vtk_interval      time between VTK snapshots when the run context asks for them (0.1)
//
// Observables: sliding_angle_deg (NaN when the piece tipped or did not slide up to max_angle_deg),
// tipped (0 or 1). Info: the plate angle where the run stopped, the slip, the axis turn.
#include "experiments/config.hpp"
#include "experiments/rig.hpp"

namespace demcal::experiments {

RigResult run_slide(const Config& cfg, const RunContext& ctx);

// Registers run_slide as rig "slide"; safe to call more than once.
void register_slide_rig();

}  // namespace demcal::experiments
