#include "experiments/rigs/screw.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>
#include <random>
#include <string>
#include <vector>

#include "dem/geometry/triangle_mesh.hpp"
#include "dem/io/vtk.hpp"
#include "dem/system.hpp"
#include "dem/timestep.hpp"
#include "experiments/rigs/particle_factory.hpp"
#include "experiments/rigs/rig_util.hpp"
#include "experiments/rigs/screw_feed.hpp"
#include "experiments/rigs/screw_flow.hpp"
#include "experiments/rigs/screw_geometry.hpp"
#include "experiments/rigs/screw_settings.hpp"
#include "experiments/scene.hpp"

namespace demcal::experiments {
namespace {

using single_piece::material_index;

using dem::Vec3;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kDiameterClasses = 3;  // templates per length class when the diameter varies

class ScrewRun {
 public:
  ScrewRun(const Config& cfg, const RunContext& ctx)
      : ctx_(ctx),
        scene_(read_scene(cfg, std::max(1, ctx.threads))),
        s_(read_screw_settings(cfg)),
        rng_(ctx.seed),
        meter_(s_.flow_bin),
        snapshots_(ctx.vtk_dir, "screw", s_.vtk_interval) {
    const int tube_material = material_index(scene_, cfg, "rig.tube_material", s_.tube_material);
    const int screw_material = material_index(scene_, cfg, "rig.screw_material", s_.screw_material);
    stem_material_ = scene_.material(scene_.particle.material);
    // `rig.name` names this rig and `replicates`/`seed` steer the replicate harness; none is a setting.
    cfg.mark_used("rig.name");
    cfg.mark_used("replicates");
    cfg.mark_used("seed");
    cfg.require_all_used();
    if (s_.piece_length > 0) {
      scene_.particle.population.lengths = {s_.piece_length};
      scene_.particle.population.weights = {1.0};
    }

    const ScrewConveyorGeometry& g = s_.geometry;
    dem::SystemSettings settings = scene_.settings;
    // Far outside the tube: a body there has blown up (discharged pieces are removed long before).
    settings.domain_lo = Vec3(-0.1, -0.5, -0.5);
    settings.domain_hi = Vec3(g.tube_length + 0.5, 0.5, 0.5);
    sys_ = std::make_unique<dem::System>(scene_.materials, settings);
    walls_ = add_screw_walls(*sys_, g, tube_material, screw_material);
    factory_ = std::make_unique<ParticleFactory>(*sys_, scene_.particle, stem_material_, kDiameterClasses);
    make_all_templates();
    rayleigh_time_ = stem_rayleigh_time();
    // With no body in it yet the engine would take the Rayleigh time of every template in every
    // material, steel included (24 times shorter); the walls are rigid, so only the stem counts.
    dem::SystemSettings& engine = sys_->settings();
    if (engine.timestep <= 0) {
      engine.timestep = engine.rayleigh_fraction * rayleigh_time_;
      engine.force_timestep = true;
    }

    ScrewFeedSettings feed = s_.feed;
    feed.x_min = 0.0;
    feed.x_max = g.inlet_length;
    feed.tube_radius = g.tube_radius();
    const double density = scene_.materials[stem_material_].density;
    feed.target_mass = s_.fill_ratio * s_.bulk_solid_fraction * density * g.free_volume(0.0, g.inlet_length);
    // The prefill brings the whole tube to the inlet's fill.
    feed.tube_end = g.tube_length;
    feed.prefill_until = s_.prefill_time;
    feed.prefill_mass = s_.prefill_time > 0 ? feed.target_mass * g.free_volume(0.0, g.tube_length) /
                                                  g.free_volume(0.0, g.inlet_length)
                                            : 0.0;
    feeder_ = std::make_unique<ScrewFeeder>(*sys_, *factory_, stem_material_, walls_.auger, feed);
    plug_flow_ = s_.fill_ratio * s_.bulk_solid_fraction * density * g.swept_volume_per_turn() *
                 std::abs(s_.speed_rpm) / 60.0;
  }

  RigResult run() {
    const auto start = std::chrono::steady_clock::now();
    set_screw_speed(*sys_, walls_, s_.geometry, s_.speed_rpm);
    feed();
    // After the first pieces are in: a time step given in the config is checked against their
    // Rayleigh time, not against that of every template in every material.
    const double dt = sys_->dt();
    const auto per_check = std::max<std::int64_t>(1, std::llround(s_.check_interval / dt));
    const auto total = std::max<std::int64_t>(1, std::llround(s_.duration / dt));
    while (sys_->steps_done() < total) {
      snapshots_.maybe_write(*sys_);
      sys_->step(std::min(per_check, total - sys_->steps_done()));
      discharge();
      feed();
      sample_steady();
      if (ctx_.progress) ctx_.progress(static_cast<double>(sys_->steps_done()) / static_cast<double>(total));
    }
    snapshots_.maybe_write(*sys_, true);
    RigResult r = measure();
    r.info["wall_time_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return r;
  }

 private:
  // Every template the factory can draw exists before the time step is chosen (it is set by the
  // smallest member sphere of the templates when no body exists yet). The draws use their own
  // generator so that they do not shift the run's random sequence.
  void make_all_templates() {
    const dem::StemPopulation& p = scene_.particle.population;
    const std::size_t classes = p.diameter_cv > 0 ? kDiameterClasses : 1;
    std::size_t drawable = 0;
    for (const double w : p.weights) drawable += w > 0 ? 1 : 0;
    std::mt19937_64 warm(ctx_.seed ^ 0x5EED5C12E3ULL);
    for (int k = 0; k < 10000 && factory_->template_count() < drawable * classes; ++k) factory_->draw(warm);
  }

  // Of the smallest member sphere of any stem template, in the stem material.
  double stem_rayleigh_time() const {
    const dem::Material& m = sys_->materials()[stem_material_];
    double radius = std::numeric_limits<double>::infinity();
    // The factory made every template of the system, with ids 0, 1, ...
    for (std::size_t id = 0; id < factory_->template_count(); ++id)
      radius = std::min(radius, sys_->body_template(static_cast<int>(id)).min_member_radius());
    return dem::rayleigh_time(radius, m.density, m.shear_modulus, m.poisson_ratio);
  }

  void feed() {
    const FeedReport f = feeder_->feed(rng_);
    if (f.out_of_room && sys_->time() >= s_.steady_after) ++starved_top_ups_;
  }

  // Pieces past the outlet end (or fallen below the tube there) are weighed and removed.
  void discharge() {
    const double end = s_.geometry.tube_length;
    const double floor = -s_.geometry.tube_radius();
    const double t = sys_->time();
    std::vector<char> out(sys_->num_bodies(), 0);
    for (int i = 0; i < sys_->num_bodies(); ++i) {
      const Vec3& p = sys_->position(i);
      if (p.x() > end + s_.outlet_margin || (p.x() > end && p.z() < floor)) {
        out[i] = 1;
        meter_.record(t, sys_->mass(i));
      }
    }
    const double before = system_mass();
    sys_->remove_bodies([&out](int i) { return out[i] != 0; });
    taken_out_mass_ += before - system_mass();
  }

  void sample_steady() {
    if (sys_->time() <= s_.steady_after) return;
    inlet_mass_sum_ += feeder_->inlet_mass();
    holdup_sum_ += system_mass();
    ++steady_samples_;
  }

  double system_mass() const {
    double m = 0;
    for (int i = 0; i < sys_->num_bodies(); ++i) m += sys_->mass(i);
    return m;
  }

  RigResult measure() {
    const double t_end = sys_->time();
    RigResult r;
    const double flow = t_end > s_.steady_after ? meter_.mean_flow(s_.steady_after, t_end) : kNaN;
    r.observables["mass_flow_kg_s"] = flow;
    r.series["mass_flow_kg_s"] = meter_.series(t_end);

    std::vector<double> steady;
    for (const auto& [t, value] : r.series["mass_flow_kg_s"])
      if (t - 0.5 * s_.flow_bin >= s_.steady_after - 1e-12 && t + 0.5 * s_.flow_bin <= t_end + 1e-12)
        steady.push_back(value);
    double sd = kNaN;
    if (steady.size() >= 2) {
      double mean = 0, squares = 0;
      for (const double v : steady) mean += v;
      mean /= static_cast<double>(steady.size());
      for (const double v : steady) squares += (v - mean) * (v - mean);
      sd = std::sqrt(squares / static_cast<double>(steady.size() - 1));
    }
    const double target = feeder_->settings().target_mass;
    const double inlet_mean = steady_samples_ > 0 ? inlet_mass_sum_ / steady_samples_ : kNaN;
    const double holdup = steady_samples_ > 0 ? holdup_sum_ / steady_samples_ : kNaN;
    // The blade moves the bed at most one pitch a turn (the bed does not turn backwards), so the flow
    // cannot exceed the mean mass per length of tube times pitch times speed.
    const double holdup_bound =
        holdup / s_.geometry.tube_length * s_.geometry.auger.pitch * std::abs(s_.speed_rpm) / 60.0;

    std::vector<std::string> warnings;
    const double prefill = feeder_->settings().prefill_mass;
    if (prefill > 0 && feeder_->prefill_reached() < 0.9 * prefill)
      warnings.push_back("the prefill reached " + std::to_string(100 * feeder_->prefill_reached() / prefill) +
                         " % of its target fill by rig.prefill_s (lengthen it)");
    if (flow == 0 && s_.speed_rpm != 0)
      warnings.push_back(
          "no mass reached the outlet in the steady window; lengthen rig.duration_s or "
          "rig.steady_after_s");
    if (target > 0 && steady_samples_ > 0 && inlet_mean < 0.9 * target && s_.feed.rate_cap == 0)
      warnings.push_back("the inlet section held " + std::to_string(100 * inlet_mean / target) +
                         " % of its target fill in the steady window: the feed is rate-limited (raise "
                         "rig.max_pieces_per_feed or shorten rig.feed_interval_s) or out of room");
    if (starved_top_ups_ > 0)
      warnings.push_back(std::to_string(starved_top_ups_) +
                         " top-ups in the steady window found no room for a piece in the inlet section");

    const double dt = sys_->dt();
    r.info["timestep_s"] = dt;
    r.info["rayleigh_fraction"] = dt / rayleigh_time_;
    r.info["steps"] = sys_->steps_done();
    r.info["simulated_time_s"] = t_end;
    r.info["members_per_piece"] = feeder_->pieces_fed() > 0 ? static_cast<double>(feeder_->members_fed()) /
                                                                  static_cast<double>(feeder_->pieces_fed())
                                                            : kNaN;
    r.info["speed_rpm"] = s_.speed_rpm;
    r.info["steady_window_s"] = {s_.steady_after, t_end};
    r.info["mass_flow_bin_std_kg_s"] = std::isfinite(sd) ? nlohmann::json(sd) : nlohmann::json(nullptr);
    r.info["plug_flow_kg_s"] = plug_flow_;
    r.info["holdup_kg"] = std::isfinite(holdup) ? nlohmann::json(holdup) : nlohmann::json(nullptr);
    r.info["holdup_plug_flow_kg_s"] =
        std::isfinite(holdup_bound) ? nlohmann::json(holdup_bound) : nlohmann::json(nullptr);
    r.info["prefill_mass_kg"] = feeder_->prefill_mass_fed();
    r.info["prefill_target_kg"] = feeder_->settings().prefill_mass;
    r.info["prefill_reached_kg"] = feeder_->prefill_reached();
    r.info["pieces_fed"] = feeder_->pieces_fed();
    r.info["mass_fed_kg"] = feeder_->mass_fed();
    r.info["pieces_discharged"] = meter_.pieces();
    r.info["mass_discharged_kg"] = meter_.total_mass();
    r.info["mass_removed_kg"] = taken_out_mass_;
    r.info["pieces_in_conveyor"] = sys_->num_bodies();
    r.info["mass_in_conveyor_kg"] = system_mass();
    r.info["members_in_conveyor"] = sys_->num_members();
    r.info["inlet_target_mass_kg"] = target;
    r.info["inlet_mean_mass_kg"] =
        std::isfinite(inlet_mean) ? nlohmann::json(inlet_mean) : nlohmann::json(nullptr);
    r.info["neighbor_rebuilds"] = sys_->neighbor_rebuilds();
    r.info["auger_triangles"] =
        static_cast<const dem::TriangleMesh&>(sys_->wall(walls_.auger).geometry()).triangle_count();
    r.info["warnings"] = warnings;
    return r;
  }

  const RunContext& ctx_;
  Scene scene_;
  ScrewSettings s_;
  std::mt19937_64 rng_;
  OutletFlowMeter meter_;
  single_piece::SnapshotWriter snapshots_;  // spheres, tube, end plate and auger
  int stem_material_ = 0;
  std::unique_ptr<dem::System> sys_;
  ScrewWalls walls_;
  std::unique_ptr<ParticleFactory> factory_;
  std::unique_ptr<ScrewFeeder> feeder_;
  double plug_flow_ = 0, rayleigh_time_ = 0;
  double taken_out_mass_ = 0;
  double inlet_mass_sum_ = 0, holdup_sum_ = 0;  // over the steady window
  long steady_samples_ = 0;
  int starved_top_ups_ = 0;
};

}  // namespace

RigResult run_screw(const Config& cfg, const RunContext& ctx) { return ScrewRun(cfg, ctx).run(); }

void register_screw_rig() {
  static std::once_flag once;
  std::call_once(once, [] { register_rig("screw", run_screw); });
}

}  // namespace demcal::experiments
