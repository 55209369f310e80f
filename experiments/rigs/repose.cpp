#include "experiments/rigs/repose.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <random>
#include <string>
#include <vector>

#include "dem/geometry/cylinder.hpp"
#include "dem/geometry/plane.hpp"
#include "dem/io/vtk.hpp"
#include "dem/system.hpp"
#include "experiments/rigs/heap_angle.hpp"
#include "experiments/rigs/particle_factory.hpp"
#include "experiments/rigs/rig_util.hpp"
#include "experiments/scene.hpp"

namespace demcal::experiments {
namespace {

using single_piece::material_index;

using dem::Vec3;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct ReposeSettings {
  double cylinder_diameter = 0;
  double cylinder_height = 0;
  std::string cylinder_material, plate_material;
  std::int64_t pieces = 0;  // 0 when filling by mass
  double fill_mass = 0;     // kg, 0 when filling by number
  double fill_column_height = 0;
  int fill_attempts = 0;
  double fill_clearance = 0;
  int max_batches = 0;
  double settle_rms_speed = 0, settle_max_time = 0;
  double lift_speed = 0, lift_clearance = 0, lift_max_time = 0;
  double rest_rms_speed = 0, rest_max_time = 0;
  double check_interval = 0;
  double plate_diameter = 0;
  HeapAngleSettings heap;
  double vtk_interval = 0;
};

ReposeSettings read_settings(const Config& cfg) {
  const Range length{1e-3, 10.0, "a length in m"};
  const Range speed{1e-6, 10.0, "a speed in m/s > 0"};
  const Range duration{1e-4, 100.0, "a simulated time in s"};
  ReposeSettings s;
  s.cylinder_diameter = cfg.get_double("rig.cylinder_diameter", 0.2, length);
  s.cylinder_height = cfg.get_double("rig.cylinder_height", 0.2, length);
  s.cylinder_material = cfg.get_string("rig.cylinder_material", "steel");
  s.plate_material = cfg.get_string("rig.plate_material", "steel");
  const bool by_count = cfg.has("rig.pieces"), by_mass = cfg.has("rig.fill_mass");
  if (by_count && by_mass)
    throw ConfigError(cfg.origin() + ": rig.pieces and rig.fill_mass: give one of them, not both");
  if (by_mass)
    s.fill_mass = cfg.get_double("rig.fill_mass", Range{1e-6, 1e3, "a fill mass in kg > 0"});
  else
    s.pieces = cfg.get_int("rig.pieces", 4000, Range{1, 1e6, "a number of pieces >= 1"});
  s.fill_column_height = cfg.get_double("rig.fill_column_height", 0.3, length);
  s.fill_attempts = static_cast<int>(cfg.get_int("rig.fill_attempts", 2000, Range{1, 1e6, "a count >= 1"}));
  s.fill_clearance = cfg.get_double("rig.fill_clearance", 0.0, Range{0.0, 0.1, "a gap in m >= 0"});
  s.max_batches = static_cast<int>(cfg.get_int("rig.max_batches", 8, Range{1, 1000, "a count >= 1"}));
  s.settle_rms_speed = cfg.get_double("rig.settle_rms_speed", 0.02, speed);
  s.settle_max_time = cfg.get_double("rig.settle_max_time", 1.0, duration);
  s.lift_speed = cfg.get_double("rig.lift_speed", 0.05, speed);
  s.lift_clearance = cfg.get_double("rig.lift_clearance", 0.002, Range{0.0, 1.0, "a distance in m >= 0"});
  s.lift_max_time = cfg.get_double("rig.lift_max_time", 10.0, duration);
  s.rest_rms_speed = cfg.get_double("rig.rest_rms_speed", 0.01, speed);
  s.rest_max_time = cfg.get_double("rig.rest_max_time", 2.0, duration);
  s.check_interval = cfg.get_double("rig.check_interval", 0.005, Range{1e-5, 1.0, "a time in s"});
  s.plate_diameter = cfg.get_double("rig.plate_diameter", 0.6, length);
  s.heap.band_low = cfg.get_double("rig.band_low", 0.2, Range{0.0, 1.0, "a fraction of the heap height"});
  s.heap.band_high = cfg.get_double("rig.band_high", 0.8, Range{0.0, 1.0, "a fraction of the heap height"});
  if (!(s.heap.band_low < s.heap.band_high))
    throw ConfigError(cfg.origin() + ": rig.band_low must be below rig.band_high");
  s.heap.samples = static_cast<int>(cfg.get_int("rig.contour_samples", 24, Range{3, 1e5, "a count >= 3"}));
  s.heap.views =
      static_cast<int>(cfg.get_int("rig.silhouette_views", 2, Range{2, 360, "a number of views >= 2"}));
  if (s.heap.views % 2 != 0)
    throw ConfigError(cfg.origin() +
                      ": rig.silhouette_views: expected an even number (the X and Y views must be "
                      "among them), got " +
                      std::to_string(s.heap.views));
  s.vtk_interval = cfg.get_double("rig.vtk_interval", 0.05, Range{1e-5, 100.0, "a time in s"});
  if (s.plate_diameter <= s.cylinder_diameter)
    throw ConfigError(cfg.origin() + ": rig.plate_diameter must exceed rig.cylinder_diameter");
  return s;
}

class ReposeRun {
 public:
  ReposeRun(const Config& cfg, const RunContext& ctx)
      : ctx_(ctx),
        origin_(cfg.origin()),
        scene_(read_scene(cfg, std::max(1, ctx.threads))),
        s_(read_settings(cfg)),
        rng_(ctx.seed),
        snapshots_(ctx.vtk_dir, "repose", s_.vtk_interval) {
    cylinder_material_ = material_index(scene_, cfg, "rig.cylinder_material", s_.cylinder_material);
    plate_material_ = material_index(scene_, cfg, "rig.plate_material", s_.plate_material);
    stem_material_ = scene_.material(scene_.particle.material);
    // `rig.name` names this rig and `replicates`/`seed` steer the replicate harness; none is a setting.
    cfg.mark_used("rig.name");
    cfg.mark_used("replicates");
    cfg.mark_used("seed");
    cfg.require_all_used();

    dem::SystemSettings settings = scene_.settings;
    // Far outside the plate: a body there has blown up, not merely rolled off (those are removed).
    const double box = 2.0 * s_.plate_diameter + 1.0;
    settings.domain_lo = Vec3(-box, -box, -1.0);
    settings.domain_hi = Vec3(box, box, s_.cylinder_height + s_.fill_column_height * s_.max_batches + 1.0);
    sys_ = std::make_unique<dem::System>(scene_.materials, settings);
    const double radius = 0.5 * s_.cylinder_diameter;
    // Two-sided: the outflow may heap up against the outer face while the cylinder rises.
    cylinder_ =
        sys_->add_wall(dem::Wall("cylinder",
                                 std::make_shared<dem::CylinderGeometry>(Vec3::Zero(), Vec3::UnitZ(), radius,
                                                                         0.0, s_.cylinder_height, true, true),
                                 cylinder_material_));
    plate_ = sys_->add_wall(dem::Wall(
        "plate", std::make_shared<dem::PlaneGeometry>(Vec3::Zero(), Vec3::UnitZ(), 0.5 * s_.plate_diameter),
        plate_material_));
    factory_ = std::make_unique<ParticleFactory>(*sys_, scene_.particle, stem_material_);
  }

  RigResult run() {
    const auto start = std::chrono::steady_clock::now();
    fill();
    lift();
    rest();
    RigResult r = measure();
    r.info["wall_time_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return r;
  }

 private:
  double total_mass() const {
    double m = 0;
    for (int i = 0; i < sys_->num_bodies(); ++i) m += sys_->mass(i);
    return m;
  }
  double rms_speed() const {
    const double m = total_mass();
    return m > 0 ? std::sqrt(2.0 * sys_->kinetic_energy() / m) : 0.0;
  }
  double material_top() const {
    double top = 0;
    for (int m = 0; m < sys_->num_members(); ++m)
      top = std::max(top, sys_->member_position(m).z() + sys_->member_radius(m));
    return top;
  }
  void report_progress(double fraction) const {
    if (ctx_.progress) ctx_.progress(std::clamp(fraction, 0.0, 1.0));
  }
  void warn(const std::string& text) { warnings_.push_back(text); }

  // Pieces off the plate (fallen over its edge) or under it (passed through) are gone from the bench.
  void remove_escaped() {
    const double edge = 0.5 * s_.plate_diameter;
    const int before = sys_->num_bodies();
    sys_->remove_bodies([&](int i) {
      const Vec3& p = sys_->position(i);
      return std::hypot(p.x(), p.y()) > edge || p.z() < -0.05;
    });
    removed_ += before - sys_->num_bodies();
  }

  // Runs one check interval (with snapshots due inside it) and records the RMS speed.
  void advance() {
    const double dt = sys_->dt();
    const auto steps = std::max<std::int64_t>(1, std::llround(s_.check_interval / dt));
    snapshots_.maybe_write(*sys_);
    sys_->step(steps);
    remove_escaped();
    speed_trace_.emplace_back(sys_->time(), rms_speed());
  }

  // Runs until the RMS speed is below `speed` at two checks in a row, or `max_time` has passed; returns
  // whether it came to rest.
  bool run_until_quiet(double speed, double max_time, double progress_from, double progress_to) {
    const double t0 = sys_->time();
    int quiet = 0;
    while (sys_->time() - t0 < max_time) {
      advance();
      quiet = speed_trace_.back().second < speed ? quiet + 1 : 0;
      report_progress(progress_from + (progress_to - progress_from) * (sys_->time() - t0) / max_time);
      if (quiet >= 2) return true;
    }
    return false;
  }

  void fill() {
    std::vector<PieceDraw> queue = s_.fill_mass > 0
                                       ? factory_->draw_mass(s_.fill_mass, rng_)
                                       : factory_->draw_count(static_cast<std::size_t>(s_.pieces), rng_);
    requested_ = queue.size();
    const double t0 = sys_->time();
    const double inner = 0.5 * s_.cylinder_diameter;
    int batches = 0;
    while (!queue.empty()) {
      if (batches == s_.max_batches)
        throw ConfigError(origin_ + ": repose: " + std::to_string(queue.size()) + " of " +
                          std::to_string(requested_) +
                          " pieces found no room after rig.max_batches = " + std::to_string(s_.max_batches) +
                          " batches; raise rig.max_batches or rig.fill_column_height, or widen the cylinder");
      const double base = sys_->num_bodies() > 0 ? material_top() : 0.0;
      const FillRegion region = FillRegion::cylinder(Vec3(0, 0, base), inner, s_.fill_column_height);
      const PlacementReport placed =
          factory_->place(queue, region, rng_, s_.fill_attempts, s_.fill_clearance);
      ++batches;
      if (placed.placed == 0)
        throw ConfigError(origin_ + ": repose: no piece fits in the fill column (cylinder diameter " +
                          std::to_string(s_.cylinder_diameter) + " m, column height " +
                          std::to_string(s_.fill_column_height) + " m)");
      const double share = 1.0 - static_cast<double>(queue.size()) / static_cast<double>(requested_);
      if (!run_until_quiet(s_.settle_rms_speed, s_.settle_max_time, 0.0, 0.35 * share))
        warn("fill batch " + std::to_string(batches) + " did not settle below rig.settle_rms_speed within " +
             "rig.settle_max_time");
    }
    fill_top_ = material_top();
    if (fill_top_ > s_.cylinder_height)
      warn("the settled fill (" + std::to_string(fill_top_ * 1e3) + " mm) stands above the cylinder (" +
           std::to_string(s_.cylinder_height * 1e3) + " mm)");
    fill_pieces_ = sys_->num_bodies();
    fill_batches_ = batches;
    fill_time_ = sys_->time() - t0;
  }

  void lift() {
    const double t0 = sys_->time();
    dem::Wall& cyl = sys_->wall(cylinder_);
    cyl.set_motion(dem::WallMotion{Vec3(0, 0, s_.lift_speed), Vec3::Zero()});
    bool cleared = false;
    while (sys_->time() - t0 < s_.lift_max_time) {
      advance();
      const double rim = sys_->wall(cylinder_).position().z();
      const double target = material_top() + s_.lift_clearance;
      report_progress(0.35 + 0.45 * std::min(1.0, rim / std::max(target, 1e-9)));
      if (rim > target) {
        cleared = true;
        break;
      }
    }
    sys_->wall(cylinder_).set_motion(dem::WallMotion{});
    if (!cleared) warn("the cylinder did not clear the heap within rig.lift_max_time");
    lift_time_ = sys_->time() - t0;
  }

  void rest() {
    const double t0 = sys_->time();
    if (!run_until_quiet(s_.rest_rms_speed, s_.rest_max_time, 0.8, 1.0))
      warn("the heap did not come to rest below rig.rest_rms_speed within rig.rest_max_time (RMS speed " +
           std::to_string(rms_speed()) + " m/s)");
    rest_time_ = sys_->time() - t0;
    snapshots_.maybe_write(*sys_, true);
  }

  RigResult measure() {
    std::vector<Vec3> centres;
    std::vector<double> radii;
    centres.reserve(sys_->num_members());
    radii.reserve(sys_->num_members());
    for (int m = 0; m < sys_->num_members(); ++m) {
      centres.push_back(sys_->member_position(m));
      radii.push_back(sys_->member_radius(m));
    }
    const HeapAngles h = measure_heap_angles(centres, radii, s_.heap);
    RigResult r;
    r.observables["repose_angle_deg"] = h.mean_deg;
    r.observables["repose_angle_px_deg"] = h.px.angle_deg;
    r.observables["repose_angle_mx_deg"] = h.mx.angle_deg;
    r.observables["repose_angle_py_deg"] = h.py.angle_deg;
    r.observables["repose_angle_my_deg"] = h.my.angle_deg;
    r.observables["heap_height_mm"] = sys_->num_bodies() > 0 ? h.heap_height * 1e3 : kNaN;
    r.observables["pieces"] = sys_->num_bodies();
    r.series["rms_speed_m_s"] = speed_trace_;

    nlohmann::json sides;
    const std::map<std::string, const SideAngle*> named{
        {"px", &h.px}, {"mx", &h.mx}, {"py", &h.py}, {"my", &h.my}};
    for (const auto& [name, side] : named)
      sides[name] = {
          {"r_squared", std::isfinite(side->r_squared) ? nlohmann::json(side->r_squared) : nullptr},
          {"points", side->points}};
    r.info["timestep_s"] = sys_->dt();
    r.info["rayleigh_fraction"] = sys_->dt() / sys_->rayleigh_time();
    r.info["steps"] = sys_->steps_done();
    r.info["simulated_time_s"] = sys_->time();
    r.info["members_per_piece"] = factory_->mean_members_per_piece();
    r.info["members"] = sys_->num_members();
    r.info["pieces_requested"] = requested_;
    r.info["pieces_removed"] = removed_;
    r.info["fill"] = {{"batches", fill_batches_},
                      {"pieces", fill_pieces_},
                      {"height_mm", fill_top_ * 1e3},
                      {"simulated_time_s", fill_time_}};
    r.info["lift"] = {{"simulated_time_s", lift_time_}, {"distance_mm", lift_time_ * s_.lift_speed * 1e3}};
    r.info["rest"] = {{"simulated_time_s", rest_time_}, {"final_rms_speed_m_s", rms_speed()}};
    r.info["sides"] = sides;
    r.info["warnings"] = warnings_;
    return r;
  }

  const RunContext& ctx_;
  std::string origin_;
  Scene scene_;
  ReposeSettings s_;
  std::mt19937_64 rng_;
  single_piece::SnapshotWriter snapshots_;  // spheres, the moving cylinder and the plate
  int cylinder_material_ = 0, plate_material_ = 0, stem_material_ = 0;
  std::unique_ptr<dem::System> sys_;
  std::unique_ptr<ParticleFactory> factory_;
  int cylinder_ = 0, plate_ = 0;
  std::size_t requested_ = 0;
  int removed_ = 0, fill_pieces_ = 0, fill_batches_ = 0;
  double fill_top_ = 0, fill_time_ = 0, lift_time_ = 0, rest_time_ = 0;
  std::vector<std::string> warnings_;
  std::vector<std::pair<double, double>> speed_trace_;  // (t, RMS speed) at every check
};

}  // namespace

RigResult run_repose(const Config& cfg, const RunContext& ctx) { return ReposeRun(cfg, ctx).run(); }

void register_repose_rig() {
  static std::once_flag once;
  std::call_once(once, [] { register_rig("repose", run_repose); });
}

}  // namespace demcal::experiments
