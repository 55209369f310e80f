#pragma once
// The repose angle of a heap measured as the study does it on the bench photo (paper section 2.2): the
// heap's silhouette seen along one horizontal axis, the outer contour of one side, a straight line fitted
// to it, angle = atan(|slope|).
//
// The spheres are projected onto the XZ plane (seen along y: the +X and -X sides) and onto the YZ plane
// (the +Y and -Y sides); each sphere becomes a disc. At each of `samples` heights evenly spread over the
// fitting band [band_low, band_high] of the heap height, the silhouette's outermost extent on a side is
// the largest horizontal reach of any disc cut by that height. The toe (below band_low) is left out
// because lone pieces lying flat on the plate are not part of the slope, and the top cap (above band_high)
// because the apex is rounded. The line is fitted as horizontal reach against height (height is the
// controlled variable, the contour position carries the scatter), so tan(angle) = 1 / |d reach / d z|.
//
// With more than two views the silhouette is also taken along further horizontal directions, evenly
// spread over half a turn (view k looks across azimuth k * 180 deg / views); each view gives two sides.
// The study's four sides are the first two views, so views = 2 is its measurement.
#include <vector>

#include "dem/math.hpp"

namespace demcal::experiments {

struct HeapAngleSettings {
  double band_low = 0.2;      // fraction of the heap height where the fit starts (excludes the toe)
  double band_high = 0.8;     // fraction where it ends (excludes the top cap)
  int samples = 24;           // heights in the band at which the contour is sampled
  int views = 2;              // silhouette directions over half a turn, even (2: the XZ and YZ planes)
  dem::Vec3 centre{0, 0, 0};  // x, y: heap axis the sides are measured from; z: the floor
};

struct SideAngle {
  double angle_deg = 0;  // NaN when the side has fewer than 3 contour points
  double slope = 0;      // -d z / d reach of the fitted line (positive when the contour falls outwards)
  double r_squared = 0;  // of the line fit
  int points = 0;        // contour points in the fit
};

struct HeapAngles {
  SideAngle px, mx, py, my;  // +X, -X, +Y, -Y sides
  // Every side of every view: view k gives sides 2k (towards azimuth k * 180 deg / views) and 2k + 1.
  std::vector<SideAngle> sides;
  double mean_deg = 0;     // mean over all sides that could be measured (NaN if none)
  double heap_height = 0;  // m, highest sphere top above the floor
};

// `centres` and `radii` are the member spheres of the heap, in world coordinates.
HeapAngles measure_heap_angles(const std::vector<dem::Vec3>& centres, const std::vector<double>& radii,
                               const HeapAngleSettings& settings = {});

}  // namespace demcal::experiments
