#include "bench/settle_scene.hpp"

#include <chrono>
#include <cmath>
#include <random>
#include <stdexcept>
#include <unordered_map>

#include "dem/geometry/plane.hpp"
#include "dem/stem_model.hpp"
#include "dem/system.hpp"

// Under `valgrind --tool=callgrind --instr-atstart=no` only the timed steps are counted.
#if __has_include(<valgrind/callgrind.h>)
#include <valgrind/callgrind.h>
#else
#define CALLGRIND_START_INSTRUMENTATION
#define CALLGRIND_STOP_INSTRUMENTATION
#endif

namespace demcal::bench {
namespace {

using dem::Vec3;

dem::Material stem() { return dem::Material{"stem", 615.0, 28.59e6, 0.0, 0.37}; }

// The deck's material table: the stem material, index 0, and its pair with itself.
constexpr int kStem = 0;
dem::MaterialTable deck_materials() {
  dem::MaterialTable materials;
  materials.add(stem());
  dem::PairProperties p;
  p.restitution = 0.21;
  p.static_friction = 0.24;
  p.rolling_friction = 0.03;
  materials.set_pair(kStem, kStem, p);
  return materials;
}

// The deck's box: floor at z = 0 and side walls at +-30 mm, all of the stem material.
void add_box(dem::System& s, int material, double half) {
  auto plane = [&](const char* name, const Vec3& p, const Vec3& n) {
    s.add_wall(dem::Wall(name, std::make_shared<dem::PlaneGeometry>(p, n), material));
  };
  plane("floor", Vec3(0, 0, 0), Vec3(0, 0, 1));
  plane("x-", Vec3(-half, 0, 0), Vec3(1, 0, 0));
  plane("x+", Vec3(half, 0, 0), Vec3(-1, 0, 0));
  plane("y-", Vec3(0, -half, 0), Vec3(0, 1, 0));
  plane("y+", Vec3(0, half, 0), Vec3(0, -1, 0));
}

// Random sequential placement without overlap in a box, checked on a hash grid.
std::vector<Vec3> place_without_overlap(int n, double radius, Vec3 lo, Vec3 hi, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  auto uniform = [&](double a, double b) {
    return a + (b - a) * (static_cast<double>(rng() >> 11) * 0x1.0p-53);
  };
  const double cell = 2 * radius;
  auto key = [&](const Vec3& p) {
    const auto ix = static_cast<std::int64_t>(std::floor(p.x() / cell)) & 0x1fffff;
    const auto iy = static_cast<std::int64_t>(std::floor(p.y() / cell)) & 0x1fffff;
    const auto iz = static_cast<std::int64_t>(std::floor(p.z() / cell)) & 0x1fffff;
    return (ix << 42) | (iy << 21) | iz;
  };
  std::unordered_multimap<std::int64_t, int> grid;
  std::vector<Vec3> out;
  const long max_attempts = 2000L * n;
  for (long attempt = 0; static_cast<int>(out.size()) < n && attempt < max_attempts; ++attempt) {
    const Vec3 p(uniform(lo.x() + radius, hi.x() - radius), uniform(lo.y() + radius, hi.y() - radius),
                 uniform(lo.z() + radius, hi.z() - radius));
    bool free = true;
    for (int dx = -1; dx <= 1 && free; ++dx)
      for (int dy = -1; dy <= 1 && free; ++dy)
        for (int dz = -1; dz <= 1 && free; ++dz) {
          auto range = grid.equal_range(key(p + Vec3(dx, dy, dz) * cell));
          for (auto it = range.first; it != range.second; ++it)
            if ((out[it->second] - p).squaredNorm() < 4 * radius * radius) {
              free = false;
              break;
            }
        }
    if (!free) continue;
    grid.emplace(key(p), static_cast<int>(out.size()));
    out.push_back(p);
  }
  if (static_cast<int>(out.size()) < n)
    throw std::runtime_error("could not place " + std::to_string(n) + " spheres without overlap");
  return out;
}

// Each thread's force-pass phases over the timed steps (System::pass_phases now less before), with
// the cost of one cross pair, one listed pair of the walk and one body's advance.
nlohmann::json phase_table(const std::vector<dem::System::PassPhases>& now,
                           std::vector<dem::System::PassPhases> before) {
  before.resize(now.size());
  nlohmann::json rows = nlohmann::json::array();
  for (size_t t = 0; t < now.size(); ++t) {
    const auto& a = before[t];
    const auto& b = now[t];
    const auto per = [](double seconds, std::int64_t n) {
      return n > 0 ? 1e9 * seconds / static_cast<double>(n) : 0.0;
    };
    rows.push_back({{"thread", t},
                    {"cross_s", b.cross_s - a.cross_s},
                    {"walk_s", b.walk_s - a.walk_s},
                    {"gather_and_walls_s", b.gather_and_walls_s - a.gather_and_walls_s},
                    {"advance_s", b.advance_s - a.advance_s},
                    {"cross_ns_per_pair", per(b.cross_s - a.cross_s, b.cross_pairs - a.cross_pairs)},
                    {"walk_ns_per_listed_pair", per(b.walk_s - a.walk_s, b.listed_pairs - a.listed_pairs)},
                    {"advance_ns_per_body", per(b.advance_s - a.advance_s, b.bodies - a.bodies)}});
  }
  return rows;
}

// Steps the scene `steps` times on the clock (and under callgrind's instrumentation, where it runs) and
// reports the rate, the threads' waits and list builds over those steps, the force passes' phases (in a
// DEMCAL_PHASE_TIMING build) and the final state. `spheres`: the scene's member spheres.
nlohmann::json timed_steps(dem::System& s, std::int64_t steps, int threads, int spheres) {
  CALLGRIND_START_INSTRUMENTATION;
  const double wait0 = s.force_pass_wait_seconds(), build0 = s.list_build_seconds();
  const std::vector<dem::System::PassPhases> phases0 = s.pass_phases();
  const auto t0 = std::chrono::steady_clock::now();
  s.step(steps);
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  CALLGRIND_STOP_INSTRUMENTATION;
  const double wait_s = s.force_pass_wait_seconds() - wait0, build_s = s.list_build_seconds() - build0;
  double zsum = 0, msum = 0;
  for (int i = 0; i < s.num_bodies(); ++i) {
    zsum += s.mass(i) * s.position(i).z();
    msum += s.mass(i);
  }
  nlohmann::json j = {
      {"sphere_steps_per_s", static_cast<double>(spheres) * static_cast<double>(steps) / wall_s},
      {"threads", threads},
      {"wall_s", wall_s},
      {"steps", steps},
      {"spheres", spheres},
      {"bodies", s.num_bodies()},
      {"timestep_s", s.dt()},
      {"neighbor_rebuilds", s.neighbor_rebuilds()},
      {"force_block_draws", s.force_block_draws()},
      // The threads' end-of-pass waits, as a share of the team's time (threads x wall).
      {"force_pass_wait_share", threads > 1 ? wait_s / (threads * wall_s) : 0.0},
      // The neighbour-list builds, as a share of the wall time.
      {"list_build_share", build_s / wall_s},
      {"spatial_sorts", s.spatial_sorts()},
      {"final_kinetic_energy_J", s.kinetic_energy()},
      {"final_com_height_mm", 1e3 * zsum / msum},
      // Between two threads' force blocks at the last list build.
      {"cross_body_pairs", s.cross_body_pairs()}};
  if (!s.pass_phases().empty()) j["force_pass_phases"] = phase_table(s.pass_phases(), phases0);
  return j;
}

}  // namespace

nlohmann::json run_settle(const SettleOptions& o) {
  dem::MaterialTable materials = deck_materials();
  dem::SystemSettings st;
  st.timestep = 1e-5;
  st.skin = 0.5e-3;  // the deck's neighbor skin
  // The deck's fix nve/sphere does not integrate the spheres' orientations, which change nothing of the
  // bed; neither does the benchmark, so that both engines do the same work.
  st.sphere_orientation = false;
  st.threads = o.threads;
  st.domain_lo = Vec3(-0.05, -0.05, -0.05);
  st.domain_hi = Vec3(0.05, 0.05, 0.2);
  dem::System s(std::move(materials), st);
  add_box(s, kStem, 0.03);
  const double r = 1e-3;
  const int t = s.add_template(dem::sphere_template(r, 615.0));
  for (const Vec3& x :
       place_without_overlap(o.spheres, r, Vec3(-0.028, -0.028, 0.005), Vec3(0.028, 0.028, 0.115), o.seed))
    s.add_body(t, kStem, x);
  s.step(1 + o.warmup);  // set-up (first neighbour list), not timed, like the deck's 'run 1'
  auto j = timed_steps(s, o.steps, o.threads, o.spheres);
  j["warmup_steps"] = o.warmup;
  j["pairs_listed"] = s.pair_list_size();
  return j;
}

nlohmann::json run_clump_box(const ClumpBoxOptions& o) {
  dem::MaterialTable materials = deck_materials();
  dem::SystemSettings st;
  st.threads = o.threads;
  // Pieces on a loose lattice with random orientations, one 22 mm cell each, stacked as high as the
  // piece count needs; the domain reaches a cell above the top layer.
  const double half = 0.04;
  const double cell = 0.022;
  const int per_row = static_cast<int>(2 * half / cell);
  const int layers = (o.pieces + per_row * per_row - 1) / (per_row * per_row);
  st.domain_lo = Vec3(-0.1, -0.1, -0.05);
  st.domain_hi = Vec3(0.1, 0.1, 0.012 + cell * (layers + 1));
  dem::System s(std::move(materials), st);
  add_box(s, kStem, half);
  const auto res = dem::parse_stem_resolution(o.resolution);
  std::vector<int> templates;
  for (double len : {0.010, 0.015, 0.020})
    templates.push_back(s.add_template(dem::make_stem(dem::stem_preset(res, 7e-3, len))));
  std::mt19937_64 rng(o.seed);
  int members = 0;
  for (int i = 0; i < o.pieces; ++i) {
    const int ix = i % per_row, iy = (i / per_row) % per_row, iz = i / (per_row * per_row);
    const Vec3 x(-half + cell * (ix + 0.5), -half + cell * (iy + 0.5), 0.012 + cell * iz);
    Eigen::Quaterniond q(static_cast<double>(rng() % 1000) - 500, static_cast<double>(rng() % 1000) - 500,
                         static_cast<double>(rng() % 1000) - 500, static_cast<double>(rng() % 1000) - 500);
    const int tid = templates[i % 3];
    s.add_body(tid, kStem, x, q.normalized());
    members += static_cast<int>(s.body_template(tid).members.size());
  }
  s.step(1);
  auto j = timed_steps(s, o.steps, o.threads, members);
  j["pieces"] = o.pieces;
  j["resolution"] = o.resolution;
  j["members_per_piece"] = static_cast<double>(members) / o.pieces;
  return j;
}

}  // namespace demcal::bench
