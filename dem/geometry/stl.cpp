#include "dem/geometry/stl.hpp"

#include <algorithm>
#include <bit>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <stdexcept>
#include <string_view>
#include <unordered_map>

namespace demcal::dem {
namespace {

static_assert(std::endian::native == std::endian::little,
              "binary STL is read by memcpy on little-endian hosts");

constexpr std::size_t kBinaryHeaderBytes = 84;
constexpr std::size_t kBinaryFacetBytes = 50;

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw std::runtime_error("STL file '" + path + "': " + what);
}

std::string read_whole_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot be opened for reading");
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) fail(path, "read error");
  return bytes;
}

// Corner triples as read, before welding.
using Corners = std::vector<Vec3>;

void parse_binary(const std::string& path, const std::string& bytes, Corners& corners) {
  std::uint32_t n = 0;
  std::memcpy(&n, bytes.data() + 80, sizeof n);
  corners.reserve(3 * static_cast<std::size_t>(n));
  for (std::size_t f = 0; f < n; ++f) {
    const char* facet = bytes.data() + kBinaryHeaderBytes + f * kBinaryFacetBytes;
    float xyz[12];
    std::memcpy(xyz, facet, sizeof xyz);
    for (int c = 0; c < 3; ++c) {
      const Vec3 p(xyz[3 + 3 * c], xyz[4 + 3 * c], xyz[5 + 3 * c]);
      if (!p.allFinite()) fail(path, "facet " + std::to_string(f) + " has a non-finite vertex coordinate");
      corners.push_back(p);
    }
  }
}

// Whitespace tokenizer that knows its line number for error messages.
class AsciiLexer {
 public:
  AsciiLexer(const std::string& path, std::string_view text) : path_(path), text_(text) {}

  bool at_end() {
    skip_space();
    return pos_ >= text_.size();
  }
  std::string_view next() {
    skip_space();
    const std::size_t start = pos_;
    while (pos_ < text_.size() && !is_space(text_[pos_])) ++pos_;
    return text_.substr(start, pos_ - start);
  }
  std::string lowered_next() {
    std::string token(next());
    std::transform(token.begin(), token.end(), token.begin(),
                   [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
    return token;
  }
  void expect(std::string_view keyword) {
    const std::string token = lowered_next();
    if (token != keyword) error("expected '" + std::string(keyword) + "', found '" + token + "'");
  }
  double number() {
    const std::string_view token = next();
    double value = 0.0;
    const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
    if (ec != std::errc() || end != token.data() + token.size() || !std::isfinite(value)) {
      error("expected a finite number, found '" + std::string(token) + "'");
    }
    return value;
  }
  void skip_line() {
    while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
  }
  [[noreturn]] void error(const std::string& what) const {
    fail(path_, "line " + std::to_string(line_) + ": " + what);
  }

 private:
  static bool is_space(char ch) {
    return ch == ' ' || ch == '\t' || ch == '\n' || ch == '\r' || ch == '\f' || ch == '\v';
  }
  void skip_space() {
    while (pos_ < text_.size() && is_space(text_[pos_])) {
      if (text_[pos_] == '\n') ++line_;
      ++pos_;
    }
  }

  const std::string& path_;
  std::string_view text_;
  std::size_t pos_ = 0;
  int line_ = 1;
};

void parse_ascii(const std::string& path, const std::string& text, Corners& corners) {
  AsciiLexer lex(path, text);
  bool any_solid = false;
  while (!lex.at_end()) {
    lex.expect("solid");
    lex.skip_line();  // the solid's name, possibly empty or with spaces
    any_solid = true;
    for (;;) {
      if (lex.at_end()) lex.error("file ends inside a solid (missing 'endsolid')");
      const std::string token = lex.lowered_next();
      if (token == "endsolid") {
        lex.skip_line();
        break;
      }
      if (token != "facet") lex.error("expected 'facet' or 'endsolid', found '" + token + "'");
      lex.expect("normal");
      for (int i = 0; i < 3; ++i) lex.number();  // recomputed from the vertex order
      lex.expect("outer");
      lex.expect("loop");
      for (int c = 0; c < 3; ++c) {
        lex.expect("vertex");
        const double x = lex.number();
        const double y = lex.number();
        const double z = lex.number();
        corners.emplace_back(x, y, z);
      }
      const std::string after = lex.lowered_next();
      if (after == "vertex") lex.error("facet has more than 3 vertices (only triangles are supported)");
      if (after != "endloop") lex.error("expected 'endloop', found '" + after + "'");
      lex.expect("endfacet");
    }
  }
  if (!any_solid) fail(path, "empty file");
}

struct CellKey {
  std::int64_t x, y, z;
  bool operator==(const CellKey&) const = default;
};
struct CellKeyHash {
  std::size_t operator()(const CellKey& k) const {
    std::uint64_t h = static_cast<std::uint64_t>(k.x) * 0x9E3779B97F4A7C15ULL;
    h ^= static_cast<std::uint64_t>(k.y) * 0xC2B2AE3D27D4EB4FULL + (h << 6) + (h >> 2);
    h ^= static_cast<std::uint64_t>(k.z) * 0x165667B19E3779F9ULL + (h << 6) + (h >> 2);
    return static_cast<std::size_t>(h);
  }
};

std::ofstream open_for_writing(const std::string& path, std::ios::openmode mode) {
  std::ofstream out(path, mode);
  if (!out) throw std::runtime_error("STL file '" + path + "': cannot be opened for writing");
  return out;
}

void check_indices(const std::string& path, const std::vector<Vec3>& vertices,
                   const std::vector<std::array<int, 3>>& triangles) {
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    for (int corner : triangles[t]) {
      if (corner < 0 || static_cast<std::size_t>(corner) >= vertices.size()) {
        throw std::invalid_argument("STL file '" + path + "': triangle " + std::to_string(t) +
                                    " refers to missing vertex " + std::to_string(corner));
      }
    }
  }
}

Vec3 facet_normal(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 n = (b - a).cross(c - a);
  const double length = n.norm();
  return length > 0.0 ? Vec3(n / length) : Vec3::Zero();
}

void append_number(std::string& line, double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  line.append(buffer, result.ptr);
}

}  // namespace

std::vector<int> weld_points(const std::vector<Vec3>& points, double tolerance, std::vector<Vec3>& welded) {
  welded.clear();
  std::vector<int> index(points.size());
  tolerance = std::max(tolerance, 0.0);
  double max_abs = 0.0;
  for (const Vec3& p : points) max_abs = std::max(max_abs, p.cwiseAbs().maxCoeff());
  // Buckets no finer than the coordinates can resolve, so that cell keys stay far from overflow.
  double cell = std::max(tolerance, 1e-12 * max_abs);
  if (!(cell > 0.0)) cell = 1.0;
  std::unordered_map<CellKey, std::vector<int>, CellKeyHash> buckets;
  buckets.reserve(points.size());
  const auto key_of = [&](const Vec3& p) {
    return CellKey{static_cast<std::int64_t>(std::floor(p.x() / cell)),
                   static_cast<std::int64_t>(std::floor(p.y() / cell)),
                   static_cast<std::int64_t>(std::floor(p.z() / cell))};
  };
  const double tol_sq = tolerance * tolerance;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Vec3& p = points[i];
    const CellKey key = key_of(p);
    int found = -1;
    for (std::int64_t dz = -1; dz <= 1 && found < 0; ++dz)
      for (std::int64_t dy = -1; dy <= 1 && found < 0; ++dy)
        for (std::int64_t dx = -1; dx <= 1 && found < 0; ++dx) {
          const auto it = buckets.find({key.x + dx, key.y + dy, key.z + dz});
          if (it == buckets.end()) continue;
          for (int candidate : it->second) {
            if ((welded[candidate] - p).squaredNorm() <= tol_sq) {
              found = candidate;
              break;
            }
          }
        }
    if (found < 0) {
      found = static_cast<int>(welded.size());
      welded.push_back(p);
      buckets[key].push_back(found);
    }
    index[i] = found;
  }
  return index;
}

StlData read_stl_data(const std::string& path, double scale, double weld_tolerance) {
  if (!(scale > 0.0) || !std::isfinite(scale)) fail(path, "scale must be a positive finite number");
  const std::string bytes = read_whole_file(path);
  StlData data;
  Corners corners;
  std::uint64_t declared = 0;
  if (bytes.size() >= kBinaryHeaderBytes) {
    std::uint32_t n = 0;
    std::memcpy(&n, bytes.data() + 80, sizeof n);
    declared = n;
  }
  const bool size_matches_binary =
      bytes.size() >= kBinaryHeaderBytes && bytes.size() == kBinaryHeaderBytes + kBinaryFacetBytes * declared;
  const std::size_t first = bytes.find_first_not_of(" \t\r\n");
  bool starts_with_solid = first != std::string::npos && bytes.size() >= first + 5;
  for (std::size_t i = 0; starts_with_solid && i < 5; ++i) {
    starts_with_solid = std::tolower(static_cast<unsigned char>(bytes[first + i])) == "solid"[i];
  }
  if (size_matches_binary) {
    data.binary = true;
    parse_binary(path, bytes, corners);
  } else if (starts_with_solid) {
    parse_ascii(path, bytes, corners);
  } else if (bytes.size() >= kBinaryHeaderBytes) {
    fail(path, "neither ASCII (does not start with 'solid') nor binary (header declares " +
                   std::to_string(declared) + " facets, which needs " +
                   std::to_string(kBinaryHeaderBytes + kBinaryFacetBytes * declared) +
                   " bytes, but the file has " + std::to_string(bytes.size()) + ")");
  } else {
    fail(path, "too short for a binary STL (" + std::to_string(bytes.size()) +
                   " bytes) and does not start with 'solid'");
  }
  data.facets_in_file = corners.size() / 3;
  if (corners.empty()) fail(path, "contains no facets");

  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 hi = -lo;
  for (Vec3& p : corners) {
    p *= scale;
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double tolerance = weld_tolerance >= 0.0 ? weld_tolerance : 1e-9 * (hi - lo).norm();
  const std::vector<int> index = weld_points(corners, tolerance, data.vertices);
  for (std::size_t f = 0; f < data.facets_in_file; ++f) {
    const std::array<int, 3> tri{index[3 * f], index[3 * f + 1], index[3 * f + 2]};
    if (tri[0] == tri[1] || tri[1] == tri[2] || tri[2] == tri[0]) {
      ++data.degenerate_dropped;
      continue;
    }
    data.triangles.push_back(tri);
  }
  if (data.triangles.empty()) fail(path, "every facet is degenerate");
  return data;
}

TriangleMesh read_stl(const std::string& path, double scale, double cell_size) {
  StlData data = read_stl_data(path, scale);
  return TriangleMesh(std::move(data.vertices), std::move(data.triangles), cell_size);
}

void write_stl_ascii(const std::string& path, const std::vector<Vec3>& vertices,
                     const std::vector<std::array<int, 3>>& triangles, const std::string& solid_name) {
  check_indices(path, vertices, triangles);
  if (solid_name.find('\n') != std::string::npos) {
    throw std::invalid_argument("STL file '" + path + "': solid name must be a single line");
  }
  std::ofstream out = open_for_writing(path, std::ios::out | std::ios::trunc);
  std::string line;
  const auto put_vec = [&line](const Vec3& v) {
    for (int i = 0; i < 3; ++i) {
      line.push_back(' ');
      append_number(line, v[i]);
    }
  };
  out << "solid " << solid_name << '\n';
  for (const auto& tri : triangles) {
    const Vec3 &a = vertices[tri[0]], &b = vertices[tri[1]], &c = vertices[tri[2]];
    line = "  facet normal";
    put_vec(facet_normal(a, b, c));
    line += "\n    outer loop\n";
    for (const Vec3* p : {&a, &b, &c}) {
      line += "      vertex";
      put_vec(*p);
      line += '\n';
    }
    line += "    endloop\n  endfacet\n";
    out << line;
  }
  out << "endsolid " << solid_name << '\n';
  if (!out) throw std::runtime_error("STL file '" + path + "': write error");
}

void write_stl_binary(const std::string& path, const std::vector<Vec3>& vertices,
                      const std::vector<std::array<int, 3>>& triangles) {
  check_indices(path, vertices, triangles);
  if (triangles.size() > std::numeric_limits<std::uint32_t>::max()) {
    throw std::invalid_argument("STL file '" + path + "': too many triangles for binary STL");
  }
  std::ofstream out = open_for_writing(path, std::ios::out | std::ios::trunc | std::ios::binary);
  char header[80] = {};
  // Must not begin with "solid": some readers decide ASCII from that alone.
  std::snprintf(header, sizeof header, "binary STL written by demcal");
  out.write(header, sizeof header);
  const std::uint32_t n = static_cast<std::uint32_t>(triangles.size());
  out.write(reinterpret_cast<const char*>(&n), sizeof n);
  for (const auto& tri : triangles) {
    const Vec3 &a = vertices[tri[0]], &b = vertices[tri[1]], &c = vertices[tri[2]];
    float record[12];
    const Vec3 normal = facet_normal(a, b, c);
    int k = 0;
    for (const Vec3* p : {&normal, &a, &b, &c}) {
      for (int i = 0; i < 3; ++i) record[k++] = static_cast<float>((*p)[i]);
    }
    const std::uint16_t attribute = 0;
    out.write(reinterpret_cast<const char*>(record), sizeof record);
    out.write(reinterpret_cast<const char*>(&attribute), sizeof attribute);
  }
  if (!out) throw std::runtime_error("STL file '" + path + "': write error");
}

}  // namespace demcal::dem
