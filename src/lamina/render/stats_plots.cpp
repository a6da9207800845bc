#include "lamina/render/stats_plots.hpp"

#include <algorithm>
#include <limits>
#include <set>

namespace lamina::render {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

template <class Get>
Series series(const std::map<int, FrameStats>& stats, const std::string& label, int colour,
              Get get) {
  Series s{label, {}, series_color(colour)};
  for (const auto& [frame, st] : stats) s.y.push_back(get(st));
  return s;
}

}  // namespace

std::vector<NamedPlot> stats_plots(const std::map<int, FrameStats>& stats) {
  std::vector<double> x;
  for (const auto& [frame, st] : stats) x.push_back(frame);
  std::vector<NamedPlot> out;

  // Time per frame: stages stacked in pipeline order (any others after), total on top.
  Plot time{"Simulation time per frame", "frame", "ms", x, {}, {}, true};
  std::vector<std::string> stages = {"remesh", "dynamics", "fracture", "output"};
  std::set<std::string> extra;
  for (const auto& [frame, st] : stats)
    for (const auto& [k, v] : st.stage_ms)
      if (std::find(stages.begin(), stages.end(), k) == stages.end()) extra.insert(k);
  stages.insert(stages.end(), extra.begin(), extra.end());
  int c = 0;
  for (const std::string& stage : stages) {
    const int colour = c++;
    time.areas.push_back(series(stats, stage, colour, [&](const FrameStats& st) {
      auto it = st.stage_ms.find(stage);
      return it == st.stage_ms.end() ? kNaN : it->second;
    }));
  }
  time.lines.push_back(
      series(stats, "total (wall)", 7, [](const FrameStats& st) { return st.wall_ms; }));
  out.push_back({"time", time});

  Plot tri{"Mesh size", "frame", "count", x, {}, {}, true};
  tri.lines.push_back(
      series(stats, "triangles", 0, [](const FrameStats& st) { return st.triangles; }));
  tri.lines.push_back(
      series(stats, "vertices", 1, [](const FrameStats& st) { return st.vertices; }));
  out.push_back({"triangles", tri});

  Plot energy{"Energy", "frame", "J", x, {}, {}, true};
  energy.lines.push_back(
      series(stats, "kinetic", 3, [](const FrameStats& st) { return st.kinetic_energy; }));
  energy.lines.push_back(
      series(stats, "elastic", 0, [](const FrameStats& st) { return st.elastic_energy; }));
  out.push_back({"energy", energy});

  Plot forces{"Handle forces |F|", "frame", "N", x, {}, {}, true};
  std::size_t handles = 0;
  for (const auto& [frame, st] : stats) handles = std::max(handles, st.handle_forces.size());
  for (std::size_t h = 0; h < handles; ++h)
    forces.lines.push_back(series(
        stats, "handle " + std::to_string(h), static_cast<int>(h), [h](const FrameStats& st) {
          return h < st.handle_forces.size() ? st.handle_forces[h].norm() : kNaN;
        }));
  out.push_back({"handle_forces", forces});
  return out;
}

}  // namespace lamina::render
