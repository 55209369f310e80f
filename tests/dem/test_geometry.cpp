// Wall geometries against closed-form distances: planes, plates, cylinders, meshes (edge and vertex
// de-duplication, concave corners), STL round trips and the screw auger's helicoid.
#include <unistd.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "dem/geometry/closest_point_triangle.hpp"
#include "dem/geometry/cylinder.hpp"
#include "dem/geometry/mesh_builders.hpp"
#include "dem/geometry/plane.hpp"
#include "dem/geometry/rectangle.hpp"
#include "dem/geometry/stl.hpp"
#include "dem/geometry/triangle_mesh.hpp"

using namespace demcal::dem;

namespace {

std::vector<WallHit> hits_of(const WallGeometry& g, const Vec3& centre, double radius, double range = 0.0) {
  std::vector<WallHit> out;
  g.query(centre, radius, range, out);
  return out;
}

bool near(const Vec3& a, const Vec3& b, double tol = 1e-12) { return (a - b).norm() <= tol; }

// One directory per test case: ctest runs the cases of this executable in parallel processes.
std::filesystem::path scratch_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("demcal-test-geometry-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// Two triangles over the unit square sharing the diagonal (0,0,0)-(1,1,0).
TriangleMesh unit_square() {
  return TriangleMesh({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, {{0, 1, 2}, {0, 2, 3}});
}

// Floor z = 0 (0<=x<=1) and wall x = 0 (0<=z<=1) meeting in a concave edge along y.
TriangleMesh l_shape() {
  return TriangleMesh({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {0, 1, 1}},
                      {{0, 1, 2}, {0, 2, 3}, {0, 3, 5}, {0, 5, 4}});
}

double distance_to_box(const Vec3& p, const Vec3& lo, const Vec3& hi) {
  return (p - p.cwiseMax(lo).cwiseMin(hi)).norm();
}

}  // namespace

TEST_CASE("plane: gap, normal and one-sidedness", "[geometry]") {
  const PlaneGeometry floor(Vec3(0, 0, 0), Vec3(0, 0, 2));
  const double r = 0.1;

  auto h = hits_of(floor, {0.3, -0.2, 0.15}, r, 0.1);
  REQUIRE(h.size() == 1);
  CHECK(h[0].gap == Approx(0.05));
  CHECK(near(h[0].normal, Vec3(0, 0, 1)));
  CHECK(near(h[0].point, Vec3(0.3, -0.2, 0)));
  CHECK(h[0].feature == 0);

  h = hits_of(floor, {0, 0, 0.05}, r);
  REQUIRE(h.size() == 1);
  CHECK(h[0].gap == Approx(-0.05));

  // Outside the skin, then inside a wider one.
  CHECK(hits_of(floor, {0, 0, 0.5}, r, 0.1).empty());
  h = hits_of(floor, {0, 0, 0.5}, r, 0.5);
  REQUIRE(h.size() == 1);
  CHECK(h[0].gap == Approx(0.4));

  // Behind the plane by less than the radius: still pushed back out; by more: passed through.
  h = hits_of(floor, {0, 0, -0.05}, r);
  REQUIRE(h.size() == 1);
  CHECK(h[0].gap == Approx(-0.15));
  CHECK(near(h[0].normal, Vec3(0, 0, 1)));
  CHECK(hits_of(floor, {0, 0, -0.15}, r, 1.0).empty());

  const Vec3 n = Vec3(1, 1, 0).normalized();
  const Vec3 p0(1, 2, 3);
  const PlaneGeometry tilted(p0, Vec3(3, 3, 0));
  const Vec3 tangent = Vec3(0, 0, 1) + Vec3(1, -1, 0);
  CHECK(hits_of(tilted, p0 + 0.3 * n + tangent, r).empty());  // gap 0.2 beyond a zero skin
  h = hits_of(tilted, p0 + 0.3 * n + tangent, r, 0.21);
  REQUIRE(h.size() == 1);
  CHECK(h[0].gap == Approx(0.2));
  CHECK(near(h[0].normal, n));
  CHECK(near(h[0].point, p0 + tangent));

  CHECK_THROWS_WITH(PlaneGeometry(p0, Vec3::Zero()), Catch::Contains("normal"));
}

TEST_CASE("rectangle: face, edge, corner and beyond", "[geometry]") {
  // u_axis with an out-of-plane part: only its in-plane direction counts.
  const RectangleGeometry plate(Vec3(0, 0, 0), Vec3(0, 0, 1), Vec3(2, 0, 0.5), 1.0, 0.5);
  CHECK(near(plate.u_axis(), Vec3(1, 0, 0)));
  CHECK(near(plate.v_axis(), Vec3(0, 1, 0)));
  const double r = 0.1;

  auto h = hits_of(plate, {0.3, 0.2, 0.2}, r, 0.2);
  REQUIRE(h.size() == 1);
  CHECK(h[0].gap == Approx(0.1));
  CHECK(near(h[0].normal, Vec3(0, 0, 1)));
  CHECK(near(h[0].point, Vec3(0.3, 0.2, 0)));

  h = hits_of(plate, {0.3, 0.2, -0.2}, r, 0.2);  // two-sided
  REQUIRE(h.size() == 1);
  CHECK(h[0].gap == Approx(0.1));
  CHECK(near(h[0].normal, Vec3(0, 0, -1)));

  // Beyond the +u edge: closest point on the rim, 3-4-5 offset.
  h = hits_of(plate, {1.3, 0.2, 0.4}, r, 0.5);
  REQUIRE(h.size() == 1);
  CHECK(near(h[0].point, Vec3(1, 0.2, 0)));
  CHECK(h[0].gap == Approx(0.4));
  CHECK(near(h[0].normal, Vec3(0.6, 0, 0.8)));

  // Beyond the (+u, +v) corner.
  h = hits_of(plate, {1.2, 0.7, 0.1}, r, 0.5);
  REQUIRE(h.size() == 1);
  CHECK(near(h[0].point, Vec3(1, 0.5, 0)));
  CHECK(h[0].gap == Approx(0.2));
  CHECK(near(h[0].normal, Vec3(0.2, 0.2, 0.1) / 0.3));

  // Level with the plate, beyond the rim: only the edge can be touched.
  h = hits_of(plate, {-1.05, 0, 0}, r);
  REQUIRE(h.size() == 1);
  CHECK(h[0].gap == Approx(-0.05));
  CHECK(near(h[0].normal, Vec3(-1, 0, 0)));
  CHECK(hits_of(plate, {1.2, 0.7, 0.1}, r, 0.1).empty());
  CHECK(hits_of(plate, {0, 0, 0.5}, r, 0.3).empty());

  const Aabb box = plate.bounds();
  CHECK(near(box.lo, Vec3(-1, -0.5, 0)));
  CHECK(near(box.hi, Vec3(1, 0.5, 0)));
}

TEST_CASE("cylinder: inside, outside, two-sided and rim", "[geometry]") {
  const double r = 0.1;
  const CylinderGeometry tube(Vec3(0, 0, 0), Vec3(0, 0, 3), 1.0, 0.0, 2.0);

  auto h = hits_of(tube, {0.5, 0, 1}, r, 1.0);
  REQUIRE(h.size() == 1);
  CHECK(h[0].gap == Approx(0.4));
  CHECK(near(h[0].normal, Vec3(-1, 0, 0)));
  CHECK(near(h[0].point, Vec3(1, 0, 1)));

  const Vec3 diagonal = Vec3(1, 1, 0).normalized();
  h = hits_of(tube, 0.95 * diagonal + Vec3(0, 0, 0.5), r);
  REQUIRE(h.size() == 1);
  CHECK(h[0].gap == Approx(-0.05));
  CHECK(near(h[0].normal, -diagonal));

  // Centre just through the shell: one-sided pulls it back in; beyond a radius it is let go.
  h = hits_of(tube, {1.05, 0, 1}, r);
  REQUIRE(h.size() == 1);
  CHECK(h[0].gap == Approx(-0.15));
  CHECK(near(h[0].normal, Vec3(-1, 0, 0)));
  CHECK(hits_of(tube, {1.2, 0, 1}, r, 1.0).empty());

  const CylinderGeometry sheet(Vec3(0, 0, 0), Vec3(0, 0, 1), 1.0, 0.0, 2.0, true, true);
  h = hits_of(sheet, {1.05, 0, 1}, r);
  REQUIRE(h.size() == 1);
  CHECK(h[0].gap == Approx(-0.05));
  CHECK(near(h[0].normal, Vec3(1, 0, 0)));
  h = hits_of(sheet, {0.95, 0, 1}, r);
  REQUIRE(h.size() == 1);
  CHECK(near(h[0].normal, Vec3(-1, 0, 0)));

  const CylinderGeometry shaft(Vec3(0, 0, 0), Vec3(0, 0, 1), 1.0, 0.0, 2.0, false);
  h = hits_of(shaft, {0, 1.3, 1}, r, 1.0);
  REQUIRE(h.size() == 1);
  CHECK(h[0].gap == Approx(0.2));
  CHECK(near(h[0].normal, Vec3(0, 1, 0)));
  CHECK(hits_of(shaft, {0, 0.5, 1}, r, 1.0).empty());

  // Below the lower end, inside the radius: the rim circle is the closest point.
  h = hits_of(tube, {0.8, 0, -0.3}, r, 1.0);
  REQUIRE(h.size() == 1);
  CHECK(near(h[0].point, Vec3(1, 0, 0)));
  CHECK(h[0].gap == Approx(std::sqrt(0.13) - r));
  CHECK(near(h[0].normal, Vec3(-0.2, 0, -0.3) / std::sqrt(0.13)));
  // Above the upper end, outside the radius.
  h = hits_of(tube, {0, -1.3, 2.4}, r, 1.0);
  REQUIRE(h.size() == 1);
  CHECK(near(h[0].point, Vec3(0, -1, 2)));
  CHECK(h[0].gap == Approx(0.5 - r));
  // On the axis below the cylinder, farther than the rim: nothing.
  CHECK(hits_of(tube, {0, 0, -0.5}, r, 0.5).empty());

  // Axis along x from x = 1 to 3: the circle spans the full radius in y and z.
  const CylinderGeometry along_x(Vec3(1, 0, 0), Vec3(2, 0, 0), 0.5, 0.0, 2.0);
  const Aabb b = along_x.bounds();
  CHECK(near(b.lo, Vec3(1, -0.5, -0.5)));
  CHECK(near(b.hi, Vec3(3, 0.5, 0.5)));
  std::vector<Vec3> v;
  std::vector<std::array<int, 3>> t;
  along_x.triangulate(v, t);
  for (const Vec3& p : v) CHECK(std::hypot(p.y(), p.z()) == Approx(0.5));
}

TEST_CASE("closest point on a triangle: regions", "[geometry]") {
  const Vec3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  auto cp = closest_point_on_triangle({0.2, 0.3, 1}, a, b, c);
  CHECK(cp.region == TriangleRegion::kFace);
  CHECK(near(cp.point, Vec3(0.2, 0.3, 0)));
  cp = closest_point_on_triangle({0.5, -1, 0.5}, a, b, c);
  CHECK(cp.region == TriangleRegion::kEdge);
  CHECK(cp.first == 0);
  CHECK(cp.second == 1);
  CHECK(near(cp.point, Vec3(0.5, 0, 0)));
  cp = closest_point_on_triangle({1, 1, 0.3}, a, b, c);
  CHECK(cp.region == TriangleRegion::kEdge);
  CHECK(near(cp.point, Vec3(0.5, 0.5, 0)));
  cp = closest_point_on_triangle({-1, -2, 0.3}, a, b, c);
  CHECK(cp.region == TriangleRegion::kVertex);
  CHECK(cp.first == 0);
  cp = closest_point_on_triangle({0.1, 3, 0}, a, b, c);
  CHECK(cp.region == TriangleRegion::kVertex);
  CHECK(cp.first == 2);
  // Projection on the hypotenuse itself is snapped to the edge.
  cp = closest_point_on_triangle({0.25, 0.75, 0.4}, a, b, c);
  CHECK(cp.region == TriangleRegion::kEdge);
}

TEST_CASE("mesh: shared diagonal and shared vertex give one hit", "[geometry]") {
  const TriangleMesh square = unit_square();
  const double r = 0.1;

  for (const Vec3& over_diagonal : {Vec3(0.5, 0.5, 0.05), Vec3(0.3, 0.3, 0.08), Vec3(0.7, 0.7, 0.02)}) {
    const auto h = hits_of(square, over_diagonal, r, 0.1);
    REQUIRE(h.size() == 1);
    CHECK(h[0].gap == Approx(over_diagonal.z() - r));
    CHECK(near(h[0].normal, Vec3(0, 0, 1)));
    CHECK(h[0].feature == 0);  // the lower triangle index wins a tie
  }
  for (const Vec3& over_vertex : {Vec3(0, 0, 0.05), Vec3(1, 1, 0.05)}) {
    const auto h = hits_of(square, over_vertex, r, 0.1);
    REQUIRE(h.size() == 1);
    CHECK(h[0].gap == Approx(-0.05));
  }
  // Over one face near the diagonal: the neighbour's edge point is farther and is not a contact.
  auto h = hits_of(square, {0.6, 0.5, 0.05}, r, 0.1);
  REQUIRE(h.size() == 1);
  CHECK(h[0].feature == 0);
  CHECK(h[0].gap == Approx(-0.05));
  // Beyond an outer edge, level with the plate.
  h = hits_of(square, {1.05, 0.5, 0}, r);
  REQUIRE(h.size() == 1);
  CHECK(near(h[0].normal, Vec3(1, 0, 0)));
  CHECK(h[0].gap == Approx(-0.05));
  // Beyond the corner shared by both triangles.
  h = hits_of(square, {-0.06, -0.08, 0}, r);
  REQUIRE(h.size() == 1);
  CHECK(h[0].gap == Approx(0.0).margin(1e-12));
  CHECK(hits_of(square, {0.5, 0.5, 0.3}, r, 0.1).empty());
}

TEST_CASE("mesh: a fan of thin triangles gives one hit anywhere over it", "[geometry]") {
  // Sixteen triangles meet at the disc centre, so a sphere near it sees many edges and the apex.
  const TriangleMesh disc = disc_mesh(1.0, 0.0, 16);
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const double r = 0.2;
  int tested = 0;
  for (int i = 0; i < 2000; ++i) {
    Vec3 c(unit(rng), unit(rng), 0.0);
    if (i < 20) c = Vec3(1e-3 * unit(rng), 1e-3 * unit(rng), 0.0);  // crowd the apex
    if (c.norm() > 0.9) continue;                                   // stay inside the inscribed polygon
    c.z() = 0.15 + 0.1 * unit(rng);
    const auto h = hits_of(disc, c, r, 0.2);
    REQUIRE(h.size() == 1);
    CHECK(h[0].gap == Approx(c.z() - r).margin(1e-12));
    CHECK(near(h[0].normal, Vec3(0, 0, 1), 1e-9));
    ++tested;
  }
  CHECK(tested > 1000);
}

TEST_CASE("mesh: a concave corner gives one hit per face", "[geometry]") {
  const TriangleMesh corner = l_shape();
  const double r = 0.1;
  auto h = hits_of(corner, {0.08, 0.5, 0.09}, r);
  REQUIRE(h.size() == 2);
  std::sort(h.begin(), h.end(), [](const WallHit& a, const WallHit& b) { return a.gap < b.gap; });
  CHECK(h[0].gap == Approx(-0.02));
  CHECK(near(h[0].normal, Vec3(1, 0, 0)));
  CHECK(h[1].gap == Approx(-0.01));
  CHECK(near(h[1].normal, Vec3(0, 0, 1)));
  // Clear of the wall: only the floor.
  h = hits_of(corner, {0.5, 0.5, 0.09}, r);
  REQUIRE(h.size() == 1);
  CHECK(near(h[0].normal, Vec3(0, 0, 1)));
  // Over the convex outer side of the corner edge (x < 0, z < 0): one edge contact.
  h = hits_of(corner, {-0.06, 0.5, -0.08}, r, 0.01);
  REQUIRE(h.size() == 1);
  CHECK(near(h[0].point, Vec3(0, 0.5, 0)));
  CHECK(h[0].gap == Approx(0.0).margin(1e-12));
}

TEST_CASE("mesh: facets of a curved surface are touched once, a designed corner twice", "[geometry]") {
  // 32 facets: neighbours meet at 11.25 degrees, inside the default smooth angle of 20 degrees.
  const TriangleMesh tube = cylinder_shell_mesh(1.0, 0.0, 1.0, 32);
  const TriangleMesh faceted(tube.vertices(), tube.triangles(), 0.0, 0.0);
  // Inside, next to the crease at angle 0: both facets' planes are within the sphere's radius.
  const Vec3 centre(0.9, 0.002, 0.5);
  const double r = 0.1;
  const double apothem = std::cos(kPi / 32);
  double deepest = 1.0;
  for (double facet_angle : {kPi / 32, -kPi / 32}) {
    const Vec3 facet_normal(std::cos(facet_angle), std::sin(facet_angle), 0);
    deepest = std::min(deepest, apothem - centre.dot(facet_normal) - r);
  }
  const auto both = hits_of(faceted, centre, r);
  REQUIRE(both.size() == 2);
  const auto once = hits_of(tube, centre, r);
  REQUIRE(once.size() == 1);
  CHECK(once[0].gap == Approx(deepest).margin(1e-12));
  CHECK(tube.smooth_angle() == Approx(TriangleMesh::kDefaultSmoothAngle));
  CHECK_THROWS_WITH(TriangleMesh(tube.vertices(), tube.triangles(), 0.0, 2.0),
                    Catch::Contains("smooth_angle"));
}

TEST_CASE("mesh: a box mesh matches the analytic box", "[geometry]") {
  const Vec3 lo(0, 0, 0), hi(1, 2, 3);
  const TriangleMesh box = box_mesh(lo, hi);
  REQUIRE(box.triangle_count() == 12);
  CHECK(box_mesh(lo, hi, true).triangle_count() == 10);
  for (std::size_t t = 0; t < box.triangle_count(); ++t) {
    const auto& tri = box.triangles()[t];
    const Vec3 centroid = (box.vertices()[tri[0]] + box.vertices()[tri[1]] + box.vertices()[tri[2]]) / 3.0;
    CHECK(box.triangle_normal(static_cast<int>(t)).dot(centroid - Vec3(0.5, 1, 1.5)) > 0.0);  // outward
  }

  std::mt19937 rng(7);
  std::uniform_real_distribution<double> coord(-0.5, 3.5);
  const double r = 0.2, range = 0.1;
  int outside = 0, inside = 0;
  for (int i = 0; i < 3000; ++i) {
    const Vec3 c(coord(rng) / 3.5 * 1.5 - 0.25, coord(rng) / 3.5 * 2.5 - 0.25, coord(rng));
    const bool is_inside = (c.array() > lo.array()).all() && (c.array() < hi.array()).all();
    const auto h = hits_of(box, c, r, range);
    if (!is_inside) {
      // Convex from outside: the single closest point of the box.
      const double d = distance_to_box(c, lo, hi);
      if (d - r >= range) {
        CHECK(h.empty());
        continue;
      }
      REQUIRE(h.size() == 1);
      CHECK(h[0].gap == Approx(d - r).margin(1e-12));
      CHECK(near(h[0].point, c.cwiseMax(lo).cwiseMin(hi), 1e-12));
      ++outside;
    } else {
      // Concave from inside: one contact per face within reach, at the projection onto it.
      std::vector<double> expected;
      for (int axis = 0; axis < 3; ++axis) {
        for (double face : {lo[axis], hi[axis]}) {
          const double d = std::abs(c[axis] - face);
          if (d - r < range) expected.push_back(d - r);
        }
      }
      REQUIRE(h.size() == expected.size());
      std::vector<double> got;
      for (const auto& hit : h) got.push_back(hit.gap);
      std::sort(expected.begin(), expected.end());
      std::sort(got.begin(), got.end());
      for (std::size_t k = 0; k < got.size(); ++k) CHECK(got[k] == Approx(expected[k]).margin(1e-12));
      if (!h.empty()) ++inside;
    }
  }
  CHECK(outside > 200);
  CHECK(inside > 200);
}

TEST_CASE("mesh: explicit grid cell gives the same hits", "[geometry]") {
  ScrewSpec spec;
  spec.length = 0.16;
  const TriangleMesh coarse = screw_auger_mesh(spec);
  const TriangleMesh fine(coarse.vertices(), coarse.triangles(), 0.002);
  CHECK(fine.cell_size() == Approx(0.002));
  CHECK(fine.grid_dimensions()[2] >= 80);
  const auto by_feature = [](std::vector<WallHit> h) {
    std::sort(h.begin(), h.end(), [](const WallHit& x, const WallHit& y) { return x.feature < y.feature; });
    return h;
  };
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.045, 0.045), z(-0.01, 0.17);
  for (int i = 0; i < 500; ++i) {
    const Vec3 c(u(rng), u(rng), z(rng));
    const auto a = by_feature(hits_of(coarse, c, 0.004, 0.002));
    const auto b = by_feature(hits_of(fine, c, 0.004, 0.002));
    REQUIRE(a.size() == b.size());
    for (std::size_t k = 0; k < a.size(); ++k) {
      CHECK(a[k].feature == b[k].feature);
      CHECK(a[k].gap == b[k].gap);
    }
  }
  CHECK_THROWS_WITH(TriangleMesh({{0, 0, 0}, {1, 0, 0}}, {{0, 1, 2}}), Catch::Contains("vertex 2"));
}

TEST_CASE("builders: plate, shells, funnel; moved and merged meshes", "[geometry]") {
  // A subdivided plate mesh against the analytic plate: the closest point of a flat plate is unique.
  const Vec3 centre(0.1, -0.2, 0.3), normal(0, 1, 1), u_axis(1, 0, 0);
  const RectangleGeometry plate(centre, normal, u_axis, 0.4, 0.25);
  const TriangleMesh plate_mesh = rectangle_mesh(centre, normal, u_axis, 0.4, 0.25, 4, 3);
  CHECK(plate_mesh.triangle_count() == 24);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  int touching = 0;
  for (int i = 0; i < 1000; ++i) {
    const Vec3 c = centre + 0.6 * Vec3(unit(rng), unit(rng), unit(rng));
    const auto exact = hits_of(plate, c, 0.05, 0.1);
    const auto mesh = hits_of(plate_mesh, c, 0.05, 0.1);
    REQUIRE(mesh.size() == exact.size());
    if (exact.empty()) continue;
    CHECK(mesh[0].gap == Approx(exact[0].gap).margin(1e-12));
    CHECK(near(mesh[0].normal, exact[0].normal, 1e-9));
    ++touching;
  }
  CHECK(touching > 50);

  const TriangleMesh shell = cylinder_shell_mesh(0.5, -1.0, 1.0, 24, 3);
  CHECK(shell.triangle_count() == std::size_t{24} * 3 * 2);
  for (const Vec3& v : shell.vertices()) CHECK(std::hypot(v.x(), v.y()) == Approx(0.5));
  for (std::size_t t = 0; t < shell.triangle_count(); ++t) {
    const auto& tri = shell.triangles()[t];
    const Vec3 mid = (shell.vertices()[tri[0]] + shell.vertices()[tri[1]] + shell.vertices()[tri[2]]) / 3.0;
    CHECK(shell.triangle_normal(static_cast<int>(t)).dot(Vec3(mid.x(), mid.y(), 0)) > 0.0);  // outward
  }

  // Funnel narrowing downwards to an apex: vertices on r(z), outward normals point down-and-out.
  const TriangleMesh funnel = cone_shell_mesh(0.0, 0.3, 0.0, 0.4, 16);
  CHECK(funnel.triangle_count() == 16);
  for (const Vec3& v : funnel.vertices())
    CHECK(std::hypot(v.x(), v.y()) == Approx(0.75 * v.z()).margin(1e-15));
  // A facet through the apex and a chord rises with slope 0.75 cos(pi/16) (the chord's mid-point
  // lies inside the circle), so its outward normal points down by that much.
  const double facet_slope = 0.75 * std::cos(kPi / 16);
  for (std::size_t t = 0; t < funnel.triangle_count(); ++t) {
    const Vec3& n = funnel.triangle_normal(static_cast<int>(t));
    CHECK(n.z() == Approx(-facet_slope / std::hypot(1.0, facet_slope)));
  }

  // Moving a mesh moves its contacts; merging keeps every part's contacts.
  const TriangleMesh box = box_mesh(Vec3(0, 0, 0), Vec3(1, 1, 1));
  const Mat3 rotation = Eigen::AngleAxisd(0.5, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  const Vec3 shift(3, -1, 2);
  const TriangleMesh moved = box.transformed(rotation, shift, 2.0);
  const Vec3 local(1.1, 0.5, 0.4);
  const auto before = hits_of(box, local, 0.2);
  const auto after = hits_of(moved, rotation * (2.0 * local) + shift, 0.4);
  REQUIRE(before.size() == 1);
  REQUIRE(after.size() == 1);
  CHECK(after[0].gap == Approx(2.0 * before[0].gap));
  CHECK(near(after[0].normal, rotation * before[0].normal, 1e-12));
  const TriangleMesh both = merge_meshes({&box, &moved});
  CHECK(both.triangle_count() == 24);
  CHECK(hits_of(both, local, 0.2).size() == 1);
  CHECK(hits_of(both, rotation * (2.0 * local) + shift, 0.4).size() == 1);
}

TEST_CASE("STL: binary and ASCII round trips, scale and welding", "[geometry][stl]") {
  const auto dir = scratch_dir("stl");
  ScrewSpec spec;
  spec.length = 0.1;
  spec.segments_per_turn = 24;
  const TriangleMesh original = screw_auger_mesh(spec);

  const auto same_triangles = [&](const TriangleMesh& read, double tol) {
    REQUIRE(read.triangle_count() == original.triangle_count());
    CHECK(read.vertices().size() == original.vertices().size());
    for (std::size_t t = 0; t < read.triangle_count(); ++t) {
      for (int k = 0; k < 3; ++k) {
        const Vec3& p = read.vertices()[read.triangles()[t][k]];
        const Vec3& q = original.vertices()[original.triangles()[t][k]];
        if (!near(p, q, tol)) FAIL("triangle " << t << " corner " << k << " moved");
      }
    }
  };

  const std::string ascii = (dir / "auger_ascii.stl").string();
  write_stl_ascii(ascii, original.vertices(), original.triangles(), "auger");
  const StlData ascii_data = read_stl_data(ascii);
  CHECK_FALSE(ascii_data.binary);
  CHECK(ascii_data.degenerate_dropped == 0);
  same_triangles(read_stl(ascii), 0.0);  // shortest round-trip text is exact

  const std::string binary = (dir / "auger_binary.stl").string();
  write_stl_binary(binary, original.vertices(), original.triangles());
  CHECK(std::filesystem::file_size(binary) == 84 + 50 * original.triangle_count());
  CHECK(read_stl_data(binary).binary);
  same_triangles(read_stl(binary), 1e-8);  // float32 coordinates

  const TriangleMesh in_m = read_stl(ascii, 0.001);
  CHECK(near(in_m.vertices()[5], 0.001 * read_stl(ascii).vertices()[5], 1e-15));

  // A binary file whose header begins with "solid" is still binary (decided by its size).
  const std::string tricky = (dir / "solid_header.stl").string();
  {
    std::ofstream out(tricky, std::ios::binary);
    char header[80] = "solid but really binary";
    out.write(header, 80);
    const std::uint32_t n = 1;
    out.write(reinterpret_cast<const char*>(&n), 4);
    const float record[12] = {0, 0, 1, 0, 0, 0, 2, 0, 0, 0, 3, 0};
    out.write(reinterpret_cast<const char*>(record), sizeof record);
    const std::uint16_t attribute = 0;
    out.write(reinterpret_cast<const char*>(&attribute), 2);
  }
  const StlData one = read_stl_data(tricky);
  CHECK(one.binary);
  REQUIRE(one.triangles.size() == 1);
  CHECK(near(one.vertices[one.triangles[0][2]], Vec3(0, 3, 0)));

  // Hand-written ASCII: upper-case keywords, a repeated corner welded, a degenerate facet dropped.
  const std::string hand = (dir / "hand.stl").string();
  {
    std::ofstream out(hand);
    out << "SOLID square\n"
           "facet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex 1 0 0\n  vertex 1 1 0\n "
           "endloop\nendfacet\n"
           "facet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex 1 1 0\n  vertex 0 1 0\n "
           "endloop\nendfacet\n"
           "facet normal 0 0 0\n outer loop\n  vertex 0 0 0\n  vertex 0 0 0\n  vertex 0 1 0\n "
           "endloop\nendfacet\n"
           "endsolid square\n";
  }
  const StlData square = read_stl_data(hand);
  CHECK(square.facets_in_file == 3);
  CHECK(square.degenerate_dropped == 1);
  CHECK(square.vertices.size() == 4);
  REQUIRE(square.triangles.size() == 2);
  CHECK(square.triangles[1][0] == square.triangles[0][0]);

  // Errors name the file and say what is wrong.
  const std::string broken = (dir / "broken.stl").string();
  {
    std::ofstream out(broken);
    out << "solid x\nfacet normal 0 0 1\n outer loop\n  vertex 0 0 zero\n";
  }
  CHECK_THROWS_WITH(read_stl_data(broken),
                    Catch::Contains("broken.stl") && Catch::Contains("line 4") && Catch::Contains("zero"));
  const std::string truncated = (dir / "truncated.stl").string();
  {
    std::ofstream out(truncated, std::ios::binary);
    char header[80] = "binary";
    out.write(header, 80);
    const std::uint32_t n = 10;
    out.write(reinterpret_cast<const char*>(&n), 4);
  }
  CHECK_THROWS_WITH(read_stl_data(truncated), Catch::Contains("truncated.stl") && Catch::Contains("584"));
  CHECK_THROWS_WITH(read_stl_data((dir / "missing.stl").string()), Catch::Contains("missing.stl"));
  std::filesystem::remove_all(dir);
}

TEST_CASE("screw: blade on the helicoid, shaft and a contact on the upper face", "[geometry][screw]") {
  ScrewSpec spec;  // the study's auger: D 80 mm, shaft 32 mm, pitch 80 mm, blade 3.5 mm
  spec.length = 0.24;
  const double r_in = spec.shaft_diameter / 2, r_out = spec.blade_outer_diameter / 2;
  const double lead = spec.pitch / (2 * kPi), half_t = spec.blade_thickness / 2;
  const TriangleMesh blade = screw_blade_mesh(spec);

  double r_min = 1e9, r_max = 0;
  for (const Vec3& v : blade.vertices()) {
    const double r = std::hypot(v.x(), v.y());
    r_min = std::min(r_min, r);
    r_max = std::max(r_max, r);
    CHECK(v.z() >= -1e-12);
    CHECK(v.z() <= spec.length + 1e-12);
    // z - lead*phi must be +-t/2 modulo the pitch (phi = atan2 is known only modulo 2 pi).
    const double phi = std::atan2(v.y(), v.x());
    bool on_helix = false;
    for (double offset : {half_t, -half_t}) {
      const double turns = (v.z() - offset - lead * phi) / spec.pitch;
      on_helix = on_helix || std::abs(turns - std::round(turns)) * spec.pitch < 1e-12;
    }
    if (!on_helix) FAIL("vertex (" << v.transpose() << ") is off the helicoid faces");
  }
  CHECK(r_min == Approx(r_in));
  CHECK(r_max == Approx(r_out));

  const TriangleMesh shaft = screw_shaft_mesh(spec);
  for (const Vec3& v : shaft.vertices()) {
    const double r = std::hypot(v.x(), v.y());
    CHECK((r == Approx(r_in) || r < 1e-15));
  }
  const TriangleMesh auger = screw_auger_mesh(spec);
  CHECK(auger.triangle_count() == blade.triangle_count() + shaft.triangle_count());

  // Spheres above the upper face at gap g along the helicoid normal
  // n = (e_z - (lead/r) e_phi) / sqrt(1 + (lead/r)^2), away from shaft and rim.
  const double dphi = 2 * kPi / spec.segments_per_turn;
  const double dr = (r_out - r_in) / spec.radial_segments;
  const double phi_begin = half_t / lead;
  const double radius = 0.004, gap = 0.001, range = 0.002;
  const auto true_normal = [&](double phi, double r) {
    const Vec3 e_phi(-std::sin(phi), std::cos(phi), 0);
    return Vec3((Vec3::UnitZ() - (lead / r) * e_phi).normalized());
  };
  const auto surface = [&](double phi, double r) {
    return Vec3(r * std::cos(phi), r * std::sin(phi), lead * phi + half_t);
  };
  // Facets through points of the surface deviate from it by at most about kappa d^2 / 8
  // (kappa = lead / (r^2 + lead^2) the helicoid's principal curvature, d the facet diameter); 2x margin.
  const double d_max = std::hypot(dr, r_out * dphi);
  const double r_low = r_in + radius + range + gap;
  const double r_high = r_out - radius - range - gap;
  const double chordal = lead / (r_low * r_low + lead * lead) * d_max * d_max / 4;
  // The facet normal stays within the spread of the true normals over its cell; 1.5x margin.
  const double spread = std::acos(true_normal(0, r_low).dot(true_normal(dphi, r_low + dr)));

  std::mt19937 rng(11);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int i = 0; i < 400; ++i) {
    const double phi = phi_begin + (1.0 + 0.8 * unit(rng)) * 2 * kPi;
    const double r = r_low + (r_high - r_low) * unit(rng);
    const Vec3 n = true_normal(phi, r);
    const auto h = hits_of(auger, surface(phi, r) + (radius + gap) * n, radius, range);
    REQUIRE(h.size() == 1);  // the facets of the helicoid are one surface
    CHECK(h[0].gap == Approx(gap).margin(chordal));
    CHECK(std::acos(std::min(1.0, h[0].normal.dot(n))) < 1.5 * spread);
    CHECK(h[0].normal.z() > std::cos(std::atan(lead / r) + 1.5 * spread));  // near +z, tilted by the helix
  }
  // Just under the blade the sphere sees the lower face.
  const double phi = phi_begin + 2 * kPi + 0.3;
  const double r = 0.5 * (r_low + r_high);
  const auto under =
      hits_of(auger, surface(phi, r) - Vec3(0, 0, spec.blade_thickness + radius + gap), radius, range);
  REQUIRE(under.size() == 1);
  CHECK(under[0].normal.z() < -std::cos(std::atan(lead / r) + 1.5 * spread));

  CHECK_THROWS_WITH(screw_blade_mesh(ScrewSpec{0.03, 0.032}), Catch::Contains("blade_outer_diameter"));
}
