#include "lamina/fracture/averaged_strength.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include "lamina/core/parallel.hpp"
#include "lamina/fracture/fracture_criterion.hpp"
#include "lamina/fracture/separation_tensor.hpp"
#include "lamina/physics/membrane.hpp"

namespace lamina {
namespace {

/// What the averages need of one face: its material centroid and area, and its stress with
/// the Eq. 4 factor applied.
struct FaceSample {
  Vec2 centroid = Vec2::Zero();
  double area = 0.0;
  Mat2 stress = Mat2::Zero();
};

FaceSample face_sample(const SheetData& sheet, int layer, int face) {
  const MaterialMesh& mesh = sheet.mesh;
  const Vec2 p0 = mesh.X.row(mesh.F(face, 0)), p1 = mesh.X.row(mesh.F(face, 1)),
             p2 = mesh.X.row(mesh.F(face, 2));
  FaceSample s;
  s.centroid = (p0 + p1 + p2) / 3.0;
  s.area = 0.5 * std::abs((p1 - p0).x() * (p2 - p0).y() - (p1 - p0).y() * (p2 - p0).x());
  s.stress = stress_matrix(face_stress(sheet.model, sheet.state.x, layer, face));
  const std::vector<Mat2>& transform =
      sheet.fracture_fields[static_cast<std::size_t>(layer)].transform;
  if (!transform.empty()) {
    const Mat2& a = transform[static_cast<std::size_t>(face)];
    s.stress = a * s.stress * a;
  }
  return s;
}

/// The node's strength σ_c = toughness / thickness and fracture energy at its wedge.
std::pair<double, double> node_strength(const SheetData& sheet, int layer, int node) {
  const auto l = static_cast<std::size_t>(layer);
  const LayerTopology& topo = sheet.layers[l];
  const LayerFractureFields& fields = sheet.fracture_fields[l];
  const double toughness = node_toughness(sheet.mesh, topo, *sheet.fans, fields.toughness, node);
  const double energy = node_toughness(sheet.mesh, topo, *sheet.fans, fields.fracture_energy, node);
  return {toughness / sheet.model.materials[l].elastic.thickness, energy};
}

/// The node's own faces, ascending.
std::vector<int> wedge_faces(const SheetData& sheet, int layer, int node) {
  const LayerTopology& topo = sheet.layers[static_cast<std::size_t>(layer)];
  const int v = topo.node_vertex[static_cast<std::size_t>(node)];
  std::vector<int> faces;
  for (const int* f = sheet.fans->faces_begin(v); f != sheet.fans->faces_end(v); ++f)
    if (topo.corner_node(*f, sheet.mesh.corner_of(*f, v)) == node) faces.push_back(*f);
  std::sort(faces.begin(), faces.end());
  return faces;
}

/// The ratio of the area-weighted mean stress over `faces` (ascending, no repeats) to σ_c.
double ratio_over(const std::vector<FaceSample>& samples, const std::vector<int>& faces,
                  double strength) {
  Mat2 sum = Mat2::Zero();
  double area = 0.0;
  for (int f : faces) {
    const FaceSample& s = samples[static_cast<std::size_t>(f)];
    sum += s.area * s.stress;
    area += s.area;
  }
  if (!(area > 0.0) || !(strength > 0.0)) return 0.0;
  return std::max(0.0, largest_eigen(sum / area).value / strength);
}

/// `disc` (ascending) merged with the node's own faces.
std::vector<int> with_wedge(std::vector<int> disc, const std::vector<int>& wedge) {
  std::vector<int> faces;
  faces.reserve(disc.size() + wedge.size());
  std::set_union(disc.begin(), disc.end(), wedge.begin(), wedge.end(), std::back_inserter(faces));
  return faces;
}

}  // namespace

double averaging_radius(const SheetData& sheet, int layer, int node) {
  const auto [strength, energy] = node_strength(sheet, layer, node);
  const double E = sheet.model.materials[static_cast<std::size_t>(layer)].elastic.youngs_modulus;
  return strength > 0.0 ? 0.5 * E * energy / (strength * strength) : 0.0;
}

std::vector<double> averaged_strength_ratios(const SheetData& sheet, int layer,
                                             const std::vector<char>* wanted) {
  const int nf = sheet.mesh.num_faces();
  const int nn = sheet.layers[static_cast<std::size_t>(layer)].num_nodes();
  if (wanted != nullptr && std::find(wanted->begin(), wanted->end(), 1) == wanted->end())
    return std::vector<double>(static_cast<std::size_t>(nn), 0.0);
  std::vector<FaceSample> samples(static_cast<std::size_t>(nf));
  parallel_for(nf, [&](std::ptrdiff_t f) {
    samples[static_cast<std::size_t>(f)] = face_sample(sheet, layer, static_cast<int>(f));
  });
  std::vector<double> radius(static_cast<std::size_t>(nn));
  double cell = 0.0;
  for (int n = 0; n < nn; ++n) {
    radius[static_cast<std::size_t>(n)] = averaging_radius(sheet, layer, n);
    cell = std::max(cell, radius[static_cast<std::size_t>(n)]);
  }
  // Face centroids binned in square cells no smaller than any radius: a disc lies within the
  // 3×3 cells around its centre. Each cell lists its faces in ascending order.
  cell = std::max(cell, 1e-9);
  auto cell_of = [&](const Vec2& p) {
    return std::make_pair(static_cast<long>(std::floor(p.x() / cell)),
                          static_cast<long>(std::floor(p.y() / cell)));
  };
  std::map<std::pair<long, long>, std::vector<int>> grid;
  for (int f = 0; f < nf; ++f)
    grid[cell_of(samples[static_cast<std::size_t>(f)].centroid)].push_back(f);
  const LayerTopology& topo = sheet.layers[static_cast<std::size_t>(layer)];
  std::vector<double> ratios(static_cast<std::size_t>(nn), 0.0);
  parallel_for(nn, [&](std::ptrdiff_t n) {
    if (wanted != nullptr && !(*wanted)[static_cast<std::size_t>(n)]) return;
    const Vec2 X = sheet.mesh.X.row(topo.node_vertex[static_cast<std::size_t>(n)]);
    const double r = radius[static_cast<std::size_t>(n)];
    const auto [ci, cj] = cell_of(X);
    std::vector<int> disc;
    for (long i = ci - 1; i <= ci + 1; ++i)
      for (long j = cj - 1; j <= cj + 1; ++j) {
        const auto it = grid.find({i, j});
        if (it == grid.end()) continue;
        for (int f : it->second)
          if ((samples[static_cast<std::size_t>(f)].centroid - X).norm() <= r) disc.push_back(f);
      }
    std::sort(disc.begin(), disc.end());
    const int node = static_cast<int>(n);
    ratios[static_cast<std::size_t>(n)] =
        ratio_over(samples, with_wedge(std::move(disc), wedge_faces(sheet, layer, node)),
                   node_strength(sheet, layer, node).first);
  });
  return ratios;
}

double averaged_strength_ratio(const SheetData& sheet, int layer, int node) {
  const LayerTopology& topo = sheet.layers[static_cast<std::size_t>(layer)];
  const Vec2 X = sheet.mesh.X.row(topo.node_vertex[static_cast<std::size_t>(node)]);
  const double r = averaging_radius(sheet, layer, node);
  const std::vector<int> wedge = wedge_faces(sheet, layer, node);
  // Only the faces the average reads are sampled; the others stay empty.
  std::vector<FaceSample> samples(static_cast<std::size_t>(sheet.mesh.num_faces()));
  std::vector<int> disc;
  for (int f = 0; f < sheet.mesh.num_faces(); ++f) {
    const MaterialMesh& mesh = sheet.mesh;
    const Vec2 c = (Vec2(mesh.X.row(mesh.F(f, 0))) + Vec2(mesh.X.row(mesh.F(f, 1))) +
                    Vec2(mesh.X.row(mesh.F(f, 2)))) /
                   3.0;
    const bool in_disc = (c - X).norm() <= r;
    if (in_disc) disc.push_back(f);
    if (in_disc || std::binary_search(wedge.begin(), wedge.end(), f))
      samples[static_cast<std::size_t>(f)] = face_sample(sheet, layer, f);
  }
  return ratio_over(samples, with_wedge(std::move(disc), wedge),
                    node_strength(sheet, layer, node).first);
}

}  // namespace lamina
