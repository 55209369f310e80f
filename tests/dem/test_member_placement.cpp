// Member placement against the Eigen expression it replaces: the same bits in the default build, whose
// figures were computed with the Eigen form, and the same numbers to rounding in any build.
#include <catch2/catch.hpp>
#include <cstring>
#include <random>
#include <vector>

#include "dem/member_placement.hpp"

using namespace demcal::dem;

TEST_CASE("member placement gives r * offset + centre and the largest move", "[clumps][lanes]") {
  std::mt19937_64 rng(77);
  std::uniform_real_distribution<double> u(-1, 1);
  // With two-double packets (SSE2, the default build) Eigen's product has a fixed order, which the
  // placement follows bit for bit; wider packets sum in another order.
  constexpr bool kSameOrder = Eigen::internal::packet_traits<double>::size == 2;
  int mismatched = 0, checked = 0;
  for (int body = 0; body < 200; ++body) {
    const int n = 1 + body % 41;  // chains and skins of every length
    const Mat3 r = Quat(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
    const Vec3 centre(0.05 * u(rng), 0.05 * u(rng), 0.05 * u(rng));
    std::vector<Vec3> offset, arm(n), pos(n), at_build;
    for (int k = 0; k < n; ++k) {
      offset.push_back(0.01 * Vec3(u(rng), u(rng), u(rng)));
      at_build.push_back(centre + r * offset.back() + 1e-4 * Vec3(u(rng), u(rng), u(rng)));
    }
    const Displacements moved =
        place_members(r, centre, n, offset.data(), arm.data(), pos.data(), at_build.data());
    double expected_moved = 0;
    Vec3 lo = Vec3::Constant(1.0), hi = Vec3::Constant(-1.0);
    for (int k = 0; k < n; ++k) {
      const Vec3 a = r * offset[k];
      const Vec3 p = centre + a;
      expected_moved = std::max(expected_moved, (p - at_build[k]).squaredNorm());
      lo = lo.cwiseMin(p - at_build[k]), hi = hi.cwiseMax(p - at_build[k]);
      ++checked;
      if (kSameOrder) {
        mismatched += std::memcmp(a.data(), arm[k].data(), sizeof(Vec3)) != 0;
        mismatched += std::memcmp(p.data(), pos[k].data(), sizeof(Vec3)) != 0;
      } else {
        mismatched += (a - arm[k]).norm() > 1e-17 || (p - pos[k]).norm() > 1e-16;
      }
    }
    if (kSameOrder)
      CHECK(moved.max_sq == expected_moved);
    else
      CHECK(moved.max_sq == Approx(expected_moved).epsilon(1e-12));
    // The box of the displacements, which decides the next list build with the largest one.
    for (int c = 0; c < 3; ++c) {
      CHECK(moved.lo[c] == Approx(lo[c]).margin(1e-18));
      CHECK(moved.hi[c] == Approx(hi[c]).margin(1e-18));
    }
  }
  CHECK(mismatched == 0);
  CHECK(checked > 4000);
}
