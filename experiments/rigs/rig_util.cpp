#include "experiments/rigs/rig_util.hpp"

#include <algorithm>
#include <array>
#include <filesystem>
#include <limits>
#include <stdexcept>

namespace demcal::experiments::single_piece {

using dem::Quat;
using dem::Vec3;

SinglePiece read_single_piece(const Config& cfg, const Scene& scene, double default_length) {
  SinglePiece p;
  p.shape = cfg.get_choice("rig.shape", {"stem", "sphere"}, "stem");
  p.material = material_index(scene, cfg, "particle.material", scene.particle.material);
  p.diameter = scene.particle.population.diameter_mean;
  const double density = scene.materials[p.material].density;
  // Read for both shapes, so that switching a stem config to a sphere needs no other edit.
  p.length = cfg.get_double("rig.length", default_length, Range{1e-4, 1.0, "a piece length in m"});
  if (p.shape == "sphere") {
    p.length = p.diameter;
    p.clump = dem::sphere_template(0.5 * p.diameter, density, "sphere");
    return p;
  }
  try {
    p.clump = scene.particle.stem(p.diameter, p.length, density);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(cfg.origin() + ": [particle] with rig.length = " + std::to_string(p.length) +
                      " m: " + e.what());
  }
  return p;
}

int material_index(const Scene& scene, const Config& cfg, const std::string& key, const std::string& name) {
  try {
    return scene.material(name);
  } catch (const std::out_of_range&) {
    throw ConfigError(cfg.origin() + ": " + key + " = '" + name + "': no such material under [materials]");
  }
}

const dem::PairProperties& contact_pair(const Scene& scene, const Config& cfg, int a, int b) {
  if (!scene.materials.has_pair(a, b))
    throw ConfigError(cfg.origin() + ": missing table [contact." + scene.materials[a].name + "-" +
                      scene.materials[b].name + "] (the rig brings these materials into contact)");
  return scene.materials.pair(a, b);
}

void finish_reading(const Config& cfg) {
  cfg.mark_used("rig.name");
  cfg.mark_used("replicates");
  cfg.mark_used("seed");
  cfg.require_all_used();
}

Quat orientation_with_axis(const Vec3& axis, double roll) {
  const Quat turn = Quat::FromTwoVectors(Vec3::UnitZ(), axis.normalized());
  return (turn * Quat(Eigen::AngleAxisd(roll, Vec3::UnitZ()))).normalized();
}

double support_distance(const dem::ClumpTemplate& t, const Quat& q, const Vec3& normal) {
  double reach = -std::numeric_limits<double>::infinity();
  for (const dem::MemberSphere& m : t.members)
    reach = std::max(reach, -(q * m.offset).dot(normal) + m.radius);
  return reach;
}

Vec3 place_on_plane(const dem::ClumpTemplate& t, const Quat& q, const Vec3& point, const Vec3& normal,
                    double gap) {
  return point + normal * (support_distance(t, q, normal) + gap);
}

double unit_draw(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

double peak_point_speed(const dem::System& s, int body, double reach) {
  return s.velocity(body).norm() + s.angular_velocity(body).norm() * reach;
}

bool RestDetector::update(double time, double speed) {
  if (speed >= speed_) {
    since_ = -1;
    return false;
  }
  if (since_ < 0) since_ = time;
  return time - since_ >= duration_;
}

SnapshotWriter::SnapshotWriter(std::string dir, std::string prefix, double interval)
    : dir_(std::move(dir)), prefix_(std::move(prefix)), interval_(interval) {
  if (enabled()) std::filesystem::create_directories(dir_);
}

void SnapshotWriter::maybe_write(const dem::System& s, bool force) {
  if (!enabled() || (!force && s.time() < next_ - 1e-12)) return;
  const std::string tag = std::to_string(count_++);
  std::vector<Vec3> centres;
  std::vector<double> radii, body;
  for (int m = 0; m < s.num_members(); ++m) {
    centres.push_back(s.member_position(m));
    radii.push_back(s.member_radius(m));
    body.push_back(s.member_body(m));
  }
  const std::string spheres = prefix_ + "_spheres_" + tag + ".vtp";
  dem::write_spheres_vtp(dir_ + "/" + spheres, centres, radii, {{"body_id", body}});
  entries_.push_back({s.time(), spheres, 0});
  for (int w = 0; w < s.num_walls(); ++w) {
    std::vector<Vec3> vertices;
    std::vector<std::array<int, 3>> triangles;
    s.wall(w).geometry().triangulate(vertices, triangles);
    for (Vec3& v : vertices) v = s.wall(w).to_world(v);
    const std::string file = prefix_ + "_" + s.wall(w).name() + "_" + tag + ".vtp";
    dem::write_mesh_vtp(dir_ + "/" + file, vertices, triangles);
    entries_.push_back({s.time(), file, w + 1});
  }
  // Rewritten each time, so an interrupted run still leaves a readable series.
  dem::write_pvd(dir_ + "/" + prefix_ + ".pvd", entries_);
  next_ = s.time() + interval_;
}

void record_run_info(RigResult& r, dem::System& s, const SinglePiece& piece, const Stopwatch& clock,
                     const std::vector<std::string>& warnings) {
  r.info["timestep_s"] = s.dt();
  r.info["rayleigh_fraction"] = s.dt() / s.rayleigh_time();
  r.info["steps"] = s.steps_done();
  r.info["simulated_time_s"] = s.time();
  r.info["members_per_piece"] = piece.clump.members.size();
  r.info["piece"] = {{"shape", piece.shape},
                     {"length_mm", piece.length * 1e3},
                     {"diameter_mm", piece.diameter * 1e3},
                     {"mass_g", piece.clump.mass * 1e3}};
  r.info["wall_time_s"] = clock.seconds();
  r.info["warnings"] = warnings;
}

void ProgressReporter::operator()(double fraction) {
  if (!ctx_.progress) return;
  fraction = std::clamp(fraction, 0.0, 1.0);
  if (fraction < last_ + 0.01 && !(fraction == 1.0 && last_ < 1.0)) return;
  last_ = fraction;
  ctx_.progress(fraction);
}

}  // namespace demcal::experiments::single_piece
