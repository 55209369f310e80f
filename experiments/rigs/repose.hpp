#pragma once
// The lifted-cylinder repose rig (paper sections 2.2 and 4.1): a bottomless steel cylinder standing on a
// steel plate is filled with the 10/15/20 mm stem mixture from a particle factory, the pieces settle, the
// cylinder is lifted at constant speed, the outflow forms a heap on the plate, and once the heap is at
// rest its repose angle is measured on the +X, -X, +Y and -Y silhouettes (experiments/rigs/heap_angle.hpp).
//
// Config (`[rig]`, lengths in m, speeds in m/s, times in s of simulated time):
//   name = "repose"
//   cylinder_diameter, cylinder_height    the bottomless cylinder (inside diameter)
//   cylinder_material, plate_material     materials of the cylinder and the plate ("steel")
//   pieces | fill_mass                    fill by number of pieces or by mass in kg (not both)
//   fill_column_height                    height of the column each batch is poured from, above the
//                                         material already in the cylinder
//   fill_attempts, fill_clearance         random tries per piece; smallest gap between placed pieces
//   max_batches                           batches allowed to place all pieces
//   settle_rms_speed, settle_max_time     a batch has settled when the RMS speed (from the kinetic
//                                         energy) drops below this
//   lift_speed, lift_clearance            lift until the cylinder's lower rim is this far above the
//                                         highest sphere; lift_max_time caps the lift
//   rest_rms_speed, rest_max_time         the heap is at rest below this RMS speed (two checks in a row)
//   check_interval                        simulated time between checks of speed, lift and escapes
//   plate_diameter                        pieces whose centre leaves the plate are removed
//   band_low, band_high, contour_samples  heap-angle fit band (fractions of the heap height), samples
//   silhouette_views                      views of the heap (2: XZ and YZ as the study; more views spread
//                                         evenly over half a turn average more sides)
//   vtk_interval                          time between VTK snapshots when the run context asks for them
//
// Observables: repose_angle_deg (mean of the four sides), repose_angle_px_deg, repose_angle_mx_deg,
// repose_angle_py_deg, repose_angle_my_deg, heap_height_mm, pieces (on the plate at the end); series
// rms_speed_m_s (RMS speed of the pieces at every check).
#include "experiments/config.hpp"
#include "experiments/rig.hpp"

namespace demcal::experiments {

RigResult run_repose(const Config& cfg, const RunContext& ctx);

// Registers run_repose as rig "repose"; safe to call more than once.
void register_repose_rig();

}  // namespace demcal::experiments
