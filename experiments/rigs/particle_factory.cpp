#include "experiments/rigs/particle_factory.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace demcal::experiments {

using dem::Quat;
using dem::Vec3;

double unit_uniform(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

Quat random_orientation(std::mt19937_64& rng) {
  const double u1 = unit_uniform(rng), u2 = unit_uniform(rng), u3 = unit_uniform(rng);
  const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1);
  const double t2 = 2.0 * dem::kPi * u2, t3 = 2.0 * dem::kPi * u3;
  return Quat(b * std::cos(t3), a * std::sin(t2), a * std::cos(t2), b * std::sin(t3)).normalized();
}

FillRegion FillRegion::cylinder(const Vec3& base_centre, double radius, double height) {
  if (!(radius > 0) || !(height > 0))
    throw std::invalid_argument("FillRegion::cylinder: radius and height must be positive, got radius " +
                                std::to_string(radius) + " m, height " + std::to_string(height) + " m");
  FillRegion r;
  r.is_cylinder_ = true;
  r.lo_ = base_centre;
  r.hi_ = base_centre + Vec3(0, 0, height);
  r.radius_ = radius;
  return r;
}

FillRegion FillRegion::box(const Vec3& lo, const Vec3& hi) {
  if (!((hi - lo).minCoeff() > 0))
    throw std::invalid_argument("FillRegion::box: hi must exceed lo in every coordinate");
  FillRegion r;
  r.is_cylinder_ = false;
  r.lo_ = lo;
  r.hi_ = hi;
  return r;
}

bool FillRegion::holds_ball(const Vec3& c, double radius) const {
  if (c.z() - radius < lo_.z() || c.z() + radius > hi_.z()) return false;
  if (is_cylinder_) {
    const double dx = c.x() - lo_.x(), dy = c.y() - lo_.y();
    return std::sqrt(dx * dx + dy * dy) + radius <= radius_;
  }
  return c.x() - radius >= lo_.x() && c.x() + radius <= hi_.x() && c.y() - radius >= lo_.y() &&
         c.y() + radius <= hi_.y();
}

Vec3 FillRegion::sample(std::mt19937_64& rng) const {
  if (is_cylinder_) {
    // Uniform over the disc: radius from the square root of a uniform draw.
    const double rho = radius_ * std::sqrt(unit_uniform(rng));
    const double phi = 2.0 * dem::kPi * unit_uniform(rng);
    const double z = lo_.z() + (hi_.z() - lo_.z()) * unit_uniform(rng);
    return Vec3(lo_.x() + rho * std::cos(phi), lo_.y() + rho * std::sin(phi), z);
  }
  const double x = unit_uniform(rng), y = unit_uniform(rng), z = unit_uniform(rng);
  return lo_ + (hi_ - lo_).cwiseProduct(Vec3(x, y, z));
}

double FillRegion::volume() const {
  if (is_cylinder_) return dem::kPi * radius_ * radius_ * (hi_.z() - lo_.z());
  return (hi_ - lo_).prod();
}

Capsule bounding_capsule(const dem::ClumpTemplate& t) {
  Capsule c;
  for (const dem::MemberSphere& m : t.members) {
    c.half_length = std::max(c.half_length, std::abs(m.offset.z()));
    c.radius = std::max(c.radius, std::hypot(m.offset.x(), m.offset.y()) + m.radius);
  }
  return c;
}

double segment_distance(const Vec3& p0, const Vec3& p1, const Vec3& q0, const Vec3& q1) {
  // Closest points of two segments by clamping the line parameters (Ericson, Real-Time Collision
  // Detection, 5.1.9), with the degenerate cases of zero-length segments.
  const Vec3 d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  constexpr double kTiny = 1e-30;
  double s = 0, t = 0;
  if (a <= kTiny && e <= kTiny) return r.norm();
  if (a <= kTiny) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= kTiny) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      s = denom > kTiny ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0) {
        t = 0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1) {
        t = 1;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  return ((p0 + s * d1) - (q0 + t * d2)).norm();
}

ParticleFactory::ParticleFactory(dem::System& system, const ParticleModel& model, int material,
                                 int diameter_classes)
    : system_(system),
      model_(model),
      material_(material),
      classes_(dem::diameter_classes(model.population, std::max(1, diameter_classes))),
      varies_diameter_(model.population.diameter_cv > 0) {}

int ParticleFactory::template_for(const dem::StemSample& s) {
  const std::size_t dclass = varies_diameter_ ? classes_.class_of(s.diameter) : 0;
  const auto key = std::make_pair(s.length_class, dclass);
  const auto it = templates_.find(key);
  if (it != templates_.end()) return it->second;
  const double diameter = varies_diameter_ ? classes_.representatives[dclass] : s.diameter;
  const double density = system_.materials()[material_].density;
  const int id = system_.add_template(model_.stem(diameter, s.length, density));
  templates_.emplace(key, id);
  return id;
}

PieceDraw ParticleFactory::draw(std::mt19937_64& rng) {
  PieceDraw d;
  d.sample = dem::sample_stem(model_.population, rng);
  d.template_id = template_for(d.sample);
  const dem::ClumpTemplate& t = system_.body_template(d.template_id);
  d.mass = t.mass;
  ++drawn_;
  drawn_members_ += t.members.size();
  return d;
}

std::vector<PieceDraw> ParticleFactory::draw_count(std::size_t count, std::mt19937_64& rng) {
  std::vector<PieceDraw> out;
  out.reserve(count);
  for (std::size_t i = 0; i < count; ++i) out.push_back(draw(rng));
  return out;
}

std::vector<PieceDraw> ParticleFactory::draw_mass(double mass, std::mt19937_64& rng) {
  if (!(mass > 0)) throw std::invalid_argument("ParticleFactory::draw_mass: mass must be positive");
  std::vector<PieceDraw> out;
  double total = 0;
  while (total < mass) {
    out.push_back(draw(rng));
    total += out.back().mass;
  }
  return out;
}

double ParticleFactory::mean_members_per_piece() const {
  return drawn_ > 0 ? static_cast<double>(drawn_members_) / static_cast<double>(drawn_) : 0.0;
}

std::vector<ParticleFactory::Occupant> ParticleFactory::occupants() const {
  std::map<int, Capsule> capsules = capsules_;
  std::vector<Occupant> out;
  out.reserve(system_.num_bodies());
  for (int i = 0; i < system_.num_bodies(); ++i) {
    const int tid = system_.template_of(i);
    auto it = capsules.find(tid);
    if (it == capsules.end()) it = capsules.emplace(tid, bounding_capsule(system_.body_template(tid))).first;
    const Vec3 axis = system_.orientation(i) * Vec3(0, 0, it->second.half_length);
    out.push_back({system_.position(i) - axis, system_.position(i) + axis, it->second.radius});
  }
  return out;
}

PlacementReport ParticleFactory::place(std::vector<PieceDraw>& queue, const FillRegion& region,
                                       std::mt19937_64& rng, int attempts, double clearance,
                                       const Vec3& velocity) {
  if (attempts < 1) throw std::invalid_argument("ParticleFactory::place: attempts must be at least 1");
  PlacementReport report;
  std::vector<Occupant> taken = occupants();
  std::size_t next = 0;
  for (; next < queue.size(); ++next) {
    const PieceDraw& piece = queue[next];
    auto cap = capsules_.find(piece.template_id);
    if (cap == capsules_.end())
      cap = capsules_.emplace(piece.template_id, bounding_capsule(system_.body_template(piece.template_id)))
                .first;
    const Capsule c = cap->second;
    bool placed = false;
    for (int k = 0; k < attempts && !placed; ++k) {
      const Vec3 centre = region.sample(rng);
      const Quat q = random_orientation(rng);
      const Vec3 axis = q * Vec3(0, 0, c.half_length);
      const Vec3 a = centre - axis, b = centre + axis;
      // The capsule is the hull of its two end balls, so it lies in a convex region iff both do.
      if (!region.holds_ball(a, c.radius) || !region.holds_ball(b, c.radius)) {
        ++report.rejected_draws;
        continue;
      }
      bool free = true;
      for (const Occupant& o : taken) {
        const double reach = c.radius + o.radius + clearance;
        const Vec3 mid = 0.5 * (o.a + o.b);
        const double bound = c.half_length + 0.5 * (o.b - o.a).norm() + reach;
        if ((mid - centre).squaredNorm() >= bound * bound) continue;
        if (segment_distance(a, b, o.a, o.b) < reach) {
          free = false;
          break;
        }
      }
      if (!free) {
        ++report.rejected_draws;
        continue;
      }
      report.bodies.push_back(system_.add_body(piece.template_id, material_, centre, q, velocity));
      taken.push_back({a, b, c.radius});
      placed = true;
    }
    if (!placed) break;
  }
  report.placed = next;
  queue.erase(queue.begin(), queue.begin() + static_cast<std::ptrdiff_t>(next));
  return report;
}

}  // namespace demcal::experiments
