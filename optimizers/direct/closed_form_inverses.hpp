#pragma once
// Closed-form inverses of the single-piece bench tests: the contact parameter an idealised piece would
// need to show the measured value. They ignore what the simulated rigs model on top (the piece's
// shape, the kink at the foot of the incline, sliding lag), so they are starting points for a direct
// minimisation, not calibrated values; their use is to put the stem-steel parameters close to their
// answer before any rig has run, so the optimizer's few points go to the parameters no formula gives.
namespace demcal::optimizers {

// Drop test (the study's eq. 10): a piece released at rest from height h rebounds to h' = e^2 h, so
// e = sqrt(h'/h). Clamped to [0, 1].
double restitution_from_rebound(double rebound_height, double drop_height);

// Tilting plate (eq. 12): a rigid block starts to slide when tan(alpha) = mu_s.
double static_friction_from_sliding_angle(double sliding_angle_deg);

// Rolling incline (eq. 14 and the design notes' energy balance): a piece released at rest rolls S down
// an incline of angle beta and L on the level plate against a constant rolling-resistance torque
// mu_r Fn R, i.e. a dissipation of mu_r Fn per unit distance. All potential energy m g S sin(beta) is
// dissipated, m g S sin(beta) = mu_r m g (S cos(beta) + L), so mu_r = S sin(beta) / (S cos(beta) + L).
// The piece's moment of inertia drops out: the kinetic energy it stores on the slope, translational
// and rotational alike, is all dissipated on the plate. The rig's own losses (the foot of the incline,
// a chain's ring hand-overs) make the simulated L shorter than this bound, so the formula under-estimates
// mu_r by those losses (about 13 % for the chain pieces).
double rolling_friction_from_rolling_distance(double rolling_distance, double incline_deg,
                                              double incline_distance);

// Repose angle: a Coulomb wedge of cohesionless pieces is stable while tan(theta) <= the friction of
// the bulk, so tan(theta) is the order of the piece-piece static friction (interlocking and rolling
// resistance make the bulk's friction exceed the pieces', so it is an upper estimate).
double static_friction_from_repose_angle(double repose_angle_deg);

}  // namespace demcal::optimizers
