#pragma once
/// The material-space constrained Delaunay triangulation (DESIGN §4, §5.4). CGAL lives only
/// in triangulation.cpp; this header shows plain types.
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "lamina/core/types.hpp"
#include "lamina/mesh/material_mesh.hpp"

namespace lamina {

/// The region to mesh: a simple CCW outline, holes inside it, and notches (pre-cut
/// segments, cut in every layer) that may start on the outline.
struct Domain {
  std::vector<Vec2> outline;
  std::vector<std::vector<Vec2>> holes;
  std::vector<std::array<Vec2, 2>> notches;
};

/// A sizing field: the wanted edge length (metres) at a material point.
using SizingField = std::function<double(const Vec2&)>;

struct RefineOptions {
  double max_edge = 0.04;        ///< no edge longer than this anywhere
  double shape_bound_b = 0.125;  ///< sin² of the minimum angle (0.125 ⇔ r/l ≤ √2 ⇔ 20.7°)
  /// With a positive value, refinement leaves alone what is already this fine: a constrained
  /// edge shorter than this is not split because a point encroaches it, and a triangle whose
  /// shortest edge is shorter is not split for its shape (only for its size). Cracks that meet
  /// at small angles then keep triangles of about this size in their corners, instead of
  /// the ever smaller ones the √2 bound asks for there. 0 is plain Delaunay refinement.
  double keep_below = 0.0;
};

struct CoarsenResult {
  std::vector<std::int64_t> removed;  ///< stable ids, in removal order
  /// The triangulation differs from before: a vertex was removed, or one put back came back
  /// with other neighbours (points on a common circle have more than one Delaunay star).
  bool changed = false;
};

class Triangulation {
 public:
  /// Inserts the outline, holes and notches as constraints. The mesh has no Steiner points
  /// until refine() is called. Stable ids start at 0 in insertion order (outline, holes,
  /// notch ends); vertices CGAL adds later get the next ids in (x, y) order. Inside and
  /// outside are told apart by boundary nesting, so holes need no seed points. Throws
  /// Error(InvalidScene) for fewer than 3 outline points, a non-finite point, or num_layers
  /// outside [1, 32].
  Triangulation(const Domain& domain, int num_layers);
  ~Triangulation();
  Triangulation(Triangulation&&) noexcept;
  Triangulation& operator=(Triangulation&&) noexcept;
  Triangulation(const Triangulation&) = delete;
  Triangulation& operator=(const Triangulation&) = delete;

  /// Delaunay refinement with the √2 quality bound and triangles no larger than
  /// min(max_edge, h(centroid)). Existing vertices stay; constrained edges may be split and
  /// their sub-edges inherit their layer marks. `h` must return a positive length wherever
  /// it is asked. Throws std::invalid_argument for max_edge ≤ 0, b outside [0, 0.125], or
  /// a non-positive h.
  void refine(const RefineOptions& options, const SizingField& h = {});

  /// Inserts the segment a–b as a constraint cut in the layers of `layer_mask` (a crack).
  /// Each endpoint snaps to an existing vertex closer than `snap_distance`, else onto a
  /// constrained edge closer than that, so a crack that nearly reaches a boundary or an older
  /// cut ends exactly on it. The cut then passes through every existing vertex closer than
  /// `snap_distance` to it (it bends there by at most that distance), so no vertex is left
  /// beside a new constraint at a distance refinement could not resolve. Where the segment
  /// crosses an existing constraint, the crossing
  /// point (computed in double on the crossed edge, or that edge's end when closer than
  /// `snap_distance`) splits both; where it runs along a constrained edge, that edge's marks
  /// gain `layer_mask`. Returns the stable ids of the vertices along the cut from a to b
  /// (empty when both ends snap to one vertex). Throws std::invalid_argument for a mask of 0
  /// or with bits beyond num_layers().
  std::vector<std::int64_t> insert_cut(const Vec2& a, const Vec2& b, std::uint32_t layer_mask,
                                       double snap_distance);

  /// Coarsening: tries the vertices with these stable ids in order and removes each whose
  /// hole, re-triangulated, meets what refine() would ask of it under the same options and
  /// field (size, and the shape bound except for triangles finer than keep_below); a vertex
  /// that would leave a worse hole is put back where it was. A vertex next to one removed
  /// in this call is skipped, so every hole is a star of the mesh as it was. Other vertices
  /// stay where they are, and a removed id is never given out again. Throws
  /// std::invalid_argument, before changing anything, for an id that is not a vertex or is
  /// repeated, or a vertex on a constraint (an outline, hole, notch or cut passes through it).
  CoarsenResult coarsen(const std::vector<std::int64_t>& candidates, const RefineOptions& options,
                        const SizingField& h = {});

  /// The current mesh: in-domain faces CCW, vertices that touch them, constrained edges with
  /// their marks. Vertex rows are ordered by stable id, faces canonically, so two
  /// triangulations built the same way extract to identical arrays.
  MaterialMesh extract() const;
  /// The same arrays as extract(), found from what changed since `previous`, which must be
  /// the last mesh extracted from this triangulation: its faces that are still there keep
  /// their order, new ones are merged in, new vertices follow the old ones. Cuts and
  /// refinement only add vertices, and cost a pass over the faces instead of a sort; after a
  /// change that removes a vertex (or with any other `previous`) the mesh is extracted
  /// whole. `local`, if given, tells which was done.
  MaterialMesh extract_after(const MaterialMesh& previous, bool* local = nullptr) const;

  int num_layers() const;

  /// Whether every face's in-domain mark is what marking the whole triangulation from
  /// scratch gives (a cut marks only the faces around it; tests check it against this).
  bool domain_marks_hold() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace lamina
