#include "experiments/rigs/heap_angle.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace demcal::experiments {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Outermost reach of the silhouette at height z along unit horizontal direction (ux, uy), measured
// from the heap axis; NaN when no disc is cut by that height.
double contour_reach(const std::vector<dem::Vec3>& centres, const std::vector<double>& radii,
                     const dem::Vec3& axis, double ux, double uy, double z) {
  double best = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < centres.size(); ++i) {
    const double dz = z - centres[i].z();
    const double r = radii[i];
    if (std::abs(dz) >= r) continue;
    const double along = (centres[i].x() - axis.x()) * ux + (centres[i].y() - axis.y()) * uy;
    best = std::max(best, along + std::sqrt(r * r - dz * dz));
  }
  return std::isfinite(best) ? best : kNaN;
}

SideAngle fit_side(const std::vector<dem::Vec3>& centres, const std::vector<double>& radii,
                   const HeapAngleSettings& s, double height, double ux, double uy) {
  std::vector<double> zs, reach;
  const double z0 = s.centre.z() + s.band_low * height, z1 = s.centre.z() + s.band_high * height;
  for (int k = 0; k < s.samples; ++k) {
    const double z = s.samples == 1 ? 0.5 * (z0 + z1) : z0 + (z1 - z0) * k / (s.samples - 1);
    const double x = contour_reach(centres, radii, s.centre, ux, uy, z);
    if (std::isfinite(x)) {
      zs.push_back(z);
      reach.push_back(x);
    }
  }
  SideAngle side;
  side.points = static_cast<int>(zs.size());
  if (side.points < 3) {
    side.angle_deg = side.slope = side.r_squared = kNaN;
    return side;
  }
  double mz = 0, mx = 0;
  for (std::size_t i = 0; i < zs.size(); ++i) {
    mz += zs[i];
    mx += reach[i];
  }
  mz /= zs.size();
  mx /= zs.size();
  double szz = 0, szx = 0, sxx = 0;
  for (std::size_t i = 0; i < zs.size(); ++i) {
    szz += (zs[i] - mz) * (zs[i] - mz);
    szx += (zs[i] - mz) * (reach[i] - mx);
    sxx += (reach[i] - mx) * (reach[i] - mx);
  }
  const double b = szx / szz;  // d reach / d z
  side.slope = -1.0 / b;
  side.r_squared = sxx > 0 ? szx * szx / (szz * sxx) : 1.0;
  side.angle_deg = std::atan(1.0 / std::abs(b)) * 180.0 / dem::kPi;
  return side;
}

}  // namespace

HeapAngles measure_heap_angles(const std::vector<dem::Vec3>& centres, const std::vector<double>& radii,
                               const HeapAngleSettings& s) {
  if (centres.size() != radii.size())
    throw std::invalid_argument("measure_heap_angles: " + std::to_string(centres.size()) + " centres but " +
                                std::to_string(radii.size()) + " radii");
  if (!(s.band_low >= 0 && s.band_low < s.band_high && s.band_high <= 1))
    throw std::invalid_argument("measure_heap_angles: expected 0 <= band_low < band_high <= 1, got " +
                                std::to_string(s.band_low) + " and " + std::to_string(s.band_high));
  if (s.views < 2 || s.views % 2 != 0)
    throw std::invalid_argument(
        "measure_heap_angles: expected an even number of views >= 2 (so that the X "
        "and Y views are among them), got " +
        std::to_string(s.views));
  if (s.samples < 3)
    throw std::invalid_argument("measure_heap_angles: expected at least 3 samples, got " +
                                std::to_string(s.samples));
  HeapAngles h;
  for (std::size_t i = 0; i < centres.size(); ++i)
    h.heap_height = std::max(h.heap_height, centres[i].z() + radii[i] - s.centre.z());
  for (int k = 0; k < s.views; ++k) {
    const double azimuth = dem::kPi * k / s.views;
    // Exact axes for the study's views, so they do not pick up rounding of cos(pi / 2).
    const double ux = k == 0 ? 1.0 : (2 * k == s.views ? 0.0 : std::cos(azimuth));
    const double uy = k == 0 ? 0.0 : (2 * k == s.views ? 1.0 : std::sin(azimuth));
    h.sides.push_back(fit_side(centres, radii, s, h.heap_height, ux, uy));
    h.sides.push_back(fit_side(centres, radii, s, h.heap_height, -ux, -uy));
  }
  const int along_y = s.views / 2;  // the view across azimuth 90 deg
  h.px = h.sides[0];
  h.mx = h.sides[1];
  h.py = h.sides[2 * static_cast<size_t>(along_y)];
  h.my = h.sides[2 * static_cast<size_t>(along_y) + 1];
  double sum = 0;
  int n = 0;
  for (const SideAngle& side : h.sides)
    if (std::isfinite(side.angle_deg)) {
      sum += side.angle_deg;
      ++n;
    }
  h.mean_deg = n > 0 ? sum / n : kNaN;
  return h;
}

}  // namespace demcal::experiments
