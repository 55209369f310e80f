// ParaView output read back: point counts, array values and the time collection.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "dem/geometry/mesh_builders.hpp"
#include "dem/io/vtk.hpp"

using namespace demcal::dem;

namespace {

std::filesystem::path scratch_dir(const std::string& name) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("demcal-test-vtk-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Integer value of attribute `name="..."` at its first occurrence.
long attribute(const std::string& xml, const std::string& name) {
  const std::string key = name + "=\"";
  const auto at = xml.find(key);
  REQUIRE(at != std::string::npos);
  return std::stol(xml.substr(at + key.size()));
}

// Numbers of the DataArray whose tag holds `anchor` (an attribute), or of the first DataArray
// inside the element `anchor` (a tag such as "<Points>").
std::vector<double> array_after(const std::string& xml, const std::string& anchor) {
  auto at = xml.find(anchor);
  REQUIRE(at != std::string::npos);
  if (anchor.front() == '<') at = xml.find("<DataArray", at);
  REQUIRE(at != std::string::npos);
  at = xml.find('>', at) + 1;
  const auto end = xml.find("</DataArray>", at);
  REQUIRE(end != std::string::npos);
  std::istringstream in(xml.substr(at, end - at));
  std::vector<double> values;
  for (double v; in >> v;) values.push_back(v);
  return values;
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

}  // namespace

TEST_CASE("vtk: spheres with point data read back", "[vtk]") {
  const auto dir = scratch_dir("spheres");
  const std::vector<Vec3> centres{{0, 0, 0}, {1, 2, 3}, {-0.1, 0.25, 1e-7}, {4, 5, 6}, {0.3, 0.3, 0.3}};
  const std::vector<double> radii{0.001, 0.002, 0.0035, 0.001, 1.0 / 3.0};
  const std::vector<double> body{0, 0, 1, 2, 2};
  const std::vector<Vec3> velocity{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}, {-2, 0.5, 0}};
  const auto path = dir / "sub" / "spheres_0001.vtp";  // the directory is created
  write_spheres_vtp(path.string(), centres, radii, {{"body_id", body}}, {{"velocity", velocity}});
  const std::string xml = slurp(path);
  CHECK(xml.rfind("<?xml", 0) == 0);
  CHECK(attribute(xml, "NumberOfPoints") == 5);
  CHECK(attribute(xml, "NumberOfVerts") == 5);

  const auto points = array_after(xml, "<Points>");
  REQUIRE(points.size() == 15);
  for (std::size_t i = 0; i < centres.size(); ++i) {
    for (int k = 0; k < 3; ++k) CHECK(points[3 * i + k] == centres[i][k]);  // shortest exact text
  }
  CHECK(array_after(xml, "Name=\"radius\"") == radii);
  CHECK(array_after(xml, "Name=\"body_id\"") == body);
  const auto v = array_after(xml, "Name=\"velocity\"");
  REQUIRE(v.size() == 15);
  CHECK(v[13] == 0.5);
  CHECK(array_after(xml, "Name=\"offsets\"") == std::vector<double>{1, 2, 3, 4, 5});

  CHECK_THROWS_WITH(write_spheres_vtp((dir / "bad.vtp").string(), centres, radii, {{"speed", {1.0, 2.0}}}),
                    Catch::Contains("speed") && Catch::Contains("2 values") && Catch::Contains("5 spheres"));
  std::filesystem::remove_all(dir);
}

TEST_CASE("vtk: wall mesh and time collection read back", "[vtk]") {
  const auto dir = scratch_dir("mesh");
  const TriangleMesh box = box_mesh(Vec3(0, 0, 0), Vec3(1, 2, 3), true);
  write_mesh_vtp((dir / "box.vtp").string(), box.vertices(), box.triangles());
  const std::string xml = slurp(dir / "box.vtp");
  CHECK(attribute(xml, "NumberOfPoints") == 8);
  CHECK(attribute(xml, "NumberOfPolys") == 10);
  CHECK(array_after(xml, "<Points>").size() == 24);
  const auto connectivity = array_after(xml, "<Polys>");
  REQUIRE(connectivity.size() == 30);
  CHECK(connectivity[4] == box.triangles()[1][1]);
  CHECK(array_after(xml, "Name=\"offsets\"").back() == 30);

  write_pvd((dir / "run.pvd").string(),
            {{0.0, "spheres_0.vtp"}, {0.01, "spheres_1.vtp"}, {0.01, "box_1.vtp", 1}});
  const std::string pvd = slurp(dir / "run.pvd");
  CHECK(count(pvd, "<DataSet ") == 3);
  CHECK(count(pvd, "timestep=\"0.01\"") == 2);
  CHECK(count(pvd, "part=\"1\" file=\"box_1.vtp\"") == 1);
  CHECK(attribute(pvd, "timestep") == 0);
  std::filesystem::remove_all(dir);
}
