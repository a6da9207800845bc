#include "lamina/render/separation_ratio.hpp"

#include <algorithm>

#include "lamina/fracture/crack_path.hpp"
#include "lamina/fracture/fracture_criterion.hpp"
#include "lamina/fracture/separation_tensor.hpp"

namespace lamina::render {

std::vector<double> face_separation_ratio(const std::vector<LayerFrame>& layers,
                                          const MaterialMesh& mesh,
                                          const std::vector<double>& toughness,
                                          const std::vector<double>& thickness,
                                          FractureOptions::Criterion criterion) {
  std::vector<double> ratio;
  const int nf = mesh.num_faces();
  const VertexFans fans(mesh, static_cast<int>(layers.size()));
  for (std::size_t l = 0; l < layers.size(); ++l) {
    const LayerFrame& lf = layers[l];
    if (l >= toughness.size() || l >= thickness.size() || toughness[l] <= 0 || thickness[l] <= 0 ||
        lf.faces.rows() != nf || lf.stress.rows() != nf)
      continue;
    // The layer's wedges are its PLY faces: corner k of face f is node faces(f, k).
    LayerTopology topo;
    topo.corner_node = lf.faces;
    topo.node_vertex.assign(static_cast<std::size_t>(lf.x.rows()), 0);
    bool valid = true;
    for (int f = 0; f < nf && valid; ++f)
      for (int k = 0; k < 3; ++k) {
        const int n = lf.faces(f, k);
        if (n < 0 || n >= lf.x.rows())
          valid = false;
        else
          topo.node_vertex[static_cast<std::size_t>(n)] = mesh.F(f, k);
      }
    if (!valid) continue;
    if (ratio.empty()) ratio.assign(static_cast<std::size_t>(nf), 0.0);
    const std::vector<Mat2> sep = separation_tensors(mesh, topo, lf.stress, {}, thickness[l]);
    const std::vector<double> face_toughness(static_cast<std::size_t>(nf), toughness[l]);
    const std::vector<NodeFracture> nodes =
        evaluate_nodes(mesh, topo, fans, static_cast<int>(l), sep, face_toughness, criterion);
    for (int f = 0; f < nf; ++f)
      for (int k = 0; k < 3; ++k) {
        double& r = ratio[static_cast<std::size_t>(f)];
        r = std::max(r, nodes[static_cast<std::size_t>(lf.faces(f, k))].ratio);
      }
  }
  return ratio;
}

}  // namespace lamina::render
