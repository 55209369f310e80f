#include "dem/stem_model.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "dem/mass_properties.hpp"

namespace demcal::dem {

namespace {

// A point of the centre-surface profile in the meridian half-plane: distance from the axis, height.
struct ProfilePoint {
  double radius;
  double z;
};

[[noreturn]] void bad_field(const std::string& field, const std::string& expected, double got) {
  std::ostringstream msg;
  msg << "StemModelSpec." << field << " must be " << expected << " (got " << got << ")";
  throw std::invalid_argument(msg.str());
}

void check_spec(const StemModelSpec& s) {
  if (!(s.diameter > 0.0) || !std::isfinite(s.diameter)) bad_field("diameter", "positive", s.diameter);
  if (!(s.length > 0.0) || !std::isfinite(s.length)) bad_field("length", "positive", s.length);
  if (!(s.density > 0.0) || !std::isfinite(s.density)) bad_field("density", "positive", s.density);
  if (s.layout == StemLayout::chain) {
    if (!(s.chain_spacing > 0.0 && s.chain_spacing <= 1.0))
      bad_field("chain_spacing", "in (0, 1] so that the chain spheres touch or overlap", s.chain_spacing);
    if (s.length < s.diameter) bad_field("length", "at least the diameter for the chain layout", s.length);
    if (s.flat_ends) bad_field("flat_ends", "false for the chain layout (its ends are rounded)", 1.0);
    return;
  }
  if (!(s.skin_sphere_diameter > 0.0 && s.skin_sphere_diameter < s.diameter))
    bad_field("skin_sphere_diameter", "positive and smaller than the diameter", s.skin_sphere_diameter);
  if (!(s.skin_spacing > 0.0) || !std::isfinite(s.skin_spacing))
    bad_field("skin_spacing", "positive", s.skin_spacing);
  if (s.min_spheres_per_ring < 1) bad_field("min_spheres_per_ring", "at least 1", s.min_spheres_per_ring);
  if (s.flat_ends && !(s.length > s.skin_sphere_diameter))
    bad_field("length", "larger than skin_sphere_diameter", s.length);
  if (!s.flat_ends && s.length < s.diameter)
    bad_field("length", "at least the diameter for rounded (flat_ends = false) ends", s.length);
  if (s.core != CoreFill::none && !(s.core_sphere_diameter > 0.0))
    bad_field("core_sphere_diameter", "positive", s.core_sphere_diameter);
  if (!(s.probe_radius >= 0.0)) bad_field("probe_radius", "zero (skin radius) or positive", s.probe_radius);
}

// Splits each leg of the profile into equal pieces no longer than `step`, shared ends kept once.
class ProfileSampler {
 public:
  explicit ProfileSampler(double step) : step_(step) {}

  void line(ProfilePoint a, ProfilePoint b) {
    const double len = std::hypot(b.radius - a.radius, b.z - a.z);
    const int n = pieces(len);
    start(a);
    for (int k = 1; k <= n; ++k) {
      const double t = static_cast<double>(k) / n;
      points_.push_back({a.radius + t * (b.radius - a.radius), a.z + t * (b.z - a.z)});
    }
  }

  // Arc about (0, centre_z); the chord between samples is shorter than the arc piece.
  void arc(double centre_z, double radius, double angle_from, double angle_to) {
    const int n = pieces(radius * std::abs(angle_to - angle_from));
    start({radius * std::cos(angle_from), centre_z + radius * std::sin(angle_from)});
    for (int k = 1; k <= n; ++k) {
      const double a = angle_from + (angle_to - angle_from) * static_cast<double>(k) / n;
      points_.push_back({radius * std::cos(a), centre_z + radius * std::sin(a)});
    }
  }

  std::vector<ProfilePoint> take() { return std::move(points_); }

 private:
  int pieces(double len) const { return static_cast<int>(std::ceil(len / step_ - 1e-9)); }
  void start(ProfilePoint p) {
    if (points_.empty()) points_.push_back(p);
  }

  double step_;
  std::vector<ProfilePoint> points_;
};

// From the axis at the bottom, along the side, back to the axis at the top.
std::vector<ProfilePoint> skin_profile(const StemModelSpec& s) {
  const double r = s.skin_sphere_diameter / 2.0;
  const double rho = s.diameter / 2.0 - r;
  ProfileSampler sampler(s.skin_spacing * s.skin_sphere_diameter);
  if (s.flat_ends) {
    const double h = s.length / 2.0 - r;
    sampler.line({0.0, -h}, {rho, -h});
    sampler.line({rho, -h}, {rho, h});
    sampler.line({rho, h}, {0.0, h});
  } else {
    const double zc = s.length / 2.0 - s.diameter / 2.0;  // dome centres
    sampler.arc(-zc, rho, -kPi / 2.0, 0.0);
    sampler.line({rho, -zc}, {rho, zc});
    sampler.arc(zc, rho, 0.0, kPi / 2.0);
  }
  return sampler.take();
}

int spheres_in_ring(double ring_radius, double step, double stem_radius, int min_count) {
  if (ring_radius <= 1e-12 * stem_radius) return 1;
  const double half_angle = std::asin(std::min(1.0, step / (2.0 * ring_radius)));
  const int n = static_cast<int>(std::ceil(kPi / half_angle - 1e-9));
  return std::max(n, min_count);
}

// A point X of the strip of S between rings k and k+1 (fraction u of the way, at distance q(u) from the
// axis) lies within f_k(u) of a ring-k centre and f_{k+1}(u) of a ring-(k+1) centre, where
//   f_k^2 = u^2 d^2 + 4 q(u) a_k sin^2(pi / 2 n_k),  f_{k+1}^2 = (1 - u)^2 d^2 + 4 q(u) a_{k+1} sin^2(pi / 2
//   n_{k+1})
// (a_j ring radius, n_j its sphere count, d the ring distance along the profile, the angle to the
// nearest centre being at most pi / n_j). Both are convex in u and differ by a linear function, so the
// largest min(f_k, f_{k+1}) over [0, 1] is at u = 0, u = 1 or where they cross: an exact bound.
double strip_gap(double a0, int n0, double a1, int n1, double d) {
  auto ring_term = [](double a, int n) {
    if (n <= 1) return 0.0;
    const double s = std::sin(kPi / (2.0 * n));
    return 4.0 * a * s * s;
  };
  const double g0 = ring_term(a0, n0), g1 = ring_term(a1, n1);
  auto q = [&](double u) { return a0 + u * (a1 - a0); };
  auto f0 = [&](double u) { return u * u * d * d + q(u) * g0; };
  auto f1 = [&](double u) { return (1.0 - u) * (1.0 - u) * d * d + q(u) * g1; };
  auto lower = [&](double u) { return std::min(f0(u), f1(u)); };
  double best = std::max(lower(0.0), lower(1.0));
  // f0 - f1 = (2u - 1) d^2 + q(u) (g0 - g1) = c0 + c1 u
  const double c0 = -d * d + a0 * (g0 - g1), c1 = 2.0 * d * d + (a1 - a0) * (g0 - g1);
  if (c1 != 0.0) {
    const double u = -c0 / c1;
    if (u > 0.0 && u < 1.0) best = std::max(best, lower(u));
  }
  return std::sqrt(std::max(best, 0.0));
}

// Distance in the meridian half-plane from (t, z) to the profile polyline, i.e. to the surface S.
double distance_to_profile(const std::vector<ProfilePoint>& p, double t, double z) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k + 1 < p.size(); ++k) {
    const double ex = p[k + 1].radius - p[k].radius, ez = p[k + 1].z - p[k].z;
    const double len2 = ex * ex + ez * ez;
    double u = len2 > 0.0 ? ((t - p[k].radius) * ex + (z - p[k].z) * ez) / len2 : 0.0;
    u = std::clamp(u, 0.0, 1.0);
    best = std::min(best, std::hypot(t - p[k].radius - u * ex, z - p[k].z - u * ez));
  }
  return best;
}

// The profile with the axis closes a convex polygon, traversed counter-clockwise in (t, z).
bool inside_profile(const std::vector<ProfilePoint>& p, double t, double z) {
  for (std::size_t k = 0; k + 1 < p.size(); ++k) {
    const double ex = p[k + 1].radius - p[k].radius, ez = p[k + 1].z - p[k].z;
    if (ex * (z - p[k].z) - ez * (t - p[k].radius) < 0.0) return false;
  }
  return t >= 0.0;
}

// Hexagonal close packing of touching spheres, layers along z, centred on the axis.
std::vector<Vec3> hcp_candidates(double rc, double radial_limit, double z_limit) {
  std::vector<Vec3> out;
  if (radial_limit < 0.0 || z_limit < 0.0) return out;
  const double layer_pitch = 2.0 * rc * std::sqrt(2.0 / 3.0);
  const int layers = static_cast<int>(std::floor(z_limit / layer_pitch + 1e-9));
  const int span = static_cast<int>(std::ceil(radial_limit / rc)) + 2;
  for (int k = -layers; k <= layers; ++k) {
    const bool shifted = (k % 2) != 0;
    const double ox = shifted ? rc : 0.0, oy = shifted ? rc / std::sqrt(3.0) : 0.0;
    for (int j = -span; j <= span; ++j)
      for (int i = -span; i <= span; ++i) {
        const double x = ox + 2.0 * rc * i + rc * j, y = oy + std::sqrt(3.0) * rc * j;
        if (std::hypot(x, y) <= radial_limit + 1e-12 * rc) out.emplace_back(x, y, k * layer_pitch);
      }
  }
  return out;
}

void build_shell(const StemModelSpec& s, StemModel& model) {
  const double r = s.skin_sphere_diameter / 2.0;
  const double stem_radius = s.diameter / 2.0;
  const double step = s.skin_spacing * s.skin_sphere_diameter;
  const std::vector<ProfilePoint> profile = skin_profile(s);

  std::vector<int> counts(profile.size());
  for (std::size_t k = 0; k < profile.size(); ++k) {
    counts[k] = spheres_in_ring(profile[k].radius, step, stem_radius, s.min_spheres_per_ring);
    constexpr double kGoldenFraction = 0.6180339887498949;
    double phase = (s.stagger_rings && k % 2 == 1) ? kPi / counts[k] : 0.0;
    if (s.spread_ring_phases) {
      const double f = static_cast<double>(k) * kGoldenFraction;
      phase = 2.0 * kPi / counts[k] * (f - std::floor(f));
    }
    for (int i = 0; i < counts[k]; ++i) {
      const double a = phase + 2.0 * kPi * i / counts[k];
      const double t = counts[k] == 1 ? 0.0 : profile[k].radius;
      model.clump.members.push_back({Vec3(t * std::cos(a), t * std::sin(a), profile[k].z), r});
    }
  }
  model.skin_members = model.clump.members.size();

  double gap = 0.0;
  for (std::size_t k = 0; k + 1 < profile.size(); ++k) {
    const double d = std::hypot(profile[k + 1].radius - profile[k].radius, profile[k + 1].z - profile[k].z);
    gap = std::max(gap, strip_gap(profile[k].radius, counts[k], profile[k + 1].radius, counts[k + 1], d));
  }
  model.skin_gap = gap;

  if (s.core == CoreFill::none) return;
  const double rc = s.core_sphere_diameter / 2.0;
  const double probe = s.probe_radius > 0.0 ? s.probe_radius : r;
  const bool skin_closed = gap <= r + probe;
  const double reach_depth = gap - r;  // how far inside S a probe can touch when the skin is closed
  const double radial_limit = stem_radius - 2.0 * r - rc;
  const double z_limit = s.length / 2.0 - 2.0 * r - rc;
  for (const Vec3& c : hcp_candidates(rc, radial_limit, z_limit)) {
    const double t = std::hypot(c.x(), c.y());
    if (!inside_profile(profile, t, c.z())) continue;
    const double depth = distance_to_profile(profile, t, c.z()) - rc;  // gap between core surface and S
    if (depth < r - 1e-12 * r) continue;                               // would overlap the skin
    if (s.core == CoreFill::unshadowed && skin_closed && depth >= reach_depth) {
      ++model.core_omitted_as_shadowed;
      continue;
    }
    model.clump.members.push_back({c, rc});
    ++model.core_members;
  }
}

void build_chain(const StemModelSpec& s, StemModel& model) {
  const double radius = s.diameter / 2.0;
  const double span = s.length - s.diameter;  // between the end centres
  const int pieces = static_cast<int>(std::ceil(span / (s.chain_spacing * s.diameter) - 1e-9));
  if (pieces == 0) {
    model.clump.members.push_back({Vec3::Zero(), radius});
  } else {
    for (int k = 0; k <= pieces; ++k)
      model.clump.members.push_back({Vec3(0, 0, -span / 2.0 + span * k / pieces), radius});
  }
  model.skin_members = model.clump.members.size();
}

std::string default_name(const StemModelSpec& s) {
  std::ostringstream name;
  name << std::fixed << std::setprecision(2) << "stem-";
  if (s.layout == StemLayout::chain)
    name << "chain";
  else
    name << "skin" << s.skin_sphere_diameter * 1e3;
  name << "-d" << s.diameter * 1e3 << "-L" << s.length * 1e3;
  return name.str();
}

constexpr std::array<std::pair<StemResolution, std::string_view>, 5> kResolutionNames{{
    {StemResolution::paper, "paper"},
    {StemResolution::fine, "fine"},
    {StemResolution::medium, "medium"},
    {StemResolution::coarse, "coarse"},
    {StemResolution::chain, "chain"},
}};

}  // namespace

StemResolution parse_stem_resolution(std::string_view name) {
  for (const auto& [value, text] : kResolutionNames)
    if (text == name) return value;
  std::string expected;
  for (const auto& entry : kResolutionNames)
    expected += (expected.empty() ? "" : ", ") + std::string(entry.second);
  throw std::invalid_argument("unknown stem resolution '" + std::string(name) + "' (expected one of " +
                              expected + ")");
}

std::string_view to_string(StemResolution resolution) {
  for (const auto& [value, text] : kResolutionNames)
    if (value == resolution) return text;
  throw std::invalid_argument("to_string: invalid StemResolution value");
}

std::vector<std::string_view> stem_resolution_names() {
  std::vector<std::string_view> out;
  out.reserve(std::size(kResolutionNames));
  for (const auto& entry : kResolutionNames) out.push_back(entry.second);
  return out;
}

StemModelSpec stem_preset(StemResolution resolution, double diameter, double length, double density) {
  StemModelSpec s;
  s.diameter = diameter;
  s.length = length;
  s.density = density;
  switch (resolution) {
    case StemResolution::paper:
      s.skin_sphere_diameter = 0.3e-3;
      break;
    case StemResolution::fine:
      s.skin_sphere_diameter = 1.0e-3;
      break;
    case StemResolution::medium:
      s.skin_sphere_diameter = 2.0e-3;
      break;
    case StemResolution::coarse:
      s.skin_sphere_diameter = 2.5e-3;
      break;
    case StemResolution::chain:
      s.layout = StemLayout::chain;
      s.flat_ends = false;
      s.chain_spacing = 0.5;
      break;
  }
  std::ostringstream name;
  name << std::fixed << std::setprecision(2) << "stem-" << to_string(resolution) << "-d" << diameter * 1e3
       << "-L" << length * 1e3;
  s.name = name.str();
  return s;
}

StemModel build_stem(const StemModelSpec& spec) {
  check_spec(spec);
  StemModel model;
  if (spec.layout == StemLayout::chain)
    build_chain(spec, model);
  else
    build_shell(spec, model);

  const MassProperties cylinder = solid_cylinder(spec.diameter, spec.length, spec.density);
  model.clump.name = spec.name.empty() ? default_name(spec) : spec.name;
  model.clump.mass = cylinder.mass;
  model.clump.principal_inertia = cylinder.inertia.diagonal();
  model.clump.update_bounding_radius();
  return model;
}

ClumpTemplate make_stem(const StemModelSpec& spec) { return build_stem(spec).clump; }

// ---- population -----------------------------------------------------------------------------------

namespace {

void check_population(const StemPopulation& p) {
  if (p.lengths.empty()) throw std::invalid_argument("StemPopulation.lengths must not be empty");
  for (double l : p.lengths)
    if (!(l > 0.0) || !std::isfinite(l)) {
      std::ostringstream msg;
      msg << "StemPopulation.lengths must all be positive (got " << l << ")";
      throw std::invalid_argument(msg.str());
    }
  if (!p.weights.empty()) {
    if (p.weights.size() != p.lengths.size())
      throw std::invalid_argument("StemPopulation.weights must be empty or have one entry per length (got " +
                                  std::to_string(p.weights.size()) + " weights for " +
                                  std::to_string(p.lengths.size()) + " lengths)");
    double total = 0.0;
    for (double w : p.weights) {
      if (!(w >= 0.0) || !std::isfinite(w))
        throw std::invalid_argument("StemPopulation.weights must be non-negative and finite");
      total += w;
    }
    if (!(total > 0.0)) throw std::invalid_argument("StemPopulation.weights must not all be zero");
  }
  if (!(p.diameter_mean > 0.0) || !std::isfinite(p.diameter_mean)) {
    std::ostringstream msg;
    msg << "StemPopulation.diameter_mean must be positive (got " << p.diameter_mean << ")";
    throw std::invalid_argument(msg.str());
  }
  if (!(p.diameter_cv >= 0.0 && p.diameter_cv < 1.0 / 3.0)) {
    std::ostringstream msg;
    msg << "StemPopulation.diameter_cv must be in [0, 1/3) so that diameters stay positive at -3 sigma (got "
        << p.diameter_cv << ")";
    throw std::invalid_argument(msg.str());
  }
}

// Uniform in the open interval (0, 1) from the top 53 bits.
double open_unit(std::mt19937_64& rng) {
  return (static_cast<double>(rng() >> 11) + 0.5) * (1.0 / 9007199254740992.0);
}

double standard_normal_cdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }
double standard_normal_pdf(double x) { return std::exp(-0.5 * x * x) / std::sqrt(2.0 * kPi); }

constexpr double kTruncation = 3.0;  // sigma

}  // namespace

StemSample sample_stem(const StemPopulation& population, std::mt19937_64& rng) {
  check_population(population);
  StemSample out;
  const std::size_t n = population.lengths.size();
  if (n > 1) {
    double total = 0.0;
    for (std::size_t k = 0; k < n; ++k) total += population.weights.empty() ? 1.0 : population.weights[k];
    const double target = open_unit(rng) * total;
    double cumulative = 0.0;
    out.length_class = n - 1;
    for (std::size_t k = 0; k < n; ++k) {
      cumulative += population.weights.empty() ? 1.0 : population.weights[k];
      if (target < cumulative) {
        out.length_class = k;
        break;
      }
    }
  }
  out.length = population.lengths[out.length_class];

  out.diameter = population.diameter_mean;
  if (population.diameter_cv > 0.0) {
    double z = 0.0;
    do {  // Box-Muller, rejecting the 0.27 % beyond the truncation
      z = std::sqrt(-2.0 * std::log(open_unit(rng))) * std::cos(2.0 * kPi * open_unit(rng));
    } while (std::abs(z) > kTruncation);
    out.diameter += population.diameter_cv * population.diameter_mean * z;
  }
  return out;
}

std::size_t DiameterClasses::class_of(double diameter) const {
  return static_cast<std::size_t>(std::upper_bound(edges.begin(), edges.end(), diameter) - edges.begin());
}

DiameterClasses diameter_classes(const StemPopulation& population, int count) {
  check_population(population);
  if (count < 1)
    throw std::invalid_argument("diameter_classes: count must be at least 1 (got " + std::to_string(count) +
                                ")");
  const double mu = population.diameter_mean, sigma = population.diameter_cv * population.diameter_mean;
  const double f_low = standard_normal_cdf(-kTruncation), f_span = standard_normal_cdf(kTruncation) - f_low;

  // Class boundaries in standard units at equal probability of the truncated normal, by bisection.
  std::vector<double> z_edges{-kTruncation};
  for (int k = 1; k < count; ++k) {
    const double target = f_low + f_span * k / count;
    double lo = -kTruncation, hi = kTruncation;
    for (int it = 0; it < 200; ++it) {
      const double mid = 0.5 * (lo + hi);
      (standard_normal_cdf(mid) < target ? lo : hi) = mid;
    }
    z_edges.push_back(0.5 * (lo + hi));
  }
  z_edges.push_back(kTruncation);

  DiameterClasses out;
  for (int k = 0; k < count; ++k) {
    const double a = z_edges[k], b = z_edges[k + 1];
    if (k > 0) out.edges.push_back(mu + sigma * a);
    const double conditional =
        (standard_normal_pdf(a) - standard_normal_pdf(b)) / (standard_normal_cdf(b) - standard_normal_cdf(a));
    out.representatives.push_back(mu + sigma * conditional);
  }
  return out;
}

}  // namespace demcal::dem
