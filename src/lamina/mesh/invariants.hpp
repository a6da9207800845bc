#pragma once
/// Checks of the mesh invariants (DESIGN §7) run after every cut and refinement in tests and
/// Debug builds.
#include <string>
#include <vector>

#include "lamina/mesh/layer_topology.hpp"
#include "lamina/mesh/material_mesh.hpp"

namespace lamina {

struct InvariantReport {
  std::vector<std::string> problems;  ///< empty ⇔ every invariant holds
  bool ok() const { return problems.empty(); }
  std::string summary() const;
};

/// Checks index ranges, CCW orientation (no zero-area face), edge-manifoldness of the
/// material mesh, that every constrained edge is an edge of the mesh whose marks fit the
/// layer count, that boundary edges have one face and cut edges two, and, when
/// expected_area > 0, that the total area matches it to a relative 1e-9.
InvariantReport check_material_mesh(const MaterialMesh& mesh, int num_layers,
                                    double expected_area = 0.0);

/// Checks a layer's topology against its mesh: index ranges, every node used, each node's
/// corners at its own vertex, and the layer's world mesh is manifold (each node's faces form
/// one fan; no edge between two nodes has more than two faces).
InvariantReport check_layer_topology(const MaterialMesh& mesh, const LayerTopology& topo,
                                     int layer);

}  // namespace lamina
