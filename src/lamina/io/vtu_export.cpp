#include "lamina/io/vtu_export.hpp"

#include <algorithm>
#include <cmath>

#include "lamina/core/append_format.hpp"

namespace lamina {
namespace {

void open_array(std::string& out, const char* type, const char* name, int components) {
  out += "        <DataArray type=\"";
  out += type;
  out += "\"";
  if (name) {
    out += " Name=\"";
    out += name;
    out += "\"";
  }
  append_format(out, " NumberOfComponents=\"%d\" format=\"ascii\">\n", components);
}

void close_array(std::string& out) { out += "        </DataArray>\n"; }

/// A Float64 array, one tuple per line.
template <class Rows>
void float_array(std::string& out, const char* name, const Rows& a) {
  open_array(out, "Float64", name, static_cast<int>(a.cols()));
  for (Eigen::Index i = 0; i < a.rows(); ++i) {
    out += "         ";
    for (Eigen::Index k = 0; k < a.cols(); ++k)
      append_format(out, " %.9g", static_cast<double>(a(i, k)));
    out += "\n";
  }
  close_array(out);
}

}  // namespace

double plane_stress_von_mises(const Vec3& s) {
  const double v = s.x() * s.x() - s.x() * s.y() + s.y() * s.y() + 3.0 * s.z() * s.z();
  return std::sqrt(std::max(0.0, v));
}

std::string encode_layer_vtu(const LayerFrame& fr, int layer, double time) {
  const Eigen::Index n = fr.x.rows(), m = fr.faces.rows();
  std::string out;
  out.reserve(1024 + static_cast<std::size_t>(n) * 150 + static_cast<std::size_t>(m) * 110);
  out +=
      "<?xml version=\"1.0\"?>\n"
      "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" "
      "header_type=\"UInt64\">\n"
      "  <UnstructuredGrid>\n"
      "    <FieldData>\n";
  append_format(out,
                "      <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" "
                "format=\"ascii\"> %.9g </DataArray>\n",
                time);
  out += "    </FieldData>\n";
  append_format(out, "    <Piece NumberOfPoints=\"%lld\" NumberOfCells=\"%lld\">\n",
                static_cast<long long>(n), static_cast<long long>(m));

  // Per-node fields.
  out += "      <PointData Vectors=\"velocity\">\n";
  float_array(out, "velocity", fr.v);
  float_array(out, "uv", fr.uv);
  out += "      </PointData>\n";

  // Per-face fields.
  Eigen::VectorXd von_mises(m);
  for (Eigen::Index f = 0; f < m; ++f)
    von_mises(f) = plane_stress_von_mises(fr.stress.row(f).transpose());
  out += "      <CellData Scalars=\"von_mises\">\n";
  float_array(out, "stress", fr.stress);
  float_array(out, "von_mises", von_mises);
  open_array(out, "Int32", "layer", 1);
  for (Eigen::Index f = 0; f < m; ++f) append_format(out, "          %d\n", layer);
  close_array(out);
  out += "      </CellData>\n";

  // Geometry and triangles.
  out += "      <Points>\n";
  float_array(out, nullptr, fr.x);
  out += "      </Points>\n      <Cells>\n";
  open_array(out, "Int64", "connectivity", 1);
  for (Eigen::Index f = 0; f < m; ++f)
    append_format(out, "          %d %d %d\n", fr.faces(f, 0), fr.faces(f, 1), fr.faces(f, 2));
  close_array(out);
  open_array(out, "Int64", "offsets", 1);
  for (Eigen::Index f = 0; f < m; ++f) append_format(out, "          %lld\n", 3LL * (f + 1));
  close_array(out);
  open_array(out, "UInt8", "types", 1);
  for (Eigen::Index f = 0; f < m; ++f) out += "          5\n";
  close_array(out);
  out += "      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n";
  return out;
}

}  // namespace lamina
