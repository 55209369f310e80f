#include "experiments/rigs/drop.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>
#include <random>
#include <string>
#include <vector>

#include "dem/geometry/plane.hpp"
#include "dem/system.hpp"
#include "experiments/rigs/rig_util.hpp"
#include "experiments/scene.hpp"

namespace demcal::experiments {
namespace {

using dem::Quat;
using dem::Vec3;
using namespace single_piece;

constexpr double kDegree = dem::kPi / 180.0;

struct DropSettings {
  double drop_height = 0;
  double tilt_deg = 0, tilt_spread_deg = 0;
  bool random_roll = true;
  std::string plate_material;
  double start_gap = 0;
  double max_time = 0;
  double rest_speed = 0, rest_time = 0;
  double vtk_interval = 0;
};

DropSettings read_settings(const Config& cfg) {
  DropSettings s;
  s.drop_height = cfg.get_double("rig.drop_height", 0.200, Range{1e-4, 10.0, "a drop height in m"});
  s.tilt_deg = cfg.get_double("rig.tilt_deg", 0.0, Range{0.0, 90.0, "an angle in degrees in [0, 90]"});
  s.tilt_spread_deg =
      cfg.get_double("rig.tilt_spread_deg", 0.0, Range{0.0, 90.0, "an angle in degrees in [0, 90]"});
  s.random_roll = cfg.get_bool("rig.random_roll", true);
  s.plate_material = cfg.get_string("rig.plate_material", "steel");
  s.start_gap = cfg.get_double("rig.start_gap", 1e-4, Range{0.0, 1.0, "a gap in m >= 0"});
  s.max_time = cfg.get_double("rig.max_time", 1.0, Range{1e-4, 100.0, "a simulated time in s"});
  s.rest_speed = cfg.get_double("rig.rest_speed", 1e-3, Range{1e-9, 10.0, "a speed in m/s > 0"});
  s.rest_time = cfg.get_double("rig.rest_time", 0.01, Range{0.0, 10.0, "a simulated time in s >= 0"});
  s.vtk_interval = cfg.get_double("rig.vtk_interval", 0.002, Range{1e-6, 100.0, "a time in s"});
  if (s.start_gap >= s.drop_height)
    throw ConfigError(cfg.origin() + ": rig.start_gap (" + std::to_string(s.start_gap) +
                      " m) must be below rig.drop_height (" + std::to_string(s.drop_height) + " m)");
  return s;
}

// Axis direction: tilted from the horizontal by `tilt` towards +z, its horizontal part at `azimuth`.
Vec3 tilted_axis(double tilt, double azimuth) {
  return Vec3(std::cos(tilt) * std::cos(azimuth), std::cos(tilt) * std::sin(azimuth), std::sin(tilt));
}

}  // namespace

RigResult run_drop(const Config& cfg, const RunContext& ctx) {
  const Stopwatch clock;
  const Scene scene = read_scene(cfg, std::max(1, ctx.threads));
  const DropSettings s = read_settings(cfg);
  const SinglePiece piece = read_single_piece(cfg, scene, 0.015);
  const int plate_material = material_index(scene, cfg, "rig.plate_material", s.plate_material);
  finish_reading(cfg);
  contact_pair(scene, cfg, piece.material, plate_material);  // fails early, naming the missing table

  // Draws in a fixed order, so a seed gives the same pose whatever the settings use.
  std::mt19937_64 rng(ctx.seed);
  const double tilt_draw = unit_draw(rng), azimuth_draw = unit_draw(rng), roll_draw = unit_draw(rng);
  const double tilt = std::clamp(s.tilt_deg + s.tilt_spread_deg * (2 * tilt_draw - 1), -90.0, 90.0) * kDegree;
  const double azimuth = 2 * dem::kPi * azimuth_draw;
  const double roll = s.random_roll ? 2 * dem::kPi * roll_draw : 0.0;
  const Quat q = orientation_with_axis(tilted_axis(tilt, azimuth), roll);

  dem::SystemSettings settings = scene.settings;
  const double g = -settings.gravity.z();
  if (!(g > 0)) throw ConfigError(cfg.origin() + ": the drop rig needs gravity along -z");
  settings.domain_lo = Vec3(-1, -1, -0.1);
  settings.domain_hi = Vec3(1, 1, s.drop_height + 1.0);
  dem::System sys(scene.materials, settings);
  sys.add_wall(dem::Wall("plate", std::make_shared<dem::PlaneGeometry>(Vec3::Zero(), Vec3::UnitZ(), 0.1),
                         plate_material));
  const int tmpl = sys.add_template(piece.clump);
  const Vec3 start = place_on_plane(piece.clump, q, Vec3::Zero(), Vec3::UnitZ(), s.start_gap);
  const double fall_speed = std::sqrt(2 * g * (s.drop_height - s.start_gap));
  const int body = sys.add_body(tmpl, piece.material, start, q, Vec3(0, 0, -fall_speed));
  // Without rotation in free fall the centre of mass is exactly start_gap lower when the piece touches.
  const double z_touch = start.z() - s.start_gap;
  const double reach = piece.clump.bounding_radius;

  SnapshotWriter snapshots(ctx.vtk_dir, "drop", s.vtk_interval);
  RestDetector rest(s.rest_speed, s.rest_time);
  std::vector<std::string> warnings;
  ProgressReporter progress(ctx);
  // Snapshots should show the whole flight, so they turn the closed-form apex off.
  const bool shortcut = !snapshots.enabled();
  bool touched = false, rising = false, finished = false, was_in_contact = false, ballistic = false;
  int impacts = 0;
  double max_rise = -std::numeric_limits<double>::infinity(), t_touch = -1, t_apex = -1, t_release = -1;
  const double t_end = sys.time() + s.max_time;
  const auto progress_every = std::max<std::int64_t>(1, std::llround(0.01 * s.max_time / sys.dt()));
  while (!finished && sys.time() < t_end) {
    snapshots.maybe_write(sys);
    sys.step();
    const bool in_contact = sys.wall_contact_count(body) > 0;
    if (in_contact && !was_in_contact) ++impacts;
    if (!in_contact && was_in_contact && t_release < 0) t_release = sys.time();
    was_in_contact = in_contact;
    if (!touched && in_contact) {
      touched = true;
      t_touch = sys.time();
    }
    if (!touched) continue;
    const double rise = sys.position(body).z() - z_touch;
    if (rise > max_rise) {
      max_rise = rise;
      t_apex = sys.time();
    }
    const double vz = sys.velocity(body).z();
    if (!in_contact && vz > 0) rising = true;
    // Rising with the centre of mass higher than the piece's reach: no point can touch the plate
    // before the apex, and free flight is a parabola, so the apex follows in closed form.
    if (shortcut && !in_contact && vz > 0 && sys.position(body).z() > reach) {
      const double apex = rise + vz * vz / (2 * g);
      if (apex > max_rise) {
        max_rise = apex;
        t_apex = sys.time() + vz / g;
      }
      ballistic = true;
      finished = true;
    }
    // Past the apex of a free flight: the rebound is over (later bounces only lose energy).
    if (!in_contact && rising && vz <= 0) finished = true;
    if (in_contact && rest.update(sys.time(), peak_point_speed(sys, body, reach))) finished = true;
    if (sys.steps_done() % progress_every == 0) progress(1 - (t_end - sys.time()) / s.max_time);
  }
  snapshots.maybe_write(sys, true);
  if (!touched)
    warnings.push_back("the piece never reached the plate within rig.max_time");
  else if (!finished)
    warnings.push_back("the rebound did not end within rig.max_time");
  if (touched && !rising) warnings.push_back("the piece did not leave the plate again (no rebound)");

  RigResult r;
  const double rebound = touched ? std::max(0.0, max_rise) : std::numeric_limits<double>::quiet_NaN();
  r.observables["rebound_height_mm"] = rebound * 1e3;
  r.info["restitution_from_rebound"] =
      touched ? nlohmann::json(std::sqrt(rebound / s.drop_height)) : nlohmann::json(nullptr);
  r.info["impacts"] = impacts;
  r.info["first_contact_time_s"] = t_touch;
  // Steps per impact tell whether the time step resolves the restitution (velocity Verlet is first
  // order in the damping).
  r.info["first_impact_steps"] = t_release > 0
                                     ? nlohmann::json(std::llround((t_release - t_touch) / sys.dt()))
                                     : nlohmann::json(nullptr);
  r.info["apex_time_s"] = t_apex;
  r.info["apex_in_closed_form"] = ballistic;
  r.info["tilt_deg"] = tilt / kDegree;
  r.info["roll_deg"] = roll / kDegree;
  record_run_info(r, sys, piece, clock, warnings);
  progress.done();
  return r;
}

void register_drop_rig() {
  static std::once_flag once;
  std::call_once(once, [] { register_rig("drop", run_drop); });
}

}  // namespace demcal::experiments
