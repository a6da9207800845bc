#pragma once
/// Where a crack through a node runs (paper §6, DESIGN §5.5): the line through the node's
/// material vertex along a direction, clipped to the node's wedge. From an interior node it
/// runs both ways to the wedge's outer edges; from a node whose vertex already touches a
/// boundary or a cut of its layer (a crack tip, an edge of the sheet) it runs one way only,
/// into the material, on the side farthest from those constraints.
#include <array>
#include <vector>

#include "lamina/core/types.hpp"
#include "lamina/mesh/layer_topology.hpp"
#include "lamina/mesh/material_mesh.hpp"
#include "lamina/mesh/vertex_fans.hpp"

namespace lamina {

/// One half of the crack line, from the vertex along ±direction.
struct CrackRay {
  bool in_wedge = false;           ///< the ray enters one of the wedge's faces
  double reach = 0.0;              ///< distance from the vertex to the wedge's outer edge, m
  Vec2 end = Vec2::Zero();         ///< where it leaves the wedge
  double constraint_angle = M_PI;  ///< smallest angle to a constraint at the vertex, rad
  bool used = false;               ///< this half is part of the crack
};

struct CrackPath {
  Vec2 origin = Vec2::Zero();      ///< the node's material vertex
  Vec2 direction = Vec2::UnitX();  ///< unit crack direction (⊥ the opening direction)
  std::array<CrackRay, 2> ray;     ///< along +direction and −direction
  /// Length of the crack inside the wedge: the sum of the used rays' reaches, m.
  double length() const;
};

/// The crack line through node `node` of `topo` (layer `layer`) along `direction`.
CrackPath crack_path(const MaterialMesh& mesh, const LayerTopology& topo, const VertexFans& fans,
                     int layer, int node, const Vec2& direction);

}  // namespace lamina
