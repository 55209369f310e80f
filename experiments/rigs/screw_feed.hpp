#pragma once
// The screw conveyor's feed: keeps the inlet section (the first pitch, x in [x_min, x_max] of the
// tube) filled to a target mass of stem by dropping new pieces into its upper part, like material
// falling through the feed port onto the bed. Optionally, during a start-up window it also tops the
// whole tube up to the same fill (the prefill), so a run starts near the conveying state instead of
// spending its first seconds carrying the first pieces to the outlet.
//
// Pieces come from the repose rig's ParticleFactory (same population, templates and random
// transforms); placement is done here because the region is a tube crossed by a turning blade:
// a piece's bounding capsule must lie inside the tube and clear of every other body, and each of its
// member spheres clear of the auger mesh. Random placement of elongated pieces jams at a low solid
// fraction (under 10 % here), which is why the fill is reached over several top-ups while the pieces
// already placed fall onto the bed. Inlet top-ups are rate-limited (at most max_pieces_per_feed per
// interval, and optionally a mass-rate cap that starves the screw instead of flooding it).
#include <cstddef>
#include <map>
#include <random>
#include <vector>

#include "dem/system.hpp"
#include "experiments/rigs/particle_factory.hpp"

namespace demcal::experiments {

struct ScrewFeedSettings {
  double x_min = 0, x_max = 0.08;  // inlet section along the tube axis (world x), m
  double tube_radius = 0.043;      // m; the tube axis is the world x axis
  double z_min = 0.0;              // lowest height of an inlet piece's centre over the axis, m
  double target_mass = 0;          // kg of stem in the inlet section the feed tops up to
  double interval = 0.05;          // s of simulated time between top-ups
  int max_pieces_per_feed = 20;
  double rate_cap = 0;        // kg/s; > 0: mass fed by time t never exceeds rate_cap * t (+1 piece)
  int attempts = 200;         // random poses tried per piece
  double clearance = 0.0005;  // smallest gap to walls and bodies at placement, m
  // Prefill: while time < prefill_until, each top-up first fills x in [x_min, tube_end] (the whole
  // section, below the axis too, no rate limit) up to prefill_mass kg.
  double tube_end = 0.24;    // m
  double prefill_mass = 0;   // kg
  double prefill_until = 0;  // s
};

struct FeedReport {
  int placed = 0;
  double mass = 0;           // kg placed
  bool out_of_room = false;  // an inlet piece found no free pose in `attempts` tries
};

class ScrewFeeder {
 public:
  // Pieces are added with the stem `material`. `auger_wall` is checked member by member; the tube and
  // the end plate bound the region. Throws std::invalid_argument naming a bad setting.
  ScrewFeeder(dem::System& system, ParticleFactory& factory, int material, int auger_wall,
              ScrewFeedSettings settings);

  // Tops up if an interval has passed since the last top-up (the first call always does).
  FeedReport feed(std::mt19937_64& rng);

  // Mass of the pieces whose centre lies in the inlet section, kg.
  double inlet_mass() const { return mass_between(s_.x_min, s_.x_max); }
  // Mass of the pieces whose centre lies in [x_min, tube_end), kg.
  double tube_mass() const { return mass_between(s_.x_min, s_.tube_end); }
  double mass_fed() const { return mass_fed_; }
  double prefill_mass_fed() const { return prefill_fed_; }
  // Tube mass after the last prefill top-up, kg.
  double prefill_reached() const { return prefill_reached_; }
  std::size_t pieces_fed() const { return pieces_fed_; }
  std::size_t members_fed() const { return members_fed_; }
  const ScrewFeedSettings& settings() const { return s_; }

 private:
  struct Region {
    double x_max, z_min;
  };
  struct Occupant {
    dem::Vec3 a, b;  // capsule segment ends, world
    double radius;
  };
  double mass_between(double x0, double x1) const;
  const Capsule& capsule_of(int template_id);
  std::vector<Occupant> occupants_below(double x_max);
  bool inside_tube(const dem::Vec3& a, const dem::Vec3& b, double radius, double x_max) const;
  bool clear_of_auger(const dem::ClumpTemplate& t, const dem::Vec3& centre, const dem::Quat& q) const;
  bool try_place(const PieceDraw& piece, const Region& region, std::vector<Occupant>& taken,
                 std::mt19937_64& rng);
  // Places pieces in `region` until `wanted` kg, `max_pieces` pieces, or a piece finds no room.
  FeedReport fill(const Region& region, double wanted, int max_pieces, std::mt19937_64& rng);

  dem::System& system_;
  ParticleFactory& factory_;
  int material_;
  int auger_;
  ScrewFeedSettings s_;
  std::vector<PieceDraw> queue_;  // drawn, not yet placed: kept so the random sequence does not depend
                                  // on when room becomes free
  std::map<int, Capsule> capsules_;
  double next_feed_ = 0;
  bool fed_once_ = false;
  double mass_fed_ = 0, prefill_fed_ = 0, prefill_reached_ = 0;
  std::size_t pieces_fed_ = 0, members_fed_ = 0;
};

}  // namespace demcal::experiments
