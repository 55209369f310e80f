#pragma once
// The screw conveyor's housing and auger in the world frame: the conveying axis is world x, the inlet
// end is at x = 0 (closed by an end plate) and the open outlet end at x = tube_length; gravity is -z.
// The auger is the mesh builder's screw (its local z axis), placed by a pose that maps local z to
// world x and turned about that axis.
#include "dem/geometry/mesh_builders.hpp"
#include "dem/system.hpp"

namespace demcal::experiments {

struct ScrewConveyorGeometry {
  dem::ScrewSpec auger;          // blade, shaft, pitch, thickness; its length is ignored: the
                                 // auger always runs the whole tube
  double tube_diameter = 0.086;  // inside diameter of the tube, m
  double tube_length = 0.240;    // m, from the end plate to the open outlet end
  double inlet_length = 0.080;   // m, the feed section x in [0, inlet_length]
  double phase = 0.0;            // rad, initial turn of the auger about its axis

  double tube_radius() const { return 0.5 * tube_diameter; }
  // Volume inside the tube between x0 and x1 not taken by the shaft or the blade (the blade's share
  // taken as its axial thickness per pitch), m^3.
  double free_volume(double x0, double x1) const;
  // Volume the blades sweep axially per turn (the tube section minus the shaft, times the pitch), m^3:
  // the volume a plug of material would advance per turn if it did not turn with the screw.
  double swept_volume_per_turn() const;
};

struct ScrewWalls {
  int tube = -1;       // CylinderGeometry held inside
  int end_plate = -1;  // disc at x = 0 facing +x
  int auger = -1;      // shaft and blade mesh
};

// Throws std::invalid_argument naming the inconsistent dimension (blade not clear of the tube, inlet
// longer than the tube, ...).
void check_geometry(const ScrewConveyorGeometry& g);

// Adds tube, end plate and auger (in that order) to the system.
ScrewWalls add_screw_walls(dem::System& system, const ScrewConveyorGeometry& g, int tube_material,
                           int auger_material);

// The auger's angular velocity (world) that conveys towards +x at `rpm` turns per minute (a negative
// rpm conveys back towards the inlet).
dem::Vec3 conveying_angular_velocity(const ScrewConveyorGeometry& g, double rpm);

// Turns the auger at `rpm` about its own axis.
void set_screw_speed(dem::System& system, const ScrewWalls& walls, const ScrewConveyorGeometry& g,
                     double rpm);

}  // namespace demcal::experiments
