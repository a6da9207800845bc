#pragma once
/// When the front of a crack reached each material vertex it passed, per layer: the crack
/// speed limit (fracture.max_crack_speed) times a tip's next step from it. The cut loop keeps
/// them from run to run and a checkpoint carries them, so that a resumed run steps its tips
/// exactly as the run it continues.
#include <cstdint>
#include <vector>

namespace lamina {

struct CrackArrival {
  int layer = 0;
  std::int64_t vertex_id = -1;  ///< the material vertex's stable id
  double time = 0.0;            ///< s
};

/// Sorted by (layer, vertex_id), one entry per pair.
using CrackArrivals = std::vector<CrackArrival>;

}  // namespace lamina
