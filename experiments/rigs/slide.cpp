#include "experiments/rigs/slide.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>
#include <random>
#include <string>
#include <vector>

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

struct SlideSettings {
  double tilt_rate_deg_s = 0, max_angle_deg = 0;
  double approach_rate_deg_s = 0, approach_margin_deg = 0;
  double slide_threshold = 0, tip_angle_deg = 0;
  bool random_roll = true;
  std::string plate_material;
  double plate_length = 0, plate_width = 0;
  double settle_speed = 0, settle_time = 0, settle_max_time = 0;
  double check_interval = 0, vtk_interval = 0;
};

SlideSettings read_settings(const Config& cfg) {
  const Range angle{0.1, 89.0, "an angle in degrees in [0.1, 89]"};
  SlideSettings s;
  s.tilt_rate_deg_s =
      cfg.get_double("rig.tilt_rate_deg_s", 2.0, Range{1e-3, 1000.0, "a tilting rate in deg/s > 0"});
  s.max_angle_deg = cfg.get_double("rig.max_angle_deg", 80.0, angle);
  s.approach_rate_deg_s =
      cfg.get_double("rig.approach_rate_deg_s", 40.0, Range{1e-3, 1000.0, "a tilting rate in deg/s > 0"});
  s.approach_margin_deg =
      cfg.get_double("rig.approach_margin_deg", 2.0, Range{0.0, 90.0, "an angle in degrees in [0, 90]"});
  s.slide_threshold = cfg.get_double("rig.slide_threshold", 5e-4, Range{1e-7, 0.1, "a distance in m > 0"});
  s.tip_angle_deg = cfg.get_double("rig.tip_angle_deg", 10.0, angle);
  s.random_roll = cfg.get_bool("rig.random_roll", true);
  s.plate_material = cfg.get_string("rig.plate_material", "steel");
  s.plate_length = cfg.get_double("rig.plate_length", 0.2, Range{1e-3, 10.0, "a length in m"});
  s.plate_width = cfg.get_double("rig.plate_width", 0.1, Range{1e-3, 10.0, "a length in m"});
  s.settle_speed = cfg.get_double("rig.settle_speed", 1e-4, Range{1e-9, 1.0, "a speed in m/s > 0"});
  s.settle_time = cfg.get_double("rig.settle_time", 0.005, Range{0.0, 10.0, "a simulated time in s >= 0"});
  s.settle_max_time = cfg.get_double("rig.settle_max_time", 0.2, Range{1e-4, 100.0, "a simulated time in s"});
  s.check_interval = cfg.get_double("rig.check_interval", 0.001, Range{1e-7, 1.0, "a time in s"});
  s.vtk_interval = cfg.get_double("rig.vtk_interval", 0.1, Range{1e-6, 100.0, "a time in s"});
  return s;
}

// Angle of the piece's axis out of the plate, rad.
double pitch_in_plate(const dem::System& sys, int body, const dem::Wall& plate) {
  const Vec3 axis = plate.orientation().conjugate() * (sys.orientation(body) * Vec3::UnitZ());
  return std::asin(std::clamp(axis.z(), -1.0, 1.0));
}

// Down-slope speed of the piece's material relative to the plate at its contacts with the plate's
// upper face, averaged over the touching members (0 when none touches). Sliding makes it positive;
// a piece that tips or rolls over its lower end turns about the contact, which does not slip.
double slip_rate(const dem::System& sys, int body, const dem::Wall& plate) {
  const Vec3 normal = plate.direction_to_world(Vec3::UnitZ());
  const Vec3 downhill = plate.direction_to_world(Vec3::UnitX());
  const Vec3 &v = sys.velocity(body), &w = sys.angular_velocity(body), &x = sys.position(body);
  double sum = 0;
  int touching = 0;
  const int m0 = sys.first_member(body);
  for (int m = m0; m < m0 + sys.member_count(body); ++m) {
    const Vec3& centre = sys.member_position(m);
    const double r = sys.member_radius(m);
    if (plate.to_local(centre).z() >= r) continue;
    const Vec3 contact = centre - normal * r;
    sum += (v + w.cross(contact - x) - plate.velocity_at(contact)).dot(downhill);
    ++touching;
  }
  return touching > 0 ? sum / touching : 0.0;
}

}  // namespace

RigResult run_slide(const Config& cfg, const RunContext& ctx) {
  const Stopwatch clock;
  const Scene scene = read_scene(cfg, std::max(1, ctx.threads));
  const SlideSettings s = read_settings(cfg);
  const SinglePiece piece = read_single_piece(cfg, scene, 0.015);
  const int plate_material = material_index(scene, cfg, "rig.plate_material", s.plate_material);
  finish_reading(cfg);

  std::mt19937_64 rng(ctx.seed);
  const double roll = s.random_roll ? 2 * dem::kPi * unit_draw(rng) : 0.0;
  // Axis along x, the direction that turns downhill when the plate turns about +y.
  const Quat q = orientation_with_axis(Vec3::UnitX(), roll);

  dem::SystemSettings settings = scene.settings;
  settings.domain_lo = Vec3(-1, -1, -1);
  settings.domain_hi = Vec3(1, 1, 1);
  dem::System sys(scene.materials, settings);
  // A finite plate centred on the tilt axis: its extent bounds how far it moves per step, so the
  // neighbour lists need not be rebuilt every step as for an infinite plane.
  const int plate = sys.add_wall(
      dem::Wall("plate",
                std::make_shared<dem::RectangleGeometry>(Vec3::Zero(), Vec3::UnitZ(), Vec3::UnitX(),
                                                         0.5 * s.plate_length, 0.5 * s.plate_width),
                plate_material));
  const int tmpl = sys.add_template(piece.clump);
  const int body = sys.add_body(tmpl, piece.material,
                                place_on_plane(piece.clump, q, Vec3::Zero(), Vec3::UnitZ(), 1e-6), q);
  const double reach = piece.clump.bounding_radius;
  const double dt = sys.dt();
  const auto check_steps = std::max<std::int64_t>(1, std::llround(s.check_interval / dt));
  SnapshotWriter snapshots(ctx.vtk_dir, "slide", s.vtk_interval);
  std::vector<std::string> warnings;
  ProgressReporter progress(ctx);

  // Settle on the level plate.
  RestDetector rest(s.settle_speed, s.settle_time);
  bool settled = false;
  while (!settled && sys.time() < s.settle_max_time) {
    snapshots.maybe_write(sys);
    sys.step(check_steps);
    settled = rest.update(sys.time(), peak_point_speed(sys, body, reach));
  }
  if (!settled)
    warnings.push_back("the piece did not settle below rig.settle_speed within rig.settle_max_time");
  const double settle_time = sys.time();

  // Tilt: fast up to the approach angle, where no rigid piece can slide yet, then at the set rate.
  const double mu_s = contact_pair(scene, cfg, piece.material, plate_material).static_friction;
  const double approach_deg = std::max(0.0, std::atan(mu_s) / kDegree - s.approach_margin_deg);
  const double slow_rate = s.tilt_rate_deg_s * kDegree;
  const double fast_rate = std::max(s.approach_rate_deg_s, s.tilt_rate_deg_s) * kDegree;
  auto set_rate = [&](double rate) {
    sys.wall(plate).set_motion(dem::WallMotion{Vec3::Zero(), Vec3(0, rate, 0)}, Vec3::Zero());
  };
  bool approaching = approach_deg > 0;
  set_rate(approaching ? fast_rate : slow_rate);
  const double pitch0 = pitch_in_plate(sys, body, sys.wall(plate));
  bool slid = false, tipped = false;
  double angle = 0, slip = 0, pitch_change = 0, tip_onset_deg = -1;
  double rate_before = slip_rate(sys, body, sys.wall(plate)), t_before = sys.time();
  while (true) {
    snapshots.maybe_write(sys);
    sys.step(check_steps);
    const dem::Wall& w = sys.wall(plate);
    angle = std::acos(std::clamp(w.direction_to_world(Vec3::UnitZ()).z(), -1.0, 1.0)) / kDegree;
    const double rate_now = slip_rate(sys, body, w);
    slip += 0.5 * (rate_before + rate_now) * (sys.time() - t_before);
    rate_before = rate_now;
    t_before = sys.time();
    pitch_change = std::abs(pitch_in_plate(sys, body, w) - pitch0) / kDegree;
    if (tip_onset_deg < 0 && pitch_change > 0.1 * s.tip_angle_deg) tip_onset_deg = angle;
    tipped = pitch_change > s.tip_angle_deg;
    slid = !tipped && slip > s.slide_threshold;
    progress(angle / s.max_angle_deg);
    if (tipped || slid || angle >= s.max_angle_deg) break;
    if (approaching && angle >= approach_deg) {
      approaching = false;
      set_rate(slow_rate);
    }
  }
  if (approaching && slid)
    warnings.push_back(
        "the piece slid during the fast approach (below atan(mu_s) - rig.approach_margin_deg), "
        "so the angle carries the approach rate's detection lag");
  snapshots.maybe_write(sys, true);
  if (!slid && !tipped)
    warnings.push_back("the piece neither slid nor tipped up to rig.max_angle_deg = " +
                       std::to_string(s.max_angle_deg));

  RigResult r;
  r.observables["sliding_angle_deg"] = slid ? angle : std::numeric_limits<double>::quiet_NaN();
  r.observables["tipped"] = tipped ? 1.0 : 0.0;
  r.info["stop_angle_deg"] = angle;
  r.info["approach_angle_deg"] = approach_deg;
  r.info["stopped_in_approach"] = approaching;
  r.info["slip_mm"] = slip * 1e3;
  r.info["axis_turn_deg"] = pitch_change;
  // Where the axis had turned a tenth of tip_angle_deg: closer to where tipping set in.
  r.info["tip_onset_angle_deg"] =
      tip_onset_deg >= 0 ? nlohmann::json(tip_onset_deg) : nlohmann::json(nullptr);
  r.info["settle_time_s"] = settle_time;
  r.info["roll_deg"] = roll / kDegree;
  record_run_info(r, sys, piece, clock, warnings);
  progress.done();
  return r;
}

void register_slide_rig() {
  static std::once_flag once;
  std::call_once(once, [] { register_rig("slide", run_slide); });
}

}  // namespace demcal::experiments
