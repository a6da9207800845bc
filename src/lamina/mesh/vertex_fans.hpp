#pragma once
/// The faces around every vertex of a material mesh, and the constraints at it per layer:
/// what wedges, crack paths and local updates after a topology change look up.
#include <vector>

#include "lamina/core/types.hpp"
#include "lamina/mesh/material_mesh.hpp"

namespace lamina {

/// Faces around every vertex (compressed rows: faces of v are face[start[v] .. start[v+1])),
/// and, per layer, the other ends of the constrained edges at v that separate material in
/// that layer (boundaries, notches, cuts with the layer's bit).
class VertexFans {
 public:
  VertexFans(const MaterialMesh& mesh, int num_layers);
  const int* faces_begin(int v) const { return face_.data() + start_[static_cast<std::size_t>(v)]; }
  const int* faces_end(int v) const {
    return face_.data() + start_[static_cast<std::size_t>(v) + 1];
  }
  /// Unit directions from v along its constraints in `layer`.
  const std::vector<Vec2>& constraints(int layer, int v) const {
    return constraint_[static_cast<std::size_t>(layer)][static_cast<std::size_t>(v)];
  }

 private:
  std::vector<int> start_, face_;
  std::vector<std::vector<std::vector<Vec2>>> constraint_;  ///< [layer][vertex]
};

}  // namespace lamina
