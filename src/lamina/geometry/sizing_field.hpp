#pragma once
/// The sizing field of adaptive refinement (DESIGN §5.4): h_min at seed points (crack tips,
/// notch ends, nodes about to break and the short rays ahead of them), growing linearly with
/// distance at `gradation`, capped at h_max. A plain description rather than a closure, so
/// the refinements of a run can be written to a checkpoint and replayed.
#include <algorithm>
#include <limits>
#include <vector>

#include "lamina/core/types.hpp"

namespace lamina {

struct SizingSpec {
  double h_max = 0.04;
  double h_min = 0.01;
  double gradation = 0.5;  ///< dh/ds
  std::vector<Vec2> seeds;

  /// The wanted edge length at p, metres.
  double operator()(const Vec2& p) const {
    double d = std::numeric_limits<double>::infinity();
    for (const Vec2& s : seeds) d = std::min(d, (p - s).norm());
    return seeds.empty() ? h_max : std::min(h_max, h_min + gradation * d);
  }
};

}  // namespace lamina
