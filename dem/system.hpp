#pragma once
// The DEM system: rigid bodies made of member spheres (a plain sphere is a body of one member), walls
// with prescribed motion, and the time-step loop. Bodies are stored as structure of arrays; member
// contacts are found with a cell list and a skin; contact forces are written per contact and gathered
// per body in a fixed order, so results do not depend on the thread count.
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "dem/clump_template.hpp"
#include "dem/contact_law.hpp"
#include "dem/grow_without_writing.hpp"
#include "dem/material.hpp"
#include "dem/restitution.hpp"
#include "dem/sphere_advance.hpp"
#include "dem/sphere_contact.hpp"
#include "dem/wall.hpp"

namespace demcal::dem {

enum class RollingModel { kNone, kConstantTorque, kElasticPlastic };

struct SystemSettings {
  Vec3 gravity{0, 0, -9.81};
  double timestep = 0;  // s; 0 = rayleigh_fraction * Rayleigh time of the smallest sphere
  double rayleigh_fraction = 0.2;
  double max_rayleigh_fraction = 0.5;  // larger steps are refused unless force_timestep
  bool force_timestep = false;
  double skin = 0;  // m; 0 = 0.5 * smallest member radius, at least 0.1 mm... see skin()
  RollingModel rolling = RollingModel::kConstantTorque;
  RollingArm rolling_arm = RollingArm::kAcrossSpin;
  RestitutionModel restitution_model = RestitutionModel::kExactHertz;
  // Bodies outside this box stop the run with an error (escaped or blown up). Empty box = no check.
  Vec3 domain_lo{0, 0, 0}, domain_hi{0, 0, 0};
  int threads = 1;
  int check_every = 100;  // steps between blow-up checks
  // Steps between spatial re-sorts of the bodies (at the next neighbour-list build; 0 = never). Keeps
  // neighbours close in memory, as LIGGGHTS's atom_modify sort does every 1000 steps.
  int sort_every = 1000;
  // With several threads: steps between checks of the threads' measured block times (0 = never), and
  // the ratio of the slowest to the fastest above which the blocks are re-drawn before the next list
  // build. The blocks only decide who computes what; results are the same bits for any blocks.
  int balance_every = 200;
  double balance_tolerance = 1.03;
  // Whether plain spheres' orientations are integrated. A sphere's orientation changes nothing of its
  // motion or contacts; it is only output (orientation()). Off, as in LIGGGHTS's nve/sphere, a sphere
  // bed steps a few per cent faster (more while it falls), and orientation() of a plain sphere is refused.
  bool sphere_orientation = true;
};

class SimulationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Optional per-body force field (air drag, buoyancy, ...), added to gravity every step.
class BodyForceField {
 public:
  virtual ~BodyForceField() = default;
  // Adds to force/torque of body i. Called in parallel over bodies: must not touch shared state.
  virtual void apply(int body, const class System& s, Vec3& force, Vec3& torque) const = 0;
};

class System {
 public:
  System(MaterialTable materials, SystemSettings settings);
  ~System();
  System(const System&) = delete;
  System& operator=(const System&) = delete;

  // --- set-up ---
  int add_template(ClumpTemplate t);
  const ClumpTemplate& body_template(int id) const { return templates_.at(id); }
  int add_body(int template_id, int material, const Vec3& position,
               const Quat& orientation = Quat::Identity(), const Vec3& velocity = Vec3::Zero(),
               const Vec3& angular_velocity = Vec3::Zero());
  int add_wall(Wall w);
  Wall& wall(int i) { return walls_.at(i); }
  const Wall& wall(int i) const { return walls_.at(i); }
  int num_walls() const { return static_cast<int>(walls_.size()); }
  void add_force_field(std::shared_ptr<const BodyForceField> f) { fields_.push_back(std::move(f)); }
  // Removes bodies for which pred(i) is true (e.g. past a conveyor outlet). Indices of the others shift.
  void remove_bodies(const std::function<bool(int)>& pred);
  const MaterialTable& materials() const { return materials_; }
  SystemSettings& settings() { return settings_; }
  const SystemSettings& settings() const { return settings_; }

  // --- running ---
  void step(std::int64_t n = 1);
  double time() const { return time_; }
  double dt();  // resolves the step (Rayleigh) on first use
  std::int64_t steps_done() const { return step_count_; }
  double rayleigh_time() const;  // of the smallest member sphere with its material
  double skin() const;

  // --- state ---
  // Body ids are those add_body returned (shifted down by remove_bodies). Inside, the engine keeps the
  // bodies in its own spatial order for memory locality and maps ids to slots; member indices follow
  // that order and may change between steps, so look them up through first_member() each time.
  int num_bodies() const { return static_cast<int>(pos_.size()); }
  int num_members() const { return static_cast<int>(m_body_.size()); }
  const Vec3& position(int i) const { return pos_[slot_[i]]; }
  const Vec3& velocity(int i) const { return vel_[slot_[i]]; }
  Vec3 angular_velocity(int i) const { return slot_angular_velocity(slot_[i]); }
  // Throws std::logic_error for a plain sphere when SystemSettings::sphere_orientation is off.
  const Quat& orientation(int i) const;
  double mass(int i) const { return mass_[slot_[i]]; }
  int template_of(int i) const { return tmpl_[slot_[i]]; }
  int material_of(int i) const { return mat_[slot_[i]]; }
  void set_velocity(int i, const Vec3& v) { vel_[slot_[i]] = v; }
  void set_angular_velocity(int i, const Vec3& w);
  void set_pose(int i, const Vec3& p, const Quat& q);
  const Vec3& force(int i) const { return force_[slot_[i]]; }
  // Members in world coordinates.
  int member_body(int m) const { return id_[m_body_[m]]; }
  const Vec3& member_position(int m) const { return m_pos_[m]; }
  double member_radius(int m) const { return m_radius_[m]; }
  int first_member(int body) const { return b_first_[slot_[body]]; }
  int member_count(int body) const { return b_count_[slot_[body]]; }

  double translational_kinetic_energy() const;
  double rotational_kinetic_energy() const;
  double kinetic_energy() const { return translational_kinetic_energy() + rotational_kinetic_energy(); }
  double gravitational_potential_energy() const;  // relative to the origin, along gravity
  // Contacts of each body in the last force evaluation (members and walls).
  int contact_count(int body) const { return b_contacts_[slot_[body]]; }
  int wall_contact_count(int body) const { return b_wall_contacts_[slot_[body]]; }
  std::int64_t spatial_sorts() const { return sorts_; }
  // Body pairs whose two bodies lie in different threads' force blocks at the last list build (0 on
  // one thread).
  std::size_t cross_body_pairs() const { return cross_groups_.size(); }
  // Total force that bodies exerted on wall w in the last force evaluation, summed from the wall
  // contacts' slots when asked (the steps themselves never need it).
  Vec3 wall_force(int w) const;
  std::int64_t neighbor_rebuilds() const { return rebuilds_; }
  // Times the threads' force blocks were drawn: at every list build, and between builds when the
  // threads' measured times drifted apart.
  std::int64_t force_block_draws() const { return block_draws_; }
  // Thread-seconds spent at the end of the force passes waiting for the last thread of the team to
  // finish, summed over the passes and threads (0 on one thread). Against threads x wall time it is
  // the share of the team's time that a slower thread cost the others in the step's one meeting.
  double force_pass_wait_seconds() const { return pass_wait_seconds_; }
  // Wall-clock seconds spent building neighbour lists (the spatial sort, the cell search, the carried
  // histories, the wall candidates and the force blocks), summed over the builds.
  double list_build_seconds() const { return list_build_seconds_; }
  std::size_t pair_list_size() const { return pairs_.size(); }
  // Where each thread's force passes spent their time, summed over the passes, in a build configured
  // with -DDEMCAL_PHASE_TIMING=ON (empty in others, whose passes read no clock for it). The cross
  // groups a thread computes first, the walk over its blocks' groups (their listed pairs include the
  // cross groups of its bodies a, whose sides it only adds), the gather with the wall contacts, and
  // the advance of its bodies. bench/phase_breakdown.sh prints them.
  struct alignas(64) PassPhases {  // a line per thread: each thread adds to its own
    double cross_s = 0, walk_s = 0, gather_and_walls_s = 0, advance_s = 0;
    std::int64_t cross_pairs = 0, listed_pairs = 0, bodies = 0;
  };
  const std::vector<PassPhases>& pass_phases() const { return pass_phases_; }

  // Parallel loop helper that honours settings().threads.
  int threads() const { return settings_.threads; }

 private:
  struct Impl;
  friend struct Impl;
  void initialize();
  void rebuild();
  void compute_forces(bool kinematics_ready = false);
  void forces_at_rest_in_time();  // compute_forces with the contact springs wound over a zero step
  // Rotation matrix of body i, needed only by bodies with members off the centre or anisotropic inertia.
  DEMCAL_ALWAYS_INLINE inline Mat3 rotation_of(int i) const;
  // Angular velocity from the angular momentum, with the body's rotation matrix r.
  DEMCAL_ALWAYS_INLINE inline Vec3 omega_with(int i, const Mat3& r) const;
  DEMCAL_ALWAYS_INLINE inline void body_kinematics(int i, const Mat3& r);
  // omega_, |omega| and its axis of body i, which the contacts read.
  DEMCAL_ALWAYS_INLINE inline void store_spin(int i, const Vec3& omega);
  void resize_kinematics();
  DEMCAL_ALWAYS_INLINE inline Displacements place_members(int i, const Mat3& r);
  void check_state() const;
  Vec3 anisotropic_angular_velocity(int k) const;  // k: a slot
  Vec3 slot_angular_velocity(int k) const {
    if (b_isotropic_[k]) return angmom_[k] / inertia_[k].x();
    return anisotropic_angular_velocity(k);
  }
  void sort_bodies();
  void update_members();
  DEMCAL_ALWAYS_INLINE inline void kick_body(int i, double h, const Mat3& r);
  DEMCAL_ALWAYS_INLINE inline void drift_body(int i, double h, const Mat3& r);  // r: its rotation now
  void kick(double h);
  // Returns the members' displacements since the last list build.
  Displacements advance_bodies(double h, bool close_previous);
  // One body's part of advance_bodies, for a body that is not a plain sphere (advance_block hands
  // those to advance_spheres); returns its members' displacements since the last build.
  Displacements advance_body(int i, double h, bool close_previous);
  // advance_bodies' work on bodies [i0, i1): runs of plain spheres through advance_spheres, the other
  // bodies through advance_body.
  Displacements advance_block(const SphereMotion& motion, int i0, int i1, double h, bool close_previous);
  SphereMotion sphere_motion();  // views of the arrays a sphere's step reads and writes
  // The forces of this step and then, in the same parallel pass, the next step's advance by h (with
  // the closing half kick merged in); returns the members' displacements since the last build.
  Displacements forces_then_advance(double h);

  MaterialTable materials_;
  SystemSettings settings_;
  std::vector<ClumpTemplate> templates_;
  std::vector<Wall> walls_;
  std::vector<std::shared_ptr<const BodyForceField>> fields_;

  // Body id -> slot and slot -> id (see the state accessors).
  std::vector<int> slot_, id_;
  // Bodies (structure of arrays), indexed by slot.
  std::vector<Vec3> pos_, vel_, angmom_, force_, torque_, rolling_torque_;
  std::vector<Vec3> omega_;         // angular velocity at the force evaluation, computed once per step
  std::vector<double> omega_norm_;  // |omega_|
  std::vector<Vec3> omega_axis_;    // omega_ / |omega_| (zero when not spinning)

  std::vector<Quat> quat_;
  std::vector<double> mass_;
  std::vector<Vec3> inertia_;      // principal, body frame
  std::vector<Vec3> inv_inertia_;  // its inverse, so the integrator multiplies instead of dividing
  std::vector<int> tmpl_, mat_, b_first_, b_count_, b_contacts_, b_wall_contacts_;
  std::vector<char> b_isotropic_;
  std::vector<signed char> b_symmetry_axis_;  // symmetric top about this principal axis, or -1
  std::vector<char> b_centred_;               // a single member at the centre of mass (a plain sphere)
  // Body in slot k is a plain sphere (one centred member, isotropic inertia): it takes the sphere step.
  bool plain_sphere(int k) const { return b_centred_[k] && b_isotropic_[k]; }

  // Members.
  std::vector<int> m_body_;
  std::vector<double> m_radius_;
  std::vector<Vec3> m_offset_;  // body frame
  std::vector<Vec3> m_pos_, m_pos_at_build_;
  std::vector<Vec3> m_arm_;  // world offset from the body's centre of mass

  // Member pairs (half list, sorted by body pair then members).
  // What the contact loop needs of a listed pair and does not change between list builds is kept with
  // it, so a step reads one record per pair instead of gathering radii, bodies and materials again.
  // One cache line per pair: the probe of a pair and the contact of a touching one read the same line.
  // R* and the reduced mass are formed from the members' radii and the bodies' masses where a touching
  // pair needs them, and the rolling spring's moment (elastic-plastic law only) lies in pair_rolling_.
  struct PairHistory {
    Vec3 shear{0, 0, 0};       // ContactHistory::shear
    double impact_speed = -1;  // ContactHistory::impact_speed
  };
  struct alignas(64) Pair {
    int a, b;            // members, body(a) < body(b)
    int body_a, body_b;  // their bodies
    int coeff;           // index into coeffs_
    bool spheres;        // both bodies are plain spheres (see pair_contact)
    double radius_sum;   // ra + rb
    PairHistory history;
  };
  static_assert(sizeof(Pair) == 64);
  Pair make_pair(int a, int b) const;
  // ra rb / (ra + rb) and ma mb / (ma + mb) of a listed pair, as the contact law takes them.
  double radius_eff(const Pair& p) const { return m_radius_[p.a] * m_radius_[p.b] / p.radius_sum; }
  double mass_eff(const Pair& p) const {
    const double ma = mass_[p.body_a], mb = mass_[p.body_b];
    return ma * mb / (ma + mb);
  }
  // The list's storage grows without writing its new pairs (see GrowWithoutWriting): each thread of the
  // list build writes its own share once, instead of one thread value-initialising all of it first
  // and the others then pulling every line of their shares from its cache.
  using PairList = std::vector<Pair, GrowWithoutWriting<Pair>>;
  PairList pairs_;
  // The rolling spring moment of each listed pair when the law has one (elastic-plastic rolling), else
  // empty; kept in step with pairs_ wherever pairs are built, carried, re-sorted or removed.
  bool rolling_history_ = false;
  std::vector<Vec3> pair_rolling_, pair_rolling_next_;
  // Scratch of the list build, kept between builds for its capacity: the next list, each thread's
  // finds, and the cell list (cell of each member, CSR of the members by cell).
  PairList pairs_next_;
  std::vector<PairList> found_;
  // What the force blocks need of a group, found where its first pair is built.
  struct GroupInfo {
    int start, body_a, body_b;
    bool lane_spheres;  // plain spheres with a constant restitution (sphere_run_end_)
  };
  std::vector<std::vector<GroupInfo>> found_groups_;  // each thread's groups
  // Each thread's scratch of the neighbour search (kept for its capacity).
  std::vector<std::vector<int>> search_candidates_, search_finds_;
  // Where each thread's run of the pair search starts at the next build (body slots; one entry per
  // thread and the end; see dem/search_runs.hpp), empty until a build has timed the runs. The runs only
  // decide who searches which bodies; the list is the same.
  std::vector<int> search_runs_;
  std::vector<int> cell_of_, cell_start_, cell_sorted_;
  std::vector<int> group_start_;  // pairs [group_start_[g], group_start_[g+1]) share a body pair
  // Per group, from its first pair: the two bodies and whether they are plain spheres with a constant
  // restitution, so that drawing the force blocks reads a few bytes per group, not a pair's line.
  std::vector<std::array<int, 2>> group_bodies_;
  std::vector<char> group_lane_spheres_;
  // Force blocks, one per thread: block k holds bodies [block_body_[k], block_body_[k+1]) (contiguous
  // in spatial order, about equal shares of the listed pairs) and the groups whose body a is among
  // them, [block_group_[k], block_group_[k+1]). A group whose body b lies in a later block is a cross
  // group: it is computed first, by the thread of its body b's block, which adds its side of body b
  // straight into that body's sum and stores the side of body a (pair_side_); then each thread sums
  // into its own block's bodies only. Every body's sum is added up in pair index order whatever the
  // blocks, so the results are the same bits for any number of threads, and one thread (one block, no
  // cross group) adds every pair straight into its bodies' sums.
  std::vector<int> block_body_, block_group_;
  std::vector<int> cross_groups_;  // ascending
  // The cross groups by the block of their body b: [cross_block_start_[k], cross_block_start_[k + 1]) of
  // cross_by_block_ for block k, ascending. The thread of block k computes them before anything else,
  // because its bodies' sums start with them.
  std::vector<int> cross_by_block_, cross_block_start_;
  std::vector<char> group_cross_;
  // Per group g: the end of the run of lone sphere pairs in lanes (not cross, constant restitution) in
  // its block that starts at g, or g itself if g is not such a pair.
  std::vector<int> sphere_run_end_;
  // Per group: the side slot of its first pair if it is a cross group (its pairs' slots follow on), -1
  // otherwise.
  std::vector<int> group_side_;
  // What one touching cross pair adds to its body a, at the pair's side slot (group_side_).
  using PairSide = ContactSide;
  std::vector<PairSide> pair_side_;
  struct BodySums {
    Vec3 force{0, 0, 0}, torque{0, 0, 0}, rolling{0, 0, 0};
    int contacts = 0;
  };
  std::vector<BodySums> body_sums_;
  std::vector<char> pair_touch_;  // pair overlaps in the last force evaluation
  // Scratch for body pairs with several member pairs (clumps), which need all stiffnesses first.
  using PairGeometry = SphereOverlap;
  std::vector<PairGeometry> pair_geometry_;
  std::vector<double> pair_stiffness_;
  void build_force_blocks();
  void rebalance();
  // Time each thread spent on its force block since the blocks were last drawn (see
  // SystemSettings::balance_every), and how often they were drawn.
  std::vector<double> block_seconds_;
  std::int64_t balance_step_ = 0, block_draws_ = 0;
  double pass_wait_seconds_ = 0;   // force_pass_wait_seconds()
  double list_build_seconds_ = 0;  // list_build_seconds()
  std::vector<PassPhases> pass_phases_;
  // The bodies of each thread, [blocks[k], blocks[k+1]): the force blocks, so that every body loop of
  // a step gives a thread the same bodies.
  const std::vector<int>& thread_blocks();
  // f(i) for every body slot i, each thread over its own block.
  template <class BodyFunction>
  void for_each_body_by_block(BodyFunction&& f);
  std::vector<int> fallback_blocks_;

  // Wall contacts: fixed slots per member.
  static constexpr int kWallSlots = 6;
  static constexpr int kMaxWalls = 64;  // b_wall_mask_ has a bit per wall
  struct WallSlot {
    int wall = -1, feature = -1;
    ContactHistory history;
    Vec3 force{0, 0, 0};
  };
  // kWallSlots per member of each body that has been a wall candidate at a list build since the last
  // re-sort (b_wall_mask_ or b_wall_contacts_ nonzero), from b_wall_slot_[body] on, laid out in body
  // order at each re-sort: the steps then walk them nearly in storage order, and the table holds only
  // the bodies near a wall (one slot block per member of every body spanned megabytes, and its first
  // load was a cache miss per body and step). Other bodies have no slots (b_wall_slot_ -1) and cannot
  // touch a wall before the next build. A body with no wall contact in the last evaluation has all its
  // slots empty.
  std::vector<WallSlot> wall_slots_, wall_slots_next_;
  std::vector<int> b_wall_slot_;
  // At a list build, after b_wall_mask_: slots for the bodies that became wall candidates, and the
  // whole table anew in body order after a re-sort or a removal.
  void lay_out_wall_slots(bool bodies_moved_in_storage);
  bool bodies_removed_ = false;
  std::vector<std::uint64_t> b_wall_mask_;  // candidate walls per body
  std::vector<double> wall_extent_;
  double wall_moved_ = 0;

  // Coefficients per material pair (na * na).
  std::vector<PairCoefficients> coeffs_;
  std::unique_ptr<Impl> impl_;

  double dt_ = 0, time_ = 0, skin_ = 0;
  // The time over which a force evaluation winds the contact springs: dt_, and zero in the evaluation
  // after a change from outside (forces_at_rest_in_time), where no time passes.
  double spring_dt_ = 0;
  std::int64_t step_count_ = 0, rebuilds_ = 0, sorts_ = 0;
  std::int64_t last_sort_step_ = -1;  // -1: never sorted
  bool initialized_ = false, needs_rebuild_ = true;
};

}  // namespace demcal::dem
