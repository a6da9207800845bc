#pragma once
/// The material triangulation's change log: every change the sheet's mesh went through, in
/// order. A checkpoint stores the log, and replaying it on the scene's domain rebuilds the
/// triangulation exactly (Triangulation's refine, insert_cut and coarsen are deterministic).
#include <cstdint>
#include <vector>

#include "lamina/core/types.hpp"
#include "lamina/geometry/sizing_field.hpp"

namespace lamina {

struct RefineOptions;  // geometry/triangulation.hpp

/// One topology change of the material triangulation, in the order they happened; replaying
/// them on the scene's domain rebuilds the triangulation exactly.
struct TopologyOp {
  /// Refine meshes the sheet (the first mesh); Remesh is RE_MESH's refinement, which leaves
  /// alone what is finer than half of sizing.h_min (RefineOptions::keep_below); Coarsen
  /// tries the `candidates` for removal under the same options (Triangulation::coarsen).
  enum class Kind : std::uint8_t { Refine = 0, Cut = 1, Remesh = 2, Coarsen = 3 };
  Kind kind = Kind::Refine;
  double max_edge = 0.0;                    ///< Refine, Remesh
  double shape_bound_b = 0.0;               ///< Refine, Remesh
  SizingSpec sizing;                        ///< Refine, Remesh
  Vec2 a = Vec2::Zero(), b = Vec2::Zero();  ///< Cut
  std::uint32_t mask = 0;                   ///< Cut: layers cut
  double snap = 0.0;                        ///< Cut
  std::vector<std::int64_t> candidates;     ///< Coarsen: stable ids tried, in order
};

/// RE_MESH's own ops (Remesh, Coarsen) leave alone what is finer than this fraction of their
/// sizing's h_min (RefineOptions::keep_below): small angles between cracks keep triangles of
/// about that size instead of ever smaller ones.
constexpr double kRemeshKeepBelow = 0.5;

/// The refinement options the triangulation runs `op` with (a Refine, Remesh or Coarsen).
RefineOptions refine_options(const TopologyOp& op);

}  // namespace lamina
