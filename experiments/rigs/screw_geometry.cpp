#include "experiments/rigs/screw_geometry.hpp"

#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

#include "dem/geometry/cylinder.hpp"

namespace demcal::experiments {
namespace {

using dem::kPi;
using dem::Quat;
using dem::Vec3;

// Local z (the builder's auger axis) onto world x.
Quat axis_to_world() { return Quat::FromTwoVectors(Vec3::UnitZ(), Vec3::UnitX()); }

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("screw conveyor geometry: " + what);
}

}  // namespace

double ScrewConveyorGeometry::free_volume(double x0, double x1) const {
  const double length = std::max(0.0, std::min(x1, tube_length) - std::max(x0, 0.0));
  const double tube = 0.25 * kPi * tube_diameter * tube_diameter;
  const double shaft = 0.25 * kPi * auger.shaft_diameter * auger.shaft_diameter;
  const double blade_area =
      0.25 * kPi *
      (auger.blade_outer_diameter * auger.blade_outer_diameter - auger.shaft_diameter * auger.shaft_diameter);
  return length * (tube - shaft - blade_area * auger.blade_thickness / auger.pitch);
}

double ScrewConveyorGeometry::swept_volume_per_turn() const {
  return 0.25 * kPi * (tube_diameter * tube_diameter - auger.shaft_diameter * auger.shaft_diameter) *
         auger.pitch;
}

void check_geometry(const ScrewConveyorGeometry& g) {
  require(g.tube_diameter > g.auger.blade_outer_diameter,
          "tube_diameter must exceed blade_outer_diameter (the blade turns inside the tube)");
  require(g.tube_length > 0, "tube_length must be positive");
  require(g.inlet_length > 0 && g.inlet_length < g.tube_length,
          "inlet_length must be positive and shorter than tube_length");
}

ScrewWalls add_screw_walls(dem::System& system, const ScrewConveyorGeometry& g, int tube_material,
                           int auger_material) {
  check_geometry(g);
  ScrewWalls w;
  w.tube = system.add_wall(dem::Wall("tube",
                                     std::make_shared<dem::CylinderGeometry>(
                                         Vec3::Zero(), Vec3::UnitX(), g.tube_radius(), 0.0, g.tube_length),
                                     tube_material));
  // A disc rather than an infinite plane: only pieces near the end then test it (the engine selects
  // candidate walls by their bounding boxes), which matters when every member tests every wall.
  auto disc = std::make_shared<dem::TriangleMesh>(dem::disc_mesh(g.tube_radius(), 0.0, 64, true));
  dem::Wall end_plate("end_plate", disc, tube_material);
  end_plate.set_pose(Vec3::Zero(), axis_to_world());
  w.end_plate = system.add_wall(std::move(end_plate));
  // Centred on its own midpoint: the engine bounds how far a turning wall moves by its extent about
  // the pivot, so a centred mesh triggers half as many neighbour rebuilds.
  const double half = 0.5 * g.tube_length;
  dem::ScrewSpec spec = g.auger;
  spec.length = g.tube_length;
  auto mesh = std::make_shared<dem::TriangleMesh>(
      dem::screw_auger_mesh(spec).transformed(dem::Mat3::Identity(), Vec3(0, 0, -half)));
  dem::Wall auger("auger", mesh, auger_material);
  auger.set_pose(Vec3(half, 0, 0), axis_to_world() * Quat(Eigen::AngleAxisd(g.phase, Vec3::UnitZ())));
  w.auger = system.add_wall(std::move(auger));
  return w;
}

Vec3 conveying_angular_velocity(const ScrewConveyorGeometry& g, double rpm) {
  // A right-handed blade (phi grows counter-clockwise about +z with z) seen at a fixed angle moves
  // towards +z when the auger turns clockwise about +z, and a left-handed one when it turns
  // counter-clockwise.
  const double hand = g.auger.right_handed ? 1.0 : -1.0;
  return axis_to_world() * Vec3(0, 0, -hand * 2.0 * kPi * rpm / 60.0);
}

void set_screw_speed(dem::System& system, const ScrewWalls& walls, const ScrewConveyorGeometry& g,
                     double rpm) {
  dem::Wall& auger = system.wall(walls.auger);
  dem::WallMotion motion;
  motion.angular_velocity = conveying_angular_velocity(g, rpm);
  // The pivot is the wall's own origin, which lies on the axis.
  auger.set_motion(motion, auger.position());
}

}  // namespace demcal::experiments
