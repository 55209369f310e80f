#pragma once
// Particle models of a chopped stem piece (a solid cylinder, axis = body z, centre at the origin) at
// resolutions from the reference study's fine skin-and-core model down to a short chain of spheres,
// and the population of piece sizes (lengths, diameters) a heap is filled from.
//
// Shell layout: a skin of equal spheres whose centres lie on the surface of revolution S at depth r_skin
// below the cylinder surface (the "centre surface"), in rings spaced at most skin_spacing * d_skin apart
// along the profile and around each ring, so the skin's outer envelope is tangent to the cylinder's
// side and, with flat ends, to both end planes (a piece standing on its end rests on a flat disc of
// spheres). Without flat ends the ends are hemispherical domes of skin spheres (a spherocylinder).
// Core: a hexagonal close packing of core spheres inside the skin, clear of it.
//
// Mass and inertia are always those of the TRUE solid cylinder (diameter, length, density), never of
// the spheres: the spheres only carry the contact geometry.
//
// Core spheres that a probe sphere of radius probe_radius can never touch from outside are omitted by
// default (CoreFill::unshadowed): the largest distance D from any point of S to its nearest skin centre
// is bounded from the ring geometry; if D <= r_skin + probe the probe's centre can never cross S, and
// then a core sphere whose surface lies at least D - r_skin inside S can never be reached. With the
// default touching skin (skin_spacing 1) every preset's skin is closed in that sense, so the default
// models have no core at all; CoreFill::all keeps the core anyway (e.g. to reproduce the study's model).
// The argument treats bodies as rigid: contact overlaps must stay small against r_skin, and sharp mesh
// edges are probes of radius ~0 (set probe_radius for them).
//
// Members per preset (d = 7 mm; default CoreFill::unshadowed, under which every preset's core is
// shadowed and omitted; the bracket gives the core spheres CoreFill::all would add):
//   resolution  sphere diameters             L = 10 mm      L = 15 mm      L = 20 mm
//   paper       0.3 mm skin, 1 mm core       3198 (+317)    4334 (+495)    5541 (+665)
//   fine        1.0 mm skin                   230 (+143)     325 (+229)     420 (+329)
//   medium      2.0 mm skin                    54 (+33)       78 (+67)       94 (+93)
//   coarse      2.5 mm skin, 6 per ring        26 (+3)        38 (+5)        50 (+9)
//   chain       7.0 mm, spacing <= d/2          2              4              5
#include <cstddef>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include "dem/clump_template.hpp"

namespace demcal::dem {

enum class StemLayout {
  shell,  // skin rings (+ optional core)
  chain,  // spheres of the stem's own diameter on the axis, overlapping; rounded ends
};

enum class CoreFill {
  none,        // skin only
  unshadowed,  // only core spheres a probe could reach through holes in the skin
  all,         // every core sphere that fits clear of the skin
};

enum class StemResolution { paper, fine, medium, coarse, chain };

struct StemModelSpec {
  std::string name;  // template name; empty: derived from layout and sizes
  double diameter = 7.0e-3;
  double length = 10.0e-3;
  double density = 615.0;
  StemLayout layout = StemLayout::shell;

  // shell layout
  double skin_sphere_diameter = 0.3e-3;
  double skin_spacing = 1.0;     // largest centre distance of skin neighbours / skin sphere diameter
  int min_spheres_per_ring = 6;  // keeps coarse cross-sections round enough to roll
  // Ring k turned by frac(k * 0.618...) of a step: neighbours stay nearly half a step apart (as with
  // stagger_rings) and the phases of all rings spread evenly over one step, so that the lowest skin
  // points trace a nearly round envelope and the piece rolls without bumping from ring polygon to
  // ring polygon. Overrides stagger_rings.
  bool spread_ring_phases = true;
  bool stagger_rings = true;  // alternate rings turned by half a step: smaller holes, smoother rolling
  bool flat_ends = true;      // false: hemispherical ends (needs length >= diameter)
  double core_sphere_diameter = 1.0e-3;
  CoreFill core = CoreFill::unshadowed;
  double probe_radius = 0.0;  // smallest radius of anything that touches the stem; 0: the skin radius

  // chain layout
  double chain_spacing = 0.5;  // largest centre distance / diameter
};

// Parses "paper", "fine", "medium", "coarse", "chain"; throws std::invalid_argument naming the input.
StemResolution parse_stem_resolution(std::string_view name);
std::string_view to_string(StemResolution resolution);
std::vector<std::string_view> stem_resolution_names();

// The spec of a named resolution for a piece of the given size (preset sphere sizes are absolute:
// paper 0.3 mm skin + 1 mm core, fine 1 mm, medium 2 mm, coarse 2.5 mm skin; chain at spacing d/2).
StemModelSpec stem_preset(StemResolution resolution, double diameter, double length, double density = 615.0);

struct StemModel {
  ClumpTemplate clump;  // skin members first (profile order), then core members
  std::size_t skin_members = 0;
  std::size_t core_members = 0;
  std::size_t core_omitted_as_shadowed = 0;
  // Upper bound of the distance from any point of the centre surface S to its nearest skin centre, m
  // (shell layout; 0 for a chain). A probe of radius p cannot pass the skin if skin_gap <= r_skin + p.
  double skin_gap = 0.0;
};

// Throws std::invalid_argument naming the offending StemModelSpec field.
StemModel build_stem(const StemModelSpec& spec);
ClumpTemplate make_stem(const StemModelSpec& spec);

// ---- population of piece sizes -------------------------------------------------------------------

struct StemPopulation {
  std::vector<double> lengths{0.010, 0.015, 0.020};  // m
  std::vector<double> weights{1.0, 1.0, 1.0};        // relative shares by number; empty: equal shares
  double diameter_mean = 7.0e-3;                     // m
  double diameter_cv = 0.0;                          // normal, truncated at +-3 sigma; 0: always the mean
};

struct StemSample {
  double length = 0.0;
  double diameter = 0.0;
  std::size_t length_class = 0;  // index into StemPopulation::lengths
};

// Draws with its own transforms of the raw 64-bit stream (not std:: distributions), so a seed gives
// the same pieces with every standard library.
StemSample sample_stem(const StemPopulation& population, std::mt19937_64& rng);

// Equal-probability classes of the truncated diameter distribution, each represented by its
// conditional mean (so the mean diameter is preserved), so that pieces can share templates.
struct DiameterClasses {
  std::vector<double> edges;            // count - 1 interior class boundaries, ascending, m
  std::vector<double> representatives;  // one diameter per class, m

  std::size_t class_of(double diameter) const;
  double quantize(double diameter) const { return representatives[class_of(diameter)]; }
};

DiameterClasses diameter_classes(const StemPopulation& population, int count = 3);

}  // namespace demcal::dem
