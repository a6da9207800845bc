#include "lamina/io/obj_export.hpp"

#include "lamina/core/append_format.hpp"

namespace lamina {
std::string encode_layer_obj(const LayerFrame& fr, const std::string& mtl_file,
                             const std::string& material_name, const Vec2& uv_min,
                             const Vec2& uv_size) {
  const Eigen::Index n = fr.x.rows(), m = fr.faces.rows();
  const double su = uv_size.x() > 0 ? uv_size.x() : 1.0;
  const double sv = uv_size.y() > 0 ? uv_size.y() : 1.0;
  std::string out =
      "# lamina layer frame: " + std::to_string(n) + " vertices, " + std::to_string(m) + " faces\n";
  out += "mtllib " + mtl_file + "\n";
  out.reserve(out.size() + static_cast<std::size_t>(n) * 64 + static_cast<std::size_t>(m) * 40);
  for (Eigen::Index i = 0; i < n; ++i)
    append_format(out, "v %.9g %.9g %.9g\n", fr.x(i, 0), fr.x(i, 1), fr.x(i, 2));
  for (Eigen::Index i = 0; i < n; ++i)
    append_format(out, "vt %.9g %.9g\n", (fr.uv(i, 0) - uv_min.x()) / su,
                  (fr.uv(i, 1) - uv_min.y()) / sv);
  out += "usemtl " + material_name + "\n";
  for (Eigen::Index f = 0; f < m; ++f) {
    const int a = fr.faces(f, 0) + 1, b = fr.faces(f, 1) + 1, c = fr.faces(f, 2) + 1;
    append_format(out, "f %d/%d %d/%d %d/%d\n", a, a, b, b, c, c);
  }
  return out;
}

std::string encode_layer_mtl(const std::string& material_name, const Vec3& rgb,
                             const std::string& texture_map) {
  std::string out = "# lamina layer material\nnewmtl " + material_name + "\n";
  const Vec3 kd = texture_map.empty() ? rgb : Vec3(1.0, 1.0, 1.0);
  append_format(out, "Ka 0 0 0\nKd %.9g %.9g %.9g\nKs 0 0 0\n", kd.x(), kd.y(), kd.z());
  out += "d 1\nillum 1\n";
  if (!texture_map.empty()) out += "map_Kd " + texture_map + "\n";
  return out;
}

}  // namespace lamina
