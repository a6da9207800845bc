#pragma once
/// What a run shows of one layer at one frame: its world mesh, a vertex per node, with
/// per-face stress. The simulation makes it; io writes and reads it (PLY, OBJ, VTU) and
/// render draws it.
#include "lamina/core/types.hpp"

namespace lamina {

/// One layer at one frame: a vertex per node.
struct LayerFrame {
  Points3 x;        ///< |N|×3 world positions
  Points2 uv;       ///< |N|×2 material coordinates
  Points3 v;        ///< |N|×3 velocities
  Triangles faces;  ///< |F|×3 node indices
  Points3 stress;   ///< |F|×3 material-frame stress (σ_uu, σ_vv, σ_uv), Pa
};

}  // namespace lamina
