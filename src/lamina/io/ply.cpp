#include "lamina/io/ply.hpp"

#include <cstring>
#include <sstream>

#include "lamina/core/atomic_file.hpp"
#include "lamina/core/error.hpp"

namespace lamina {
namespace {

template <class T>
void put(std::string& out, T value) {
  char buf[sizeof(T)];
  std::memcpy(buf, &value, sizeof(T));
  out.append(buf, sizeof(T));
}

std::string header_start(const std::vector<std::string>& comments) {
  std::string h = "ply\nformat binary_little_endian 1.0\n";
  for (const auto& c : comments) h += "comment " + c + "\n";
  return h;
}

void put_face(std::string& out, const Triangles& F, Eigen::Index f) {
  put<unsigned char>(out, 3);
  for (int k = 0; k < 3; ++k) put<std::int32_t>(out, F(f, k));
}

std::size_t type_size(const std::string& t) {
  if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
  if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
  if (t == "int" || t == "uint" || t == "float" || t == "int32" || t == "uint32" || t == "float32")
    return 4;
  if (t == "double" || t == "float64") return 8;
  return 0;
}

double get_value(const char* p, const std::string& t) {
  auto as = [p](auto v) {
    std::memcpy(&v, p, sizeof v);
    return static_cast<double>(v);
  };
  if (t == "char" || t == "int8") return as(std::int8_t{});
  if (t == "uchar" || t == "uint8") return as(std::uint8_t{});
  if (t == "short" || t == "int16") return as(std::int16_t{});
  if (t == "ushort" || t == "uint16") return as(std::uint16_t{});
  if (t == "int" || t == "int32") return as(std::int32_t{});
  if (t == "uint" || t == "uint32") return as(std::uint32_t{});
  if (t == "float" || t == "float32") return as(float{});
  return as(double{});
}

struct Property {
  std::string name, type, count_type;  // count_type non-empty ⇒ a list
};
struct Element {
  std::string name;
  std::size_t count = 0;
  std::vector<Property> props;
};

}  // namespace

std::string encode_layer_ply(const LayerFrame& fr, const std::vector<std::string>& comments) {
  const Eigen::Index n = fr.x.rows(), m = fr.faces.rows();
  std::string out = header_start(comments);
  out += "element vertex " + std::to_string(n) + "\n";
  for (const char* p : {"x", "y", "z", "u", "v", "vx", "vy", "vz"})
    out += std::string("property float ") + p + "\n";
  out += "element face " + std::to_string(m) + "\n";
  out += "property list uchar int vertex_indices\n";
  out += "property float sxx\nproperty float syy\nproperty float sxy\nend_header\n";
  out.reserve(out.size() + static_cast<std::size_t>(n) * 32 + static_cast<std::size_t>(m) * 25);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) put<float>(out, static_cast<float>(fr.x(i, k)));
    for (int k = 0; k < 2; ++k) put<float>(out, static_cast<float>(fr.uv(i, k)));
    for (int k = 0; k < 3; ++k) put<float>(out, static_cast<float>(fr.v(i, k)));
  }
  for (Eigen::Index f = 0; f < m; ++f) {
    put_face(out, fr.faces, f);
    for (int k = 0; k < 3; ++k) put<float>(out, static_cast<float>(fr.stress(f, k)));
  }
  return out;
}

std::string encode_material_ply(const MaterialMesh& mesh,
                                const std::vector<std::string>& comments) {
  std::string out = header_start(comments);
  out += "element vertex " + std::to_string(mesh.num_vertices()) + "\n";
  out += "property double u\nproperty double v\nproperty int id\n";
  out += "element face " + std::to_string(mesh.num_faces()) + "\n";
  out += "property list uchar int vertex_indices\n";
  out += "element edge " + std::to_string(mesh.edges.size()) + "\n";
  out += "property int vertex1\nproperty int vertex2\nproperty uint mask\nproperty uchar kind\n";
  out += "end_header\n";
  for (int i = 0; i < mesh.num_vertices(); ++i) {
    put<double>(out, mesh.X(i, 0));
    put<double>(out, mesh.X(i, 1));
    put<std::int32_t>(out, static_cast<std::int32_t>(mesh.vertex_id[static_cast<std::size_t>(i)]));
  }
  for (int f = 0; f < mesh.num_faces(); ++f) put_face(out, mesh.F, f);
  for (const auto& e : mesh.edges) {
    put<std::int32_t>(out, e.va);
    put<std::int32_t>(out, e.vb);
    put<std::uint32_t>(out, e.layer_mask);
    put<std::uint8_t>(out, static_cast<std::uint8_t>(e.kind));
  }
  return out;
}

PlyData read_ply(const std::filesystem::path& path) {
  const std::string bytes = read_file(path);
  auto fail = [&](const std::string& what) -> Error {
    return Error(ErrorKind::Io, path.string(), "bad PLY: " + what);
  };
  const std::size_t end = bytes.find("end_header\n");
  if (bytes.rfind("ply", 0) != 0 || end == std::string::npos) throw fail("no ply header");
  std::istringstream hs(bytes.substr(0, end));
  std::string line, format;
  std::vector<Element> elements;
  PlyData data;
  while (std::getline(hs, line)) {
    std::istringstream ls(line);
    std::string word;
    ls >> word;
    if (word == "format") {
      ls >> format;
    } else if (word == "comment") {
      data.comments.push_back(line.size() > 8 ? line.substr(8) : "");
    } else if (word == "element") {
      Element e;
      ls >> e.name >> e.count;
      elements.push_back(e);
    } else if (word == "property") {
      if (elements.empty()) throw fail("property before element");
      Property p;
      ls >> p.type;
      if (p.type == "list") ls >> p.count_type >> p.type;
      ls >> p.name;
      elements.back().props.push_back(p);
    }
  }
  const bool binary = format == "binary_little_endian";
  if (!binary && format != "ascii") throw fail("unsupported format '" + format + "'");
  std::size_t pos = end + std::strlen("end_header\n");
  std::istringstream ascii(binary ? std::string() : bytes.substr(pos));
  auto read_scalar = [&](const std::string& type) -> double {
    if (!binary) {
      double v;
      if (!(ascii >> v)) throw fail("truncated data");
      return v;
    }
    const std::size_t s = type_size(type);
    if (s == 0) throw fail("unknown type '" + type + "'");
    if (pos + s > bytes.size()) throw fail("truncated data");
    const double v = get_value(bytes.data() + pos, type);
    pos += s;
    return v;
  };
  for (const Element& e : elements) {
    data.counts[e.name] = e.count;
    auto& sc = data.scalars[e.name];
    auto& li = data.lists[e.name];
    for (const Property& p : e.props)
      (p.count_type.empty() ? sc[p.name].reserve(e.count) : li[p.name].reserve(e.count));
    for (std::size_t r = 0; r < e.count; ++r) {
      for (const Property& p : e.props) {
        if (p.count_type.empty()) {
          sc[p.name].push_back(read_scalar(p.type));
        } else {
          const int n = static_cast<int>(read_scalar(p.count_type));
          std::vector<int> items(static_cast<std::size_t>(n));
          for (int& it : items) it = static_cast<int>(read_scalar(p.type));
          li[p.name].push_back(std::move(items));
        }
      }
    }
  }
  return data;
}

namespace {
const std::vector<double>& column(const PlyData& d, const std::string& elem,
                                  const std::string& prop, const std::filesystem::path& path) {
  auto e = d.scalars.find(elem);
  if (e != d.scalars.end()) {
    auto p = e->second.find(prop);
    if (p != e->second.end()) return p->second;
  }
  throw Error(ErrorKind::Io, path.string(), "PLY lacks " + elem + " property " + prop);
}

Triangles faces_of(const PlyData& d, const std::filesystem::path& path) {
  auto e = d.lists.find("face");
  const std::size_t m = d.counts.count("face") ? d.counts.at("face") : 0;
  Triangles F(static_cast<Eigen::Index>(m), 3);
  if (m == 0) return F;
  if (e == d.lists.end() || !e->second.count("vertex_indices"))
    throw Error(ErrorKind::Io, path.string(), "PLY lacks face vertex_indices");
  const auto& idx = e->second.at("vertex_indices");
  for (std::size_t f = 0; f < m; ++f) {
    if (idx[f].size() != 3) throw Error(ErrorKind::Io, path.string(), "PLY face is not a triangle");
    for (int k = 0; k < 3; ++k)
      F(static_cast<Eigen::Index>(f), k) = idx[f][static_cast<std::size_t>(k)];
  }
  return F;
}
}  // namespace

LayerFrame read_layer_ply(const std::filesystem::path& path) {
  const PlyData d = read_ply(path);
  const std::size_t n = d.counts.count("vertex") ? d.counts.at("vertex") : 0;
  LayerFrame fr;
  fr.x.resize(static_cast<Eigen::Index>(n), 3);
  fr.uv.resize(static_cast<Eigen::Index>(n), 2);
  fr.v.resize(static_cast<Eigen::Index>(n), 3);
  const char* names[8] = {"x", "y", "z", "u", "v", "vx", "vy", "vz"};
  for (int c = 0; c < 8; ++c) {
    const auto& col = column(d, "vertex", names[c], path);
    for (std::size_t i = 0; i < n; ++i) {
      const auto r = static_cast<Eigen::Index>(i);
      if (c < 3)
        fr.x(r, c) = col[i];
      else if (c < 5)
        fr.uv(r, c - 3) = col[i];
      else
        fr.v(r, c - 5) = col[i];
    }
  }
  fr.faces = faces_of(d, path);
  fr.stress = Points3::Zero(fr.faces.rows(), 3);
  const char* s[3] = {"sxx", "syy", "sxy"};
  for (int c = 0; c < 3; ++c) {
    const auto& col = column(d, "face", s[c], path);
    for (Eigen::Index f = 0; f < fr.faces.rows(); ++f)
      fr.stress(f, c) = col[static_cast<std::size_t>(f)];
  }
  return fr;
}

MaterialMesh read_material_ply(const std::filesystem::path& path) {
  const PlyData d = read_ply(path);
  const std::size_t n = d.counts.count("vertex") ? d.counts.at("vertex") : 0;
  MaterialMesh mesh;
  mesh.X.resize(static_cast<Eigen::Index>(n), 2);
  const auto& u = column(d, "vertex", "u", path);
  const auto& v = column(d, "vertex", "v", path);
  const auto& id = column(d, "vertex", "id", path);
  for (std::size_t i = 0; i < n; ++i) {
    mesh.X(static_cast<Eigen::Index>(i), 0) = u[i];
    mesh.X(static_cast<Eigen::Index>(i), 1) = v[i];
    mesh.vertex_id.push_back(static_cast<std::int64_t>(id[i]));
  }
  mesh.F = faces_of(d, path);
  const std::size_t m = d.counts.count("edge") ? d.counts.at("edge") : 0;
  if (m > 0) {
    const auto& a = column(d, "edge", "vertex1", path);
    const auto& b = column(d, "edge", "vertex2", path);
    const auto& mask = column(d, "edge", "mask", path);
    const auto& kind = column(d, "edge", "kind", path);
    for (std::size_t i = 0; i < m; ++i)
      mesh.edges.push_back({static_cast<int>(a[i]), static_cast<int>(b[i]),
                            static_cast<std::uint32_t>(mask[i]),
                            static_cast<EdgeKind>(static_cast<int>(kind[i]))});
  }
  return mesh;
}

}  // namespace lamina
