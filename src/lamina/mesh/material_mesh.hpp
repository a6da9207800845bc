#pragma once
/// The material mesh: the rest state shared by all layers, extracted from the triangulation
/// after every topology change (DESIGN §4).
#include <cstdint>
#include <vector>

#include "lamina/core/types.hpp"

namespace lamina {

enum class EdgeKind : std::uint8_t {
  Boundary = 0,  ///< outline or hole boundary
  Cut = 1,       ///< a crack made during the run
  PreCut = 2,    ///< a notch from the scene file
};

/// A constrained edge of the triangulation. Bit L of layer_mask set ⇔ the edge is cut in
/// layer L (boundary edges carry no mask: nothing lies on their other side).
struct ConstrainedEdge {
  int va = -1;
  int vb = -1;
  std::uint32_t layer_mask = 0;
  EdgeKind kind = EdgeKind::Boundary;
};

struct MaterialMesh {
  Points2 X;                            ///< |V|×2 material (UV) coordinates, metres
  Triangles F;                          ///< |F|×3, counter-clockwise
  std::vector<std::int64_t> vertex_id;  ///< |V| stable ids, kept across extractions
  std::vector<ConstrainedEdge> edges;   ///< constrained edges, va < vb

  int num_vertices() const { return static_cast<int>(X.rows()); }
  int num_faces() const { return static_cast<int>(F.rows()); }
  /// The corner (0, 1 or 2) of face f at vertex v, which must be one of its vertices.
  int corner_of(int f, int v) const { return F(f, 0) == v ? 0 : (F(f, 1) == v ? 1 : 2); }
  /// Signed area of face f (positive when counter-clockwise).
  double face_area(int f) const;
  /// Sum of face areas.
  double total_area() const;
  /// Smallest interior angle over all faces, degrees.
  double min_angle_deg() const;
  /// Longest edge over all faces, metres.
  double max_edge_length() const;
};

/// Whether two material meshes have the same vertices, faces, vertex ids and number of
/// constrained edges, bit for bit.
bool same_arrays(const MaterialMesh& a, const MaterialMesh& b);
/// The first constrained edge that differs between two meshes of as many edges, or −1.
int first_different_edge(const MaterialMesh& a, const MaterialMesh& b);

}  // namespace lamina
