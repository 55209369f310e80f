#pragma once
// The world positions of a rigid body's members, the one loop every step runs over all of a clump's
// spheres. Written on plain doubles, in the order Eigen forms r * offset in the default (SSE2) build,
// so that the compiler vectorises it across members with the bits of the Eigen expression; a test
// holds the two together.
#include "dem/displacement.hpp"
#include "dem/math.hpp"

namespace demcal::dem {

// arm[k] = r offset[k] and member_pos[k] = centre + arm[k] for k < n; returns the members' displacements
// from their positions at the last list build.
Displacements place_members(const Mat3& r, const Vec3& centre, int n, const Vec3* offset, Vec3* arm,
                            Vec3* member_pos, const Vec3* at_build);

}  // namespace demcal::dem
