#pragma once
// A particle factory: draws stem pieces from the population and places them at random positions and
// orientations inside a region without overlapping each other or the bodies already in the system, so a
// rig can pour a column of loose pieces that then falls under gravity (EDEM's virtual factory).
//
// Overlap is judged on each piece's bounding capsule (the segment along the body z axis that holds its
// member centres, grown by the largest radial reach of a member), which encloses every member sphere, so
// placed pieces never start in contact. All random choices come from the caller's generator through
// fixed transforms of the raw 64-bit stream, so a seed gives the same fill with every standard library.
#include <cstddef>
#include <map>
#include <random>
#include <utility>
#include <vector>

#include "dem/math.hpp"
#include "dem/stem_model.hpp"
#include "dem/system.hpp"
#include "experiments/scene.hpp"

namespace demcal::experiments {

// Where pieces may be placed: a vertical cylinder (axis along world z) or an axis-aligned box.
class FillRegion {
 public:
  static FillRegion cylinder(const dem::Vec3& base_centre, double radius, double height);
  static FillRegion box(const dem::Vec3& lo, const dem::Vec3& hi);

  // True when the ball (centre, radius) lies wholly inside the region.
  bool holds_ball(const dem::Vec3& centre, double radius) const;
  // A point drawn uniformly from the region, from two or three raw draws of `rng`.
  dem::Vec3 sample(std::mt19937_64& rng) const;
  double volume() const;

 private:
  bool is_cylinder_ = true;
  dem::Vec3 lo_{0, 0, 0}, hi_{0, 0, 0};  // cylinder: base centre and top centre
  double radius_ = 0;
};

// The capsule that encloses all member spheres of a piece: segment from -half_length to +half_length
// along the body z axis, grown by `radius`.
struct Capsule {
  double half_length = 0;
  double radius = 0;
};
Capsule bounding_capsule(const dem::ClumpTemplate& t);

// Smallest distance between the segments [p0, p1] and [q0, q1].
double segment_distance(const dem::Vec3& p0, const dem::Vec3& p1, const dem::Vec3& q0, const dem::Vec3& q1);

// A rotation drawn uniformly from SO(3) (Shoemake's subgroup algorithm) from three raw draws.
dem::Quat random_orientation(std::mt19937_64& rng);
// Uniform in [0, 1) from the top 53 bits of one raw draw.
double unit_uniform(std::mt19937_64& rng);

// One drawn piece, before placement.
struct PieceDraw {
  dem::StemSample sample;
  int template_id = -1;  // in the system the factory fills
  double mass = 0;       // kg
};

struct PlacementReport {
  std::vector<int> bodies;         // ids of the bodies added, in placement order
  std::size_t placed = 0;          // pieces placed from the queue
  std::size_t rejected_draws = 0;  // random positions that overlapped or did not fit
};

class ParticleFactory {
 public:
  // `material` is the stem material index in the system's table; `diameter_classes` pieces share a
  // template per (length class, diameter class) when the population's diameter varies.
  ParticleFactory(dem::System& system, const ParticleModel& model, int material, int diameter_classes = 3);

  // Draws one piece from the population (its template is created on first use).
  PieceDraw draw(std::mt19937_64& rng);
  // Draws `count` pieces.
  std::vector<PieceDraw> draw_count(std::size_t count, std::mt19937_64& rng);
  // Draws pieces until their total mass reaches `mass` (kg); at least one piece.
  std::vector<PieceDraw> draw_mass(double mass, std::mt19937_64& rng);

  // Places the pieces of `queue` from the front, in order, at random non-overlapping poses inside
  // `region` (clear of every body already in the system by `clearance`), each with `attempts` random
  // tries; stops at the first piece that finds no room and leaves it and the rest in the queue.
  PlacementReport place(std::vector<PieceDraw>& queue, const FillRegion& region, std::mt19937_64& rng,
                        int attempts = 1000, double clearance = 0.0,
                        const dem::Vec3& velocity = dem::Vec3::Zero());

  // Number of distinct templates made so far.
  std::size_t template_count() const { return templates_.size(); }
  // Mean members per piece over the pieces drawn so far.
  double mean_members_per_piece() const;

 private:
  struct Occupant {
    dem::Vec3 a, b;  // capsule segment end points, world
    double radius;
  };
  int template_for(const dem::StemSample& s);
  std::vector<Occupant> occupants() const;

  dem::System& system_;
  const ParticleModel& model_;
  int material_;
  dem::DiameterClasses classes_;
  bool varies_diameter_;
  std::map<std::pair<std::size_t, std::size_t>, int> templates_;  // (length class, diameter class) -> id
  std::map<int, Capsule> capsules_;                               // template id -> bounding capsule
  std::size_t drawn_ = 0, drawn_members_ = 0;
};

}  // namespace demcal::experiments
