// The lane form of a plain sphere's time step against its scalar form: the same bits for every sphere,
// whatever run it is advanced in, with and without rolling resistance to clamp.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "dem/sphere_advance.hpp"

using namespace demcal::dem;

namespace {

// The arrays of n spheres, one member each, in the spheres' order as the engine stores them, from member
// `shift` on (as behind a clump's members), so that the member index matters.
struct Spheres {
  std::vector<Vec3> vel, angmom, pos, omega, axis, force, torque, rolling, inv_inertia, member_pos, at_build;
  std::vector<Quat> quat;
  std::vector<double> spin, mass;
  std::vector<int> first;

  Spheres(int n, std::mt19937_64& rng, int shift = 3) {
    std::uniform_real_distribution<double> u(-1, 1), unit(0, 1);
    const auto vec = [&](double scale) { return Vec3(scale * Vec3(u(rng), u(rng), u(rng))); };
    for (int i = 0; i < n; ++i) {
      const int kind = i % 5;  // 0: at rest, 1: no rolling torque, 2: a torque that stops the spin
      vel.push_back(kind == 0 ? Vec3::Zero() : vec(0.5));
      angmom.push_back(kind == 0 ? Vec3::Zero() : vec(1e-7));
      pos.push_back(vec(0.05));
      omega.push_back(Vec3::Zero());
      axis.push_back(Vec3::Zero());
      force.push_back(vec(1e-3));
      torque.push_back(vec(1e-7));
      const double inertia = 1e-11 * (0.5 + unit(rng));
      inv_inertia.push_back(Vec3::Constant(1 / inertia));
      // A rolling torque against the spin, large enough in kind 2 to reverse it within the step.
      const Vec3 w = angmom.back() / inertia;
      rolling.push_back(kind == 1 || kind == 0 ? Vec3::Zero()
                                               : Vec3(-(kind == 2 ? 1e-2 : 1e-8) * w + vec(1e-9)));
      quat.push_back(Quat(u(rng), u(rng), u(rng), u(rng)).normalized());
      spin.push_back(0);
      mass.push_back(1e-5 * (0.5 + unit(rng)));
      first.push_back(i + shift);
      member_pos.push_back(Vec3::Zero());
      at_build.push_back(vec(0.05));
    }
    for (int k = 0; k < shift; ++k) {
      member_pos.push_back(Vec3::Zero());
      at_build.push_back(vec(0.05));
    }
  }
  SphereMotion motion() {
    return SphereMotion{vel.data(),         angmom.data(), pos.data(),   omega.data(),      axis.data(),
                        quat.data(),        spin.data(),   force.data(), torque.data(),     rolling.data(),
                        inv_inertia.data(), mass.data(),   first.data(), member_pos.data(), at_build.data()};
  }
};

// The same bits where Eigen's scalar path has the lanes' operation order (two-double packets, the
// default build); to rounding where wider packets make Eigen sum in another order.
bool same_bits(const double* a, const double* b, size_t n) {
  if (Eigen::internal::packet_traits<double>::size == 2) return std::memcmp(a, b, n * sizeof(double)) == 0;
  for (size_t k = 0; k < n; ++k)
    if (std::abs(a[k] - b[k]) > 1e-9 * std::max({std::abs(a[k]), std::abs(b[k]), 1e-300})) return false;
  return true;
}
bool same(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  return same_bits(a.data()->data(), b.data()->data(), 3 * a.size());
}

}  // namespace

TEST_CASE("sphere step lanes give the scalar step's bits", "[integrator][lanes]") {
  const int n = 203;  // not a multiple of any vector width
  const int shift = GENERATE(0, 3);
  INFO("members from " << shift << " on");
  std::mt19937_64 rng(4242);
  Spheres scalar(n, rng, shift);
  Spheres lanes = scalar;
  const double h = 1e-5;
  int stopped = 0;
  for (int step = 0; step < 20; ++step) {
    const double kick_h = step == 0 ? 0.5 * h : h;
    double moved_scalar = 0, moved_lanes = 0;
    const SphereMotion ms = scalar.motion(), ml = lanes.motion();
    const std::vector<Vec3> before = scalar.angmom;
    for (int i = 0; i < n; ++i) moved_scalar = std::max(moved_scalar, advance_sphere(ms, i, kick_h, h));
    // Runs of every length from 1 to 13, as the engine's blocks cut them.
    Displacements box_lanes;
    for (int i0 = 0, len = 1; i0 < n; i0 += len, len = len % 13 + 1) {
      const Displacements run = advance_spheres(ml, i0, std::min(n, i0 + len), kick_h, h);
      moved_lanes = std::max(moved_lanes, run.max_sq);
      box_lanes.merge(run);
    }
    CHECK(same_bits(&moved_scalar, &moved_lanes, 1));
    // The box of the members' displacements, as the list build's test reads it.
    Displacements box_scalar;
    for (int i = 0; i < n; ++i) {
      const int k = scalar.first[i];
      const Vec3 d = scalar.member_pos[k] - scalar.at_build[k];
      box_scalar.add(d.x(), d.y(), d.z(), d.squaredNorm());
    }
    for (int c = 0; c < 3; ++c) {
      CHECK(box_lanes.lo[c] == box_scalar.lo[c]);
      CHECK(box_lanes.hi[c] == box_scalar.hi[c]);
    }
    CHECK(moved_scalar > 0);
    if (step == 0)
      for (int i = 2; i < n; i += 5) stopped += scalar.angmom[i].norm() < 0.1 * before[i].norm();
  }
  CHECK(same(scalar.vel, lanes.vel));
  CHECK(same(scalar.angmom, lanes.angmom));
  CHECK(same(scalar.pos, lanes.pos));
  CHECK(same(scalar.omega, lanes.omega));
  CHECK(same(scalar.axis, lanes.axis));
  CHECK(same(scalar.member_pos, lanes.member_pos));
  CHECK(same_bits(scalar.spin.data(), lanes.spin.data(), n));
  CHECK(same_bits(scalar.quat.data()->coeffs().data(), lanes.quat.data()->coeffs().data(),
                  4 * static_cast<size_t>(n)));
  CHECK(stopped > 30);  // the clamp stopped spins (kind 2), so its select was taken both ways
}

TEST_CASE("a sphere step without orientations moves the spheres as one with them", "[integrator][lanes]") {
  const int n = 101;
  std::mt19937_64 rng(77);
  Spheres with(n, rng);
  Spheres scalar = with, lanes = with;
  const std::vector<Quat> start = with.quat;
  const double h = 1e-5;
  for (int step = 0; step < 10; ++step) {
    const double kick_h = step == 0 ? 0.5 * h : h;
    SphereMotion mw = with.motion(), ms = scalar.motion(), ml = lanes.motion();
    ms.quat = nullptr;
    ml.quat = nullptr;
    const double moved_with = advance_spheres(mw, 0, n, kick_h, h).max_sq;
    double moved_scalar = 0;
    for (int i = 0; i < n; ++i) moved_scalar = std::max(moved_scalar, advance_sphere(ms, i, kick_h, h));
    const double moved_lanes = advance_spheres(ml, 0, n, kick_h, h).max_sq;
    CHECK(same_bits(&moved_with, &moved_lanes, 1));
    CHECK(same_bits(&moved_scalar, &moved_lanes, 1));
  }
  for (const Spheres* s : {&scalar, &lanes}) {
    CHECK(same(with.vel, s->vel));
    CHECK(same(with.angmom, s->angmom));
    CHECK(same(with.pos, s->pos));
    CHECK(same(with.omega, s->omega));
    CHECK(same(with.axis, s->axis));
    CHECK(same(with.member_pos, s->member_pos));
    CHECK(same_bits(with.spin.data(), s->spin.data(), n));
    // Left as they were, where the step with orientations turned them.
    CHECK(same_bits(start.data()->coeffs().data(), s->quat.data()->coeffs().data(),
                    4 * static_cast<size_t>(n)));
  }
  CHECK(with.quat[1].angularDistance(start[1]) > 0);
}
