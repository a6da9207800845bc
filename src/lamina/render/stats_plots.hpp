#pragma once
/// The charts drawn from stats.jsonl: time per frame by stage (the paper's Figure 4),
/// triangle and vertex counts, energies, and handle forces.
#include <map>
#include <string>
#include <vector>

#include "lamina/render/plot.hpp"
#include "lamina/render/run_data.hpp"

namespace lamina::render {

/// A chart and the file stem it is saved under (OUT/render/plots/<name>.png).
struct NamedPlot {
  std::string name;
  Plot plot;
};

/// The four charts, in a fixed order: "time", "triangles", "energy", "handle_forces".
/// Keys a run did not write become empty series.
std::vector<NamedPlot> stats_plots(const std::map<int, FrameStats>& stats);

}  // namespace lamina::render
