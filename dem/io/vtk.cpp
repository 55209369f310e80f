#include "dem/io/vtk.hpp"

#include <charconv>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace demcal::dem {
namespace {

std::ofstream open_output(const std::string& path) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  std::error_code ec;
  if (!parent.empty()) std::filesystem::create_directories(parent, ec);
  std::ofstream out(path, std::ios::out | std::ios::trunc);
  if (!out) throw std::runtime_error("VTK file '" + path + "': cannot be opened for writing");
  return out;
}

void finish(std::ofstream& out, const std::string& path) {
  out.flush();
  if (!out) throw std::runtime_error("VTK file '" + path + "': write error");
}

std::string xml_escaped(const std::string& text) {
  std::string escaped;
  for (char ch : text) {
    switch (ch) {
      case '&':
        escaped += "&amp;";
        break;
      case '<':
        escaped += "&lt;";
        break;
      case '>':
        escaped += "&gt;";
        break;
      case '"':
        escaped += "&quot;";
        break;
      default:
        escaped += ch;
    }
  }
  return escaped;
}

// Shortest text that reads back to the same double.
void append(std::string& line, double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  line.append(buffer, result.ptr);
}
void append(std::string& line, long long value) {
  char buffer[24];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  line.append(buffer, result.ptr);
}

void write_scalars(std::ofstream& out, const std::string& name, const std::vector<double>& values) {
  out << "        <DataArray type=\"Float64\" Name=\"" << xml_escaped(name) << "\" format=\"ascii\">\n";
  std::string line;
  for (std::size_t i = 0; i < values.size(); ++i) {
    line.clear();
    append(line, values[i]);
    line += (i + 1) % 8 == 0 || i + 1 == values.size() ? '\n' : ' ';
    out << line;
  }
  out << "        </DataArray>\n";
}

void write_vectors(std::ofstream& out, const std::string& name, const std::vector<Vec3>& values) {
  out << "        <DataArray type=\"Float64\"";
  if (!name.empty()) out << " Name=\"" << xml_escaped(name) << "\"";
  out << " NumberOfComponents=\"3\" format=\"ascii\">\n";
  std::string line;
  for (const Vec3& v : values) {
    line.clear();
    append(line, v.x());
    line += ' ';
    append(line, v.y());
    line += ' ';
    append(line, v.z());
    line += '\n';
    out << line;
  }
  out << "        </DataArray>\n";
}

void write_integers(std::ofstream& out, const std::string& name, long long count, long long stride,
                    bool offsets) {
  // connectivity 0..count*stride-1 when !offsets, otherwise offsets stride, 2*stride, ...
  out << "        <DataArray type=\"Int64\" Name=\"" << name << "\" format=\"ascii\">\n";
  std::string line;
  for (long long i = 0; i < count; ++i) {
    line.clear();
    append(line, offsets ? (i + 1) * stride : i);
    line += (i + 1) % 16 == 0 || i + 1 == count ? '\n' : ' ';
    out << line;
  }
  out << "        </DataArray>\n";
}

void begin_polydata(std::ofstream& out, std::size_t points, std::size_t verts, std::size_t polys) {
  out << "<?xml version=\"1.0\"?>\n"
      << "<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
      << "  <PolyData>\n"
      << "    <Piece NumberOfPoints=\"" << points << "\" NumberOfVerts=\"" << verts
      << "\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"" << polys << "\">\n";
}

void end_polydata(std::ofstream& out) {
  out << "    </Piece>\n"
      << "  </PolyData>\n"
      << "</VTKFile>\n";
}

}  // namespace

void write_spheres_vtp(const std::string& path, const std::vector<Vec3>& centres,
                       const std::vector<double>& radii,
                       const std::map<std::string, std::vector<double>>& scalars,
                       const std::map<std::string, std::vector<Vec3>>& vectors) {
  const std::size_t n = centres.size();
  const auto check_size = [&](const std::string& name, std::size_t size) {
    if (size != n) {
      throw std::invalid_argument("VTK file '" + path + "': array '" + name + "' has " +
                                  std::to_string(size) + " values but there are " + std::to_string(n) +
                                  " spheres");
    }
  };
  check_size("radius", radii.size());
  for (const auto& [name, values] : scalars) {
    if (name == "radius") throw std::invalid_argument("VTK file '" + path + "': 'radius' is written already");
    check_size(name, values.size());
  }
  for (const auto& [name, values] : vectors) check_size(name, values.size());

  std::ofstream out = open_output(path);
  begin_polydata(out, n, n, 0);
  out << "      <PointData Scalars=\"radius\">\n";
  write_scalars(out, "radius", radii);
  for (const auto& [name, values] : scalars) write_scalars(out, name, values);
  for (const auto& [name, values] : vectors) write_vectors(out, name, values);
  out << "      </PointData>\n"
      << "      <Points>\n";
  write_vectors(out, "", centres);
  out << "      </Points>\n"
      << "      <Verts>\n";
  write_integers(out, "connectivity", static_cast<long long>(n), 1, false);
  write_integers(out, "offsets", static_cast<long long>(n), 1, true);
  out << "      </Verts>\n";
  end_polydata(out);
  finish(out, path);
}

void write_mesh_vtp(const std::string& path, const std::vector<Vec3>& vertices,
                    const std::vector<std::array<int, 3>>& triangles) {
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    for (int corner : triangles[t]) {
      if (corner < 0 || static_cast<std::size_t>(corner) >= vertices.size()) {
        throw std::invalid_argument("VTK file '" + path + "': triangle " + std::to_string(t) +
                                    " refers to missing vertex " + std::to_string(corner));
      }
    }
  }
  std::ofstream out = open_output(path);
  begin_polydata(out, vertices.size(), 0, triangles.size());
  out << "      <Points>\n";
  write_vectors(out, "", vertices);
  out << "      </Points>\n"
      << "      <Polys>\n"
      << "        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  std::string line;
  for (const auto& tri : triangles) {
    line.clear();
    for (int k = 0; k < 3; ++k) {
      append(line, static_cast<long long>(tri[k]));
      line += k < 2 ? ' ' : '\n';
    }
    out << line;
  }
  out << "        </DataArray>\n";
  write_integers(out, "offsets", static_cast<long long>(triangles.size()), 3, true);
  out << "      </Polys>\n";
  end_polydata(out);
  finish(out, path);
}

void write_pvd(const std::string& path, const std::vector<PvdEntry>& entries) {
  std::ofstream out = open_output(path);
  out << "<?xml version=\"1.0\"?>\n"
      << "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
      << "  <Collection>\n";
  std::string time;
  for (const PvdEntry& e : entries) {
    time.clear();
    append(time, e.time);
    out << "    <DataSet timestep=\"" << time << "\" group=\"\" part=\"" << e.part << "\" file=\""
        << xml_escaped(e.file) << "\"/>\n";
  }
  out << "  </Collection>\n"
      << "</VTKFile>\n";
  finish(out, path);
}

}  // namespace demcal::dem
