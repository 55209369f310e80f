#include "experiments/rigs/roll.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>
#include <random>
#include <string>
#include <vector>

#include "dem/geometry/plane.hpp"
#include "dem/geometry/rectangle.hpp"
#include "dem/system.hpp"
#include "experiments/rigs/rig_util.hpp"
#include "experiments/scene.hpp"

namespace demcal::experiments {
namespace {

using dem::Quat;
using dem::Vec3;
using namespace single_piece;

constexpr double kDegree = dem::kPi / 180.0;

struct RollSettings {
  double incline_deg = 0, incline_distance = 0;
  bool random_roll = true;
  std::string incline_material, plate_material;
  double plate_width = 0;
  double rest_speed = 0, rest_time = 0, start_time = 0, max_time = 0;
  double check_interval = 0, vtk_interval = 0;
};

RollSettings read_settings(const Config& cfg) {
  const Range duration{1e-4, 100.0, "a simulated time in s"};
  RollSettings s;
  s.incline_deg =
      cfg.get_double("rig.incline_deg", 20.0, Range{0.5, 80.0, "an angle in degrees in [0.5, 80]"});
  s.incline_distance =
      cfg.get_double("rig.incline_distance", 0.030, Range{1e-4, 10.0, "a distance along the incline in m"});
  s.random_roll = cfg.get_bool("rig.random_roll", true);
  s.incline_material = cfg.get_string("rig.incline_material", "steel");
  s.plate_material = cfg.get_string("rig.plate_material", "steel");
  s.plate_width = cfg.get_double("rig.plate_width", 0.1, Range{1e-3, 10.0, "a length in m"});
  s.rest_speed = cfg.get_double("rig.rest_speed", 1e-3, Range{1e-9, 10.0, "a speed in m/s > 0"});
  s.rest_time = cfg.get_double("rig.rest_time", 0.02, Range{0.0, 10.0, "a simulated time in s >= 0"});
  s.start_time = cfg.get_double("rig.start_time", 0.2, duration);
  s.max_time = cfg.get_double("rig.max_time", 5.0, duration);
  s.check_interval = cfg.get_double("rig.check_interval", 2e-4, Range{1e-7, 1.0, "a time in s"});
  s.vtk_interval = cfg.get_double("rig.vtk_interval", 0.01, Range{1e-6, 100.0, "a time in s"});
  return s;
}

// L_max of the energy balance: potential energy released on the incline, less the rolling resistance
// over S on it, spent on the plate's rolling resistance. Infinite without resistance on the plate.
double energy_bound(double distance, double beta, double mu_incline, double mu_plate) {
  const double available = distance * (std::sin(beta) - mu_incline * std::cos(beta));
  if (mu_plate <= 0) return std::numeric_limits<double>::infinity();
  return std::max(0.0, available / mu_plate);
}

}  // namespace

RigResult run_roll(const Config& cfg, const RunContext& ctx) {
  const Stopwatch clock;
  const Scene scene = read_scene(cfg, std::max(1, ctx.threads));
  const RollSettings s = read_settings(cfg);
  const SinglePiece piece = read_single_piece(cfg, scene, 0.015);
  const int incline_material = material_index(scene, cfg, "rig.incline_material", s.incline_material);
  const int plate_material = material_index(scene, cfg, "rig.plate_material", s.plate_material);
  finish_reading(cfg);

  std::mt19937_64 rng(ctx.seed);
  const double roll = s.random_roll ? 2 * dem::kPi * unit_draw(rng) : 0.0;
  const Quat q = orientation_with_axis(Vec3::UnitY(), roll);

  const double beta = s.incline_deg * kDegree;
  const double bound = energy_bound(
      s.incline_distance, beta, contact_pair(scene, cfg, piece.material, incline_material).rolling_friction,
      contact_pair(scene, cfg, piece.material, plate_material).rolling_friction);
  const Vec3 downhill(std::cos(beta), 0, -std::sin(beta));
  const Vec3 incline_normal(std::sin(beta), 0, std::cos(beta));
  // Long enough to hold the piece above its start with room to spare.
  const double incline_length = s.incline_distance + 2 * piece.clump.bounding_radius + 0.01;

  dem::SystemSettings settings = scene.settings;
  const double top = incline_length * std::sin(beta) + 1.0;
  settings.domain_lo = Vec3(-incline_length - 1.0, -1.0, -0.5);
  settings.domain_hi = Vec3(100.0, 1.0, top);
  dem::System sys(scene.materials, settings);
  sys.add_wall(
      dem::Wall("incline",
                std::make_shared<dem::RectangleGeometry>(-downhill * (0.5 * incline_length), incline_normal,
                                                         downhill, 0.5 * incline_length, 0.5 * s.plate_width),
                incline_material));
  sys.add_wall(dem::Wall("plate", std::make_shared<dem::PlaneGeometry>(Vec3::Zero(), Vec3::UnitZ(), 0.3),
                         plate_material));
  const int tmpl = sys.add_template(piece.clump);
  const Vec3 start_point = -downhill * s.incline_distance;
  const int body = sys.add_body(tmpl, piece.material,
                                place_on_plane(piece.clump, q, start_point, incline_normal, 1e-6), q);
  const double reach = piece.clump.bounding_radius;
  const double dt = sys.dt();
  const auto check_steps = std::max<std::int64_t>(1, std::llround(s.check_interval / dt));

  SnapshotWriter snapshots(ctx.vtk_dir, "roll", s.vtk_interval);
  RestDetector rest(s.rest_speed, s.rest_time);
  std::vector<std::string> warnings;
  ProgressReporter progress(ctx);
  bool touched = false, moving = false, at_rest = false, reached_foot = false;
  double foot_speed = 0, foot_time = -1, airborne_time = 0, airborne_distance = 0, max_speed = 0;
  double foot_hop_time = 0, foot_hop_height = 0, takeoff_z = 0;
  int hops = 0;
  bool airborne = false, hop_at_foot = false;
  // A hop that starts with the centre of mass this close to the foot line is thrown by the kink.
  const double foot_zone = 2 * reach;
  while (!at_rest && sys.time() < s.max_time) {
    snapshots.maybe_write(sys);
    const double x_before = sys.position(body).x();
    sys.step();
    const double x = sys.position(body).x();
    const bool in_contact = sys.wall_contact_count(body) > 0;
    if (!touched) {
      touched = in_contact;
    } else if (!in_contact) {
      // Lost all contact after first touching: a hop (over the foot, or a bump of a coarse skin).
      if (!airborne) {
        ++hops;
        hop_at_foot = std::abs(x) < foot_zone;
        takeoff_z = sys.position(body).z();
      }
      airborne_time += dt;
      airborne_distance += x - x_before;
      if (hop_at_foot) {
        foot_hop_time += dt;
        foot_hop_height = std::max(foot_hop_height, sys.position(body).z() - takeoff_z);
      }
    }
    airborne = touched && !in_contact;
    if (!reached_foot && x >= 0) {
      reached_foot = true;
      foot_speed = sys.velocity(body).norm();
      foot_time = sys.time();
    }
    if (sys.steps_done() % check_steps != 0) continue;
    const double speed = peak_point_speed(sys, body, reach);
    max_speed = std::max(max_speed, speed);
    moving = moving || speed > 10 * s.rest_speed;
    if (moving)
      at_rest = rest.update(sys.time(), speed);
    else if (sys.time() > s.start_time)
      at_rest = true;  // never started to roll
    progress(sys.time() / s.max_time);
  }
  snapshots.maybe_write(sys, true);
  if (!at_rest) warnings.push_back("the piece was still moving at rig.max_time");
  const bool on_incline = sys.position(body).x() < 0 && !reached_foot;
  if (on_incline) warnings.push_back("the piece stopped on the incline");

  const double distance = on_incline ? 0.0 : std::max(0.0, sys.position(body).x());

  RigResult r;
  r.observables["rolling_distance_mm"] = distance * 1e3;
  r.info["stopped_on_incline"] = on_incline;
  r.info["speed_at_foot_m_s"] = reached_foot ? nlohmann::json(foot_speed) : nlohmann::json(nullptr);
  r.info["time_at_foot_s"] = reached_foot ? nlohmann::json(foot_time) : nlohmann::json(nullptr);
  r.info["hopped_at_foot"] = foot_hop_time > 0;
  r.info["foot_hop_time_s"] = foot_hop_time;
  r.info["foot_hop_height_mm"] = foot_hop_height * 1e3;
  r.info["hops"] = hops;  // all losses of contact, at the foot or anywhere else
  r.info["airborne_time_s"] = airborne_time;
  r.info["airborne_distance_mm"] = airborne_distance * 1e3;
  r.info["energy_bound_mm"] = std::isfinite(bound) ? nlohmann::json(bound * 1e3) : nlohmann::json(nullptr);
  r.info["ratio_to_energy_bound"] =
      std::isfinite(bound) && bound > 0 ? nlohmann::json(distance / bound) : nlohmann::json(nullptr);
  r.info["lateral_drift_mm"] = sys.position(body).y() * 1e3;
  r.info["peak_point_speed_m_s"] = max_speed;
  r.info["roll_deg"] = roll / kDegree;
  record_run_info(r, sys, piece, clock, warnings);
  progress.done();
  return r;
}

void register_roll_rig() {
  static std::once_flag once;
  std::call_once(once, [] { register_rig("roll", run_roll); });
}

}  // namespace demcal::experiments
