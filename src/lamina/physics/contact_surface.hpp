#pragma once
/// What self-contact sees of the sheet: every layer's triangles and edges over the global
/// node numbering, how thick each node's surface is, and which pairs of primitives are not
/// contacts at all — neighbours, the two lips of a cut, and layers still held by springs.
/// Rebuilt after every topology change; only the springs' state changes between.
#include <array>
#include <vector>

#include "lamina/core/types.hpp"
#include "lamina/mesh/material_mesh.hpp"
#include "lamina/physics/sheet_model.hpp"

namespace lamina {

struct ContactSurface {
  std::vector<std::array<int, 3>> faces;       ///< |T| node triangles, layer-major
  std::vector<std::array<int, 2>> edges;       ///< |E| node edges (a < b), ascending
  std::vector<std::array<int, 3>> face_edges;  ///< |T| edge k of a face joins corners k, k + 1
  std::vector<int> node_layer;                 ///< |N|
  /// |N| material point: nodes of one layer whose material vertices coincide (the two lips
  /// of a cut) share it.
  std::vector<int> node_point;
  /// |N| whether the node lies on a cut: another node of its layer shares its material point.
  std::vector<char> on_cut;
  Points2 node_uv;                  ///< |N|×2 material coordinates
  std::vector<double> node_radius;  ///< |N| the distance contact keeps around the node's surface, m
  std::vector<double> face_reach;   ///< |T| the face's longest material edge, m
  Points2 face_centre;              ///< |T|×2 material centroid
  double layer_gap = 0.0;           ///< the layers' rest distance, m
  /// |N| whether an alive spring holds the node to another layer; mark_held_nodes sets it.
  std::vector<char> held;

  int num_nodes() const { return static_cast<int>(node_layer.size()); }
  /// The distance two nodes' surfaces keep: the sum of their radii within a layer; between
  /// layers at most the layers' rest distance, so layers that lie where the scene put them
  /// are not pushed apart.
  double gap(int a, int b) const;
};

/// The contact surface of `model` over `mesh`, each layer's radius `layer_radius[L]`;
/// `faces` are the model's element nodes (SheetData::element_corners).
ContactSurface contact_surface(const SheetModel& model, const MaterialMesh& mesh,
                               const std::vector<std::array<int, 3>>& faces,
                               const std::vector<double>& layer_radius, double layer_gap);

/// Marks the nodes an alive spring holds to another layer.
void mark_held_nodes(const SheetModel& model, ContactSurface& surface);

/// Whether node n and face f can be in contact: not if n is a corner of f; in one layer, not
/// if n lies at a corner's material point (the other lip of a cut) or within two gaps of
/// the face in material space (neighbours, however thick the layer), nor, where one of them
/// lies on a cut, within the face's longest edge (the crumpled triangles at a crack's tip,
/// which the membrane holds, not contact); across layers, not
/// if springs hold them there, within the face's reach in material space.
bool vertex_face_pair(const ContactSurface& surface, int n, int f);
/// The same for edges e and g.
bool edge_edge_pair(const ContactSurface& surface, int e, int g);
/// Whether faces f and g, which share no node, can hold pairs in contact at all: not faces of
/// one layer that lie within two gaps of each other everywhere in material space, nor faces
/// of two layers within each other's reach there while a spring holds one of their nodes
/// (the broad phase's first filter; the pair rules above decide the rest).
bool faces_may_touch(const ContactSurface& surface, int f, int g);
/// Whether faces f and g can cross each other without a defect: not if they share a node or,
/// in one layer, a material point (the faces on either side of a cut).
bool face_face_pair(const ContactSurface& surface, int f, int g);

}  // namespace lamina
