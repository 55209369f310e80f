#pragma once
// Small vector types shared by the whole engine (Eigen fixed-size, no heap).
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace demcal::dem {
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;

inline constexpr double kPi = 3.14159265358979323846;
}  // namespace demcal::dem
