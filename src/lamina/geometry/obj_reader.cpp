#include "lamina/geometry/obj_reader.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "lamina/core/error.hpp"

namespace lamina {
namespace {

/// Splits a line into whitespace-separated tokens (views into the line).
std::vector<std::string_view> tokenize(std::string_view line) {
  std::vector<std::string_view> tokens;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > start) tokens.push_back(line.substr(start, i - start));
  }
  return tokens;
}

/// Parses the whole token as a finite double; from_chars is locale-independent.
bool parse_double(std::string_view s, double& out) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return false;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && end == s.data() + s.size() && std::isfinite(out);
}

bool parse_int(std::string_view s, long long& out) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return false;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && end == s.data() + s.size();
}

/// One triangle with its raw 1-based (or already resolved 0-based) indices and its line,
/// kept so that positive indices may refer to vertices defined later in the file.
struct PendingTriangle {
  std::array<long long, 3> index;
  int line;
};

/// Drops a trailing carriage return (a line ending written on Windows).
void strip_cr(std::string& s) {
  if (!s.empty() && s.back() == '\r') s.pop_back();
}

/// Joins the continuation lines of `line` (each a line ending in a backslash) read from
/// `in` into `raw`, counting them in `line_no`, as the format specifies.
void join_continuation_lines(std::istream& in, std::string& line, std::string& raw, int& line_no) {
  strip_cr(line);
  while (!line.empty() && line.back() == '\\' && std::getline(in, raw)) {
    ++line_no;
    strip_cr(raw);
    line.pop_back();
    line += ' ';
    line += raw;
  }
}

/// The position a `v` line gives, `where` naming its line in errors.
Vec3 parse_vertex(const std::vector<std::string_view>& tokens, const std::string& where) {
  if (tokens.size() < 4)
    throw Error(ErrorKind::InvalidScene, where,
                "a vertex needs three coordinates, found " + std::to_string(tokens.size() - 1));
  // Extra numbers (w, or the r g b of coloured-vertex exporters) must still be numbers.
  Vec3 p;
  for (std::size_t k = 1; k < tokens.size(); ++k) {
    double value = 0.0;
    if (!parse_double(tokens[k], value))
      throw Error(ErrorKind::InvalidScene, where,
                  "vertex coordinate '" + std::string(tokens[k]) + "' is not a finite number");
    if (k <= 3) p[static_cast<Eigen::Index>(k - 1)] = value;
  }
  return p;
}

/// The 0-based vertex index of a face corner, relative to the `vertex_count` vertices
/// defined so far when negative (not yet checked against the file's count when positive).
long long parse_face_corner(std::string_view corner, std::size_t vertex_count,
                            const std::string& where) {
  // a, a/b, a//c or a/b/c: only a is used, but b and c must be well formed.
  std::array<std::string_view, 3> part{};
  int parts = 0;
  std::size_t start = 0;
  bool bad = false;
  while (true) {
    const std::size_t slash = corner.find('/', start);
    if (parts == 3) {
      bad = true;
      break;
    }
    part[static_cast<std::size_t>(parts++)] = corner.substr(start, slash - start);
    if (slash == std::string_view::npos) break;
    start = slash + 1;
  }
  long long a = 0, unused = 0;
  if (!bad) bad = !parse_int(part[0], a) || a == 0;
  if (!bad && parts >= 2 && !part[1].empty()) bad = !parse_int(part[1], unused);
  if (!bad && parts == 2 && part[1].empty()) bad = true;
  if (!bad && parts == 3) bad = !parse_int(part[2], unused);
  if (bad)
    throw Error(ErrorKind::InvalidScene, where,
                "face corner '" + std::string(corner) +
                    "' is not of the form a, a/b, a//c or a/b/c with a non-zero integer a");
  if (a < 0) {
    // Relative to the vertices defined so far: -1 is the last one.
    a += static_cast<long long>(vertex_count);
    if (a < 0)
      throw Error(ErrorKind::InvalidScene, where,
                  "face corner '" + std::string(corner) + "' refers back past the first of " +
                      std::to_string(vertex_count) + " vertices");
  } else {
    a -= 1;
  }
  return a;
}

/// Appends the triangles of an `f` line on line `first_line` (a fan around its first
/// corner) to `triangles`, reading its corners into `corners`.
void parse_face(const std::vector<std::string_view>& tokens, std::size_t vertex_count,
                const std::string& where, int first_line, std::vector<long long>& corners,
                std::vector<PendingTriangle>& triangles) {
  if (tokens.size() < 4)
    throw Error(ErrorKind::InvalidScene, where,
                "a face needs at least three corners, found " + std::to_string(tokens.size() - 1));
  corners.clear();
  for (std::size_t k = 1; k < tokens.size(); ++k)
    corners.push_back(parse_face_corner(tokens[k], vertex_count, where));
  for (std::size_t k = 1; k + 1 < corners.size(); ++k)
    triangles.push_back({{corners[0], corners[k], corners[k + 1]}, first_line});
}

/// The soup of the file `name`'s vertices and triangles, once every face's vertex is known
/// to exist.
TriangleSoup make_soup(const std::string& name, const std::vector<Vec3>& vertices,
                       const std::vector<PendingTriangle>& triangles) {
  TriangleSoup soup;
  soup.V.resize(static_cast<Eigen::Index>(vertices.size()), 3);
  for (std::size_t i = 0; i < vertices.size(); ++i)
    soup.V.row(static_cast<Eigen::Index>(i)) = vertices[i].transpose();
  soup.F.resize(static_cast<Eigen::Index>(triangles.size()), 3);
  const long long count = static_cast<long long>(vertices.size());
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    for (int k = 0; k < 3; ++k) {
      const long long index = triangles[t].index[static_cast<std::size_t>(k)];
      if (index >= count)
        throw Error(ErrorKind::InvalidScene, name + ":" + std::to_string(triangles[t].line),
                    "face refers to vertex " + std::to_string(index + 1) + " but the file has " +
                        std::to_string(count) + " vertices");
      soup.F(static_cast<Eigen::Index>(t), k) = static_cast<int>(index);
    }
  }
  return soup;
}

}  // namespace

TriangleSoup read_obj(const std::filesystem::path& path) {
  const std::string name = path.string();
  std::error_code ec;
  if (!std::filesystem::exists(path, ec))
    throw Error(ErrorKind::MissingInput, name, "the OBJ file does not exist");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(ErrorKind::Io, name, "cannot open the OBJ file for reading");

  std::vector<Vec3> vertices;
  std::vector<PendingTriangle> triangles;
  std::vector<long long> corners;
  std::string raw, line;
  int line_no = 0;
  while (std::getline(in, raw)) {
    ++line_no;
    const int first_line = line_no;
    line = raw;
    // Join continuation lines before anything else, as the format specifies.
    join_continuation_lines(in, line, raw, line_no);
    if (const std::size_t hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    const std::vector<std::string_view> tokens = tokenize(line);
    if (tokens.empty()) continue;
    const std::string where = name + ":" + std::to_string(first_line);

    if (tokens[0] == "v")
      vertices.push_back(parse_vertex(tokens, where));
    else if (tokens[0] == "f")
      parse_face(tokens, vertices.size(), where, first_line, corners, triangles);
  }
  if (in.bad()) throw Error(ErrorKind::Io, name, "reading the OBJ file failed");
  if (triangles.empty()) throw Error(ErrorKind::InvalidScene, name, "the OBJ file has no faces");
  return make_soup(name, vertices, triangles);
}

}  // namespace lamina
