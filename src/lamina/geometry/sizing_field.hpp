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

  /// The wanted edge length at p, metres (a pass over every seed; SizingLookup gives the
  /// same values from the seeds near p).
  double operator()(const Vec2& p) const {
    double d = std::numeric_limits<double>::infinity();
    for (const Vec2& s : seeds) d = std::min(d, (p - s).norm());
    return seeds.empty() ? h_max : std::min(h_max, h_min + gradation * d);
  }
};

/// A SizingSpec with its seeds bucketed in a uniform grid: the same value as the spec at
/// every point, bit for bit, found by looking at the cells around p ring by ring until no
/// unseen seed can be nearer, and never farther than the reach (h_max − h_min) / gradation
/// beyond which a seed cannot lower h below h_max. Refinement asks for h at every face it
/// looks at, so a scan of thousands of seeds per question is what RE_MESH and the replay of
/// a checkpoint would otherwise spend their time on. Keeps a copy of the spec's numbers.
class SizingLookup {
 public:
  explicit SizingLookup(const SizingSpec& spec);
  double operator()(const Vec2& p) const;

 private:
  double h_max_, h_min_, gradation_;
  bool scan_ = true;       ///< few seeds or no finite reach: scan them all, as the spec does
  std::vector<Vec2> all_;  ///< the seeds (for the scan)
  double reach_ = 0.0;     ///< seeds beyond this distance give h_max
  double cell_ = 1.0;
  Vec2 origin_ = Vec2::Zero();
  int nx_ = 0, ny_ = 0;
  std::vector<int> start_;  ///< per cell (row-major), its first seed in by_cell_
  std::vector<Vec2> by_cell_;
};

}  // namespace lamina
