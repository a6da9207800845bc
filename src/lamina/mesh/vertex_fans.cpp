#include "lamina/mesh/vertex_fans.hpp"

#include "lamina/mesh/mesh_edges.hpp"

namespace lamina {

VertexFans::VertexFans(const MaterialMesh& mesh, int num_layers) {
  const int nv = mesh.num_vertices();
  start_.assign(static_cast<std::size_t>(nv) + 1, 0);
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) ++start_[static_cast<std::size_t>(mesh.F(f, k)) + 1];
  for (int v = 0; v < nv; ++v)
    start_[static_cast<std::size_t>(v) + 1] += start_[static_cast<std::size_t>(v)];
  face_.resize(static_cast<std::size_t>(start_.back()));
  std::vector<int> fill(start_.begin(), start_.end() - 1);
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k)
      face_[static_cast<std::size_t>(fill[static_cast<std::size_t>(mesh.F(f, k))]++)] = f;

  constraint_.assign(static_cast<std::size_t>(num_layers),
                     std::vector<std::vector<Vec2>>(static_cast<std::size_t>(nv)));
  for (const ConstrainedEdge& e : mesh.edges) {
    const Vec2 a = mesh.X.row(e.va), b = mesh.X.row(e.vb);
    const Vec2 d = (b - a).normalized();
    for (int l = 0; l < num_layers; ++l) {
      if (e.kind != EdgeKind::Boundary && !is_cut_in_layer(e, l)) continue;
      constraint_[static_cast<std::size_t>(l)][static_cast<std::size_t>(e.va)].push_back(d);
      constraint_[static_cast<std::size_t>(l)][static_cast<std::size_t>(e.vb)].push_back(-d);
    }
  }
}

}  // namespace lamina
