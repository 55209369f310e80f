#include "dem/mass_properties.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace demcal::dem {

namespace {

// Raw moments of the occupied volume, in units of length^k times the column area left out.
struct ColumnMoments {
  double v = 0, x = 0, y = 0, z = 0;
  double xx = 0, yy = 0, zz = 0, xy = 0, xz = 0, yz = 0;

  void add(const ColumnMoments& o) {
    v += o.v, x += o.x, y += o.y, z += o.z;
    xx += o.xx, yy += o.yy, zz += o.zz, xy += o.xy, xz += o.xz, yz += o.yz;
  }
};

struct Chord {
  long column;
  double z_low, z_high;
};

// Reused between rows: chords grouped by column with a counting sort (rows hold many chords, columns few).
struct ChordBuckets {
  std::vector<std::size_t> starts;
  std::vector<Chord> grouped;
};

// A column of side h stands for the prism it covers, so x^2 over it carries the cell's own h^2/12;
// along z the merged chords are integrated exactly.
void add_merged_chords(const std::vector<Chord>& chords, double x, const std::vector<double>& column_y,
                       double h, ChordBuckets& buckets, ColumnMoments& out) {
  const std::size_t columns = column_y.size();
  buckets.starts.assign(columns + 1, 0);
  for (const Chord& c : chords) ++buckets.starts[static_cast<std::size_t>(c.column) + 1];
  for (std::size_t j = 0; j < columns; ++j) buckets.starts[j + 1] += buckets.starts[j];
  buckets.grouped.resize(chords.size());
  {
    std::vector<std::size_t> fill(buckets.starts.begin(), buckets.starts.end() - 1);
    for (const Chord& c : chords) buckets.grouped[fill[static_cast<std::size_t>(c.column)]++] = c;
  }

  const double cell_second = h * h / 12.0;
  auto flush = [&](std::size_t column, double a, double b) {
    const double y = column_y[column];
    const double l = b - a, l1 = (b * b - a * a) / 2.0, l2 = (b * b * b - a * a * a) / 3.0;
    out.v += l;
    out.x += x * l, out.y += y * l, out.z += l1;
    out.xx += (x * x + cell_second) * l, out.yy += (y * y + cell_second) * l, out.zz += l2;
    out.xy += x * y * l, out.xz += x * l1, out.yz += y * l1;
  };
  for (std::size_t j = 0; j < columns; ++j) {
    const auto first = buckets.grouped.begin() + static_cast<std::ptrdiff_t>(buckets.starts[j]);
    const auto last = buckets.grouped.begin() + static_cast<std::ptrdiff_t>(buckets.starts[j + 1]);
    if (first == last) continue;
    std::sort(first, last, [](const Chord& a, const Chord& b) { return a.z_low < b.z_low; });
    double a = first->z_low, b = first->z_high;
    for (auto it = first + 1; it != last; ++it) {
      if (it->z_low > b) {
        flush(j, a, b);
        a = it->z_low;
      }
      b = std::max(b, it->z_high);
    }
    flush(j, a, b);
  }
}

void check_spheres(const std::vector<MemberSphere>& spheres, double density, double voxel) {
  if (spheres.empty()) throw std::invalid_argument("union_of_spheres: the sphere list is empty");
  if (!(density > 0.0) || !std::isfinite(density)) {
    std::ostringstream msg;
    msg << "union_of_spheres: density must be positive and finite, got " << density;
    throw std::invalid_argument(msg.str());
  }
  if (!std::isfinite(voxel)) throw std::invalid_argument("union_of_spheres: voxel must be finite");
  for (std::size_t k = 0; k < spheres.size(); ++k) {
    const auto& s = spheres[k];
    if (!(s.radius > 0.0) || !std::isfinite(s.radius) || !s.offset.allFinite()) {
      std::ostringstream msg;
      msg << "union_of_spheres: sphere " << k << " needs a finite centre and a positive radius, got radius "
          << s.radius;
      throw std::invalid_argument(msg.str());
    }
  }
}

}  // namespace

MassProperties solid_cylinder(double diameter, double length, double density) {
  if (!(diameter > 0.0) || !(length > 0.0) || !(density > 0.0)) {
    std::ostringstream msg;
    msg << "solid_cylinder: diameter, length and density must be positive, got " << diameter << ", " << length
        << ", " << density;
    throw std::invalid_argument(msg.str());
  }
  const double r = diameter / 2.0;
  MassProperties p;
  p.volume = kPi * r * r * length;
  p.mass = density * p.volume;
  const double transverse = p.mass * (3.0 * r * r + length * length) / 12.0;
  p.inertia = Vec3(transverse, transverse, p.mass * r * r / 2.0).asDiagonal();
  return p;
}

MassProperties union_of_spheres(const std::vector<MemberSphere>& spheres, double density, double voxel) {
  check_spheres(spheres, density, voxel);
  Vec3 low = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 high = -low;
  double min_radius = std::numeric_limits<double>::infinity();
  for (const auto& s : spheres) {
    low = low.cwiseMin(s.offset - Vec3::Constant(s.radius));
    high = high.cwiseMax(s.offset + Vec3::Constant(s.radius));
    min_radius = std::min(min_radius, s.radius);
  }
  // Moments are taken about the box centre so that far-off clumps do not lose digits to cancellation.
  const Vec3 origin = (low + high) / 2.0;
  const Vec3 extent = high - low;

  // Default: 24 columns per smallest radius (about 0.1 % on a lone sphere), coarsened so that the grid
  // stays below about four million columns for large sets.
  constexpr double kMaxColumns = 4.0e6;
  double h =
      voxel > 0.0 ? voxel : std::max(min_radius / 24.0, std::sqrt(extent.x() * extent.y() / kMaxColumns));
  const long nx = std::max(1L, static_cast<long>(std::ceil(extent.x() / h)));
  const long ny = std::max(1L, static_cast<long>(std::ceil(extent.y() / h)));
  const double x0 = -0.5 * static_cast<double>(nx) * h;  // grid centred on the box
  const double y0 = -0.5 * static_cast<double>(ny) * h;
  std::vector<double> column_y(static_cast<std::size_t>(ny));
  for (long j = 0; j < ny; ++j)
    column_y[static_cast<std::size_t>(j)] = y0 + (static_cast<double>(j) + 0.5) * h;

  auto clamp_index = [](double v, long n) { return std::clamp(static_cast<long>(std::floor(v)), 0L, n - 1); };
  std::vector<std::vector<std::size_t>> rows(static_cast<std::size_t>(nx));
  for (std::size_t k = 0; k < spheres.size(); ++k) {
    const double cx = spheres[k].offset.x() - origin.x(), r = spheres[k].radius;
    for (long i = clamp_index((cx - r - x0) / h, nx); i <= clamp_index((cx + r - x0) / h, nx); ++i)
      rows[static_cast<std::size_t>(i)].push_back(k);
  }

  ColumnMoments total;
  std::vector<Chord> chords;
  ChordBuckets buckets;
  for (long i = 0; i < nx; ++i) {
    const double x = x0 + (static_cast<double>(i) + 0.5) * h;
    chords.clear();
    for (std::size_t k : rows[static_cast<std::size_t>(i)]) {
      const Vec3 c = spheres[k].offset - origin;
      const double r2 = spheres[k].radius * spheres[k].radius;
      const double dx = x - c.x(), wy2 = r2 - dx * dx;
      if (wy2 <= 0.0) continue;
      const double wy = std::sqrt(wy2);
      for (long j = clamp_index((c.y() - wy - y0) / h, ny); j <= clamp_index((c.y() + wy - y0) / h, ny);
           ++j) {
        const double dy = column_y[static_cast<std::size_t>(j)] - c.y(), wz2 = wy2 - dy * dy;
        if (wz2 <= 0.0) continue;
        const double wz = std::sqrt(wz2);
        chords.push_back({j, c.z() - wz, c.z() + wz});
      }
    }
    ColumnMoments row;
    add_merged_chords(chords, x, column_y, h, buckets, row);
    total.add(row);
  }
  if (!(total.v > 0.0))
    throw std::invalid_argument(
        "union_of_spheres: voxel is too coarse to resolve any sphere (no column hit)");

  const double area = h * h;
  MassProperties p;
  p.volume = total.v * area;
  p.mass = density * p.volume;
  const Vec3 com_local(total.x / total.v, total.y / total.v, total.z / total.v);
  p.centre_of_mass = com_local + origin;
  Mat3 second;  // second moments about the box centre, times density
  second << total.xx, total.xy, total.xz, total.xy, total.yy, total.yz, total.xz, total.yz, total.zz;
  second *= density * area;
  const Mat3 central = second - p.mass * com_local * com_local.transpose();
  p.inertia = central.trace() * Mat3::Identity() - central;
  return p;
}

ClumpTemplate make_clump_from_spheres(const std::vector<MemberSphere>& members, double density,
                                      std::string name, double voxel) {
  const MassProperties p = union_of_spheres(members, density, voxel);
  Eigen::SelfAdjointEigenSolver<Mat3> solver(p.inertia);
  if (solver.info() != Eigen::Success)
    throw std::runtime_error("make_clump_from_spheres: the inertia tensor of clump '" + name +
                             "' could not be diagonalised");
  Mat3 axes = solver.eigenvectors();
  if (axes.determinant() < 0.0) axes.col(2) *= -1.0;  // keep the body frame right-handed

  ClumpTemplate t;
  t.name = std::move(name);
  t.mass = p.mass;
  t.principal_inertia = solver.eigenvalues();
  t.members.reserve(members.size());
  for (const auto& m : members)
    t.members.push_back({axes.transpose() * (m.offset - p.centre_of_mass), m.radius});
  t.update_bounding_radius();
  return t;
}

}  // namespace demcal::dem
