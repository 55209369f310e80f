#pragma once
// Pieces shared by the single-piece rigs (drop, slide, roll): choosing the piece from the config,
// orienting and placing it against a plate, telling when it has come to rest and the run information
// every rig reports. Material lookup and VTK snapshots serve the repose and screw rigs too.
#include <chrono>
#include <random>
#include <string>
#include <vector>

#include "dem/clump_template.hpp"
#include "dem/io/vtk.hpp"
#include "dem/math.hpp"
#include "dem/system.hpp"
#include "experiments/config.hpp"
#include "experiments/rig.hpp"
#include "experiments/scene.hpp"

namespace demcal::experiments::single_piece {

// The one piece a single-piece rig tests. Keys:
//   rig.shape    "stem" (the [particle] model, default) or "sphere" (one sphere of the stem diameter:
//                a reference body whose answers are known in closed form)
//   rig.length   the piece's length class, m (ignored for a sphere)
struct SinglePiece {
  dem::ClumpTemplate clump;
  std::string shape;    // "stem" | "sphere"
  double length = 0;    // m (the diameter for a sphere)
  double diameter = 0;  // m
  int material = 0;     // index in the scene's material table
};

SinglePiece read_single_piece(const Config& cfg, const Scene& scene, double default_length);

// The index of material `name`, read from config key `key`; a ConfigError names both when it is unknown.
int material_index(const Scene& scene, const Config& cfg, const std::string& key, const std::string& name);

// The contact properties of materials a and b; a ConfigError names the missing [contact.<a>-<b>] table.
const dem::PairProperties& contact_pair(const Scene& scene, const Config& cfg, int a, int b);

// Marks the keys that steer the replicate harness rather than the rig (rig.name, replicates, seed) and
// then requires every other key to have been read.
void finish_reading(const Config& cfg);

// The rotation that turns the body z axis (a stem's axis) onto `axis`, after first turning the body
// by `roll` radians about its own axis.
dem::Quat orientation_with_axis(const dem::Vec3& axis, double roll = 0.0);

// How far the piece reaches from its centre of mass against the unit `normal`: the largest
// -(q * offset) . normal + radius over its members. A plane with that normal touches the piece when the
// centre of mass stands this far above it.
double support_distance(const dem::ClumpTemplate& t, const dem::Quat& q, const dem::Vec3& normal);

// Centre of mass that puts the piece's lowest point `gap` above the plane through `point` with unit
// `normal`, straight above `point`.
dem::Vec3 place_on_plane(const dem::ClumpTemplate& t, const dem::Quat& q, const dem::Vec3& point,
                         const dem::Vec3& normal, double gap = 0.0);

// Uniform in [0, 1) from the top 53 bits of one raw draw (the same numbers with every standard library).
double unit_draw(std::mt19937_64& rng);

// Fastest speed of any point of a body of bounding radius `reach`: |v| + |omega| reach.
double peak_point_speed(const dem::System& s, int body, double reach);

// A piece is at rest once its peak point speed has stayed below `speed` for `duration` of simulated time.
class RestDetector {
 public:
  RestDetector(double speed, double duration) : speed_(speed), duration_(duration) {}
  // Feeds one sample; returns true once the piece has been at rest long enough.
  bool update(double time, double speed);
  void reset() { since_ = -1; }

 private:
  double speed_, duration_;
  double since_ = -1;  // time the current quiet spell started, -1 = moving
};

// VTK time series (spheres with body ids and every wall) written to a directory when it is non-empty.
class SnapshotWriter {
 public:
  SnapshotWriter(std::string dir, std::string prefix, double interval);
  bool enabled() const { return !dir_.empty(); }
  // Writes a snapshot if one is due at the system's time (always when `force`).
  void maybe_write(const dem::System& s, bool force = false);
  int written() const { return count_; }

 private:
  std::string dir_, prefix_;
  double interval_;
  double next_ = 0;
  int count_ = 0;
  std::vector<dem::PvdEntry> entries_;
};

// Wall-clock time since construction, s.
class Stopwatch {
 public:
  double seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

// The information every rig reports: time step (and its share of the Rayleigh time), steps, simulated
// time, members per piece, wall time and warnings.
void record_run_info(RigResult& r, dem::System& s, const SinglePiece& piece, const Stopwatch& clock,
                     const std::vector<std::string>& warnings);

// Forwards progress to ctx.progress (if set), clamped to [0, 1], only when it has grown by a percent
// since the last call, so callers that print are not flooded.
class ProgressReporter {
 public:
  explicit ProgressReporter(const RunContext& ctx) : ctx_(ctx) {}
  void operator()(double fraction);
  void done() { (*this)(1.0); }

 private:
  const RunContext& ctx_;
  double last_ = -1;
};

}  // namespace demcal::experiments::single_piece
