#pragma once
// Small vector types shared by the whole engine (Eigen fixed-size, no heap).
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace demcal::dem {
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;

// For the small per-contact functions of the contact loops, which GCC otherwise keeps out of line and
// then passes every contact through memory.
#define DEMCAL_ALWAYS_INLINE [[gnu::always_inline]]

inline constexpr double kPi = 3.14159265358979323846;
}  // namespace demcal::dem
