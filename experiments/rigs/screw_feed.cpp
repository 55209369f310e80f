#include "experiments/rigs/screw_feed.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace demcal::experiments {

using dem::Quat;
using dem::Vec3;

namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("ScrewFeeder: " + what);
}

}  // namespace

ScrewFeeder::ScrewFeeder(dem::System& system, ParticleFactory& factory, int material, int auger_wall,
                         ScrewFeedSettings settings)
    : system_(system), factory_(factory), material_(material), auger_(auger_wall), s_(settings) {
  require(s_.x_max > s_.x_min, "x_max must exceed x_min");
  require(s_.tube_radius > 0, "tube_radius must be positive");
  require(s_.z_min < s_.tube_radius, "z_min must lie below the top of the tube");
  require(s_.target_mass >= 0, "target_mass must be >= 0");
  require(s_.interval > 0, "interval must be positive");
  require(s_.max_pieces_per_feed >= 1, "max_pieces_per_feed must be >= 1");
  require(s_.rate_cap >= 0, "rate_cap must be >= 0");
  require(s_.attempts >= 1, "attempts must be >= 1");
  require(s_.clearance >= 0, "clearance must be >= 0");
  require(s_.tube_end >= s_.x_max, "tube_end must not be before x_max");
  require(s_.prefill_mass >= 0, "prefill_mass must be >= 0");
  require(auger_wall >= 0 && auger_wall < system.num_walls(), "auger_wall is not a wall of the system");
}

const Capsule& ScrewFeeder::capsule_of(int template_id) {
  auto it = capsules_.find(template_id);
  if (it == capsules_.end())
    it = capsules_.emplace(template_id, bounding_capsule(system_.body_template(template_id))).first;
  return it->second;
}

double ScrewFeeder::mass_between(double x0, double x1) const {
  double m = 0;
  for (int i = 0; i < system_.num_bodies(); ++i) {
    const double x = system_.position(i).x();
    if (x >= x0 && x < x1) m += system_.mass(i);
  }
  return m;
}

std::vector<ScrewFeeder::Occupant> ScrewFeeder::occupants_below(double x_max) {
  std::vector<Occupant> out;
  for (int i = 0; i < system_.num_bodies(); ++i) {
    const Capsule& c = capsule_of(system_.template_of(i));
    const Vec3 axis = system_.orientation(i) * Vec3(0, 0, c.half_length);
    const Vec3 a = system_.position(i) - axis, b = system_.position(i) + axis;
    // A new piece lies wholly inside [x_min, x_max], so bodies starting beyond x_max cannot touch it.
    if (std::min(a.x(), b.x()) - c.radius - s_.clearance >= x_max) continue;
    out.push_back({a, b, c.radius});
  }
  return out;
}

bool ScrewFeeder::inside_tube(const Vec3& a, const Vec3& b, double radius, double x_max) const {
  // The capsule is the hull of its end balls, and the section of tube is convex.
  for (const Vec3& p : {a, b}) {
    if (p.x() - radius < s_.x_min + s_.clearance || p.x() + radius > x_max) return false;
    if (std::hypot(p.y(), p.z()) + radius > s_.tube_radius - s_.clearance) return false;
  }
  return true;
}

bool ScrewFeeder::clear_of_auger(const dem::ClumpTemplate& t, const Vec3& centre, const Quat& q) const {
  const dem::Wall& auger = system_.wall(auger_);
  std::vector<dem::WallHit> hits;
  for (const dem::MemberSphere& m : t.members) {
    hits.clear();
    auger.geometry().query(auger.to_local(centre + q * m.offset), m.radius, s_.clearance, hits);
    if (!hits.empty()) return false;
  }
  return true;
}

bool ScrewFeeder::try_place(const PieceDraw& piece, const Region& region, std::vector<Occupant>& taken,
                            std::mt19937_64& rng) {
  const Capsule c = capsule_of(piece.template_id);
  const dem::ClumpTemplate& t = system_.body_template(piece.template_id);
  const double r = s_.tube_radius;
  for (int k = 0; k < s_.attempts; ++k) {
    const double ux = unit_uniform(rng), uy = unit_uniform(rng), uz = unit_uniform(rng);
    const Vec3 centre(s_.x_min + (region.x_max - s_.x_min) * ux, r * (2.0 * uy - 1.0),
                      region.z_min + (r - region.z_min) * uz);
    const Quat q = random_orientation(rng);
    const Vec3 axis = q * Vec3(0, 0, c.half_length);
    const Vec3 a = centre - axis, b = centre + axis;
    if (!inside_tube(a, b, c.radius, region.x_max)) continue;
    bool free = true;
    for (const Occupant& o : taken) {
      if (segment_distance(a, b, o.a, o.b) < c.radius + o.radius + s_.clearance) {
        free = false;
        break;
      }
    }
    if (!free || !clear_of_auger(t, centre, q)) continue;
    system_.add_body(piece.template_id, material_, centre, q);
    taken.push_back({a, b, c.radius});
    members_fed_ += t.members.size();
    return true;
  }
  return false;
}

FeedReport ScrewFeeder::fill(const Region& region, double wanted, int max_pieces, std::mt19937_64& rng) {
  FeedReport report;
  if (wanted <= 0) return report;
  std::vector<Occupant> taken = occupants_below(region.x_max);
  while (report.placed < max_pieces && report.mass < wanted) {
    if (queue_.empty()) queue_.push_back(factory_.draw(rng));
    const PieceDraw piece = queue_.front();
    if (!try_place(piece, region, taken, rng)) {
      report.out_of_room = true;
      break;
    }
    queue_.erase(queue_.begin());
    report.mass += piece.mass;
    ++report.placed;
  }
  mass_fed_ += report.mass;
  pieces_fed_ += static_cast<std::size_t>(report.placed);
  return report;
}

FeedReport ScrewFeeder::feed(std::mt19937_64& rng) {
  const double t = system_.time();
  if (fed_once_ && t < next_feed_ - 1e-12) return {};
  fed_once_ = true;
  next_feed_ = t + s_.interval;
  FeedReport prefill;
  if (t < s_.prefill_until && s_.prefill_mass > 0) {
    prefill = fill(Region{s_.tube_end, -s_.tube_radius}, s_.prefill_mass - tube_mass(),
                   std::numeric_limits<int>::max(), rng);
    prefill_fed_ += prefill.mass;
    prefill_reached_ = tube_mass();
  }
  double wanted = s_.target_mass - inlet_mass();
  // Feeding ahead by one interval keeps the mean rate at the cap from the first top-up on.
  if (s_.rate_cap > 0)
    wanted = std::min(wanted, s_.rate_cap * (t + s_.interval) - (mass_fed_ - prefill_fed_));
  FeedReport report = fill(Region{s_.x_max, s_.z_min}, wanted, s_.max_pieces_per_feed, rng);
  report.placed += prefill.placed;
  report.mass += prefill.mass;
  return report;
}

}  // namespace demcal::experiments
