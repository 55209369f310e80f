#pragma once
// How far the members have moved since the last neighbour-list build, which decides when the list and
// the wall candidates must be built again: the largest displacement, and the box that holds every
// member's displacement vector.
//
// A member nears a wall by at most its own displacement (plus the wall's), and two members near each
// other by at most |d_a - d_b|, which is at most twice the largest displacement and at most the
// diagonal of the box. Members that move together (a heap falling as one, a bed at rest under spheres
// that all fall alike) keep the box small however far they go, so the list outlasts the rule of half a
// skin per member.
#include <algorithm>
#include <cmath>
#include <limits>

namespace demcal::dem {

struct Displacements {
  double max_sq = 0;  // largest squared displacement
  double lo[3] = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
                  std::numeric_limits<double>::infinity()};
  double hi[3] = {-std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                  -std::numeric_limits<double>::infinity()};

  void add(double dx, double dy, double dz, double d2) {
    max_sq = std::max(max_sq, d2);
    lo[0] = std::min(lo[0], dx), lo[1] = std::min(lo[1], dy), lo[2] = std::min(lo[2], dz);
    hi[0] = std::max(hi[0], dx), hi[1] = std::max(hi[1], dy), hi[2] = std::max(hi[2], dz);
  }
  void merge(const Displacements& o) {
    max_sq = std::max(max_sq, o.max_sq);
    for (int c = 0; c < 3; ++c) lo[c] = std::min(lo[c], o.lo[c]), hi[c] = std::max(hi[c], o.hi[c]);
  }
  // The largest distance a member has moved.
  double largest() const { return std::sqrt(max_sq); }
  // The most by which any two members can have come closer.
  double approach() const {
    if (!(lo[0] <= hi[0])) return 0.0;  // no member
    const double x = hi[0] - lo[0], y = hi[1] - lo[1], z = hi[2] - lo[2];
    return std::min(2 * largest(), std::sqrt(x * x + y * y + z * z));
  }
};

}  // namespace demcal::dem
