// The paper's Figure 4 for lamina: milliseconds per frame and triangle counts of an adaptive
// run and its dense baseline, side by side. Reads two run folders, writes PREFIX.csv and
// PREFIX.png and prints the medians and their ratio. scripts/refinement-comparison runs the
// two simulations and calls it; `make bench` calls that script.
//
//     lamina_figure4 ADAPTIVE_RUN DENSE_RUN PREFIX
#include <algorithm>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "lamina/core/atomic_file.hpp"
#include "lamina/io/image.hpp"
#include "lamina/render/plot.hpp"
#include "lamina/render/run_data.hpp"
#include "median.hpp"

namespace {

using lamina::render::FrameStats;

using lamina::bench::median;

std::map<int, FrameStats> read_stats(const std::filesystem::path& run) {
  std::ifstream in(run / "stats.jsonl", std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + (run / "stats.jsonl").string());
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::map<int, FrameStats> stats = lamina::render::parse_stats(text);
  if (stats.empty()) throw std::runtime_error((run / "stats.jsonl").string() + " has no frames");
  return stats;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s ADAPTIVE_RUN DENSE_RUN PREFIX\n", argv[0]);
    return 2;
  }
  try {
    using namespace lamina::render;
    const std::map<int, FrameStats> adaptive = read_stats(argv[1]), dense = read_stats(argv[2]);
    const std::string prefix = argv[3];
    constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

    // One row per frame either run reached; a frame one of them lacks is left empty.
    std::vector<int> frames;
    for (const auto& [f, s] : adaptive) frames.push_back(f);
    for (const auto& [f, s] : dense) frames.push_back(f);
    std::sort(frames.begin(), frames.end());
    frames.erase(std::unique(frames.begin(), frames.end()), frames.end());
    std::string csv = "frame,adaptive_ms,adaptive_triangles,dense_ms,dense_triangles\n";
    Plot time{"Time per frame", "frame", "ms", {}, {}, {}, true};
    Plot tris{"Triangles", "frame", "count", {}, {}, {}, true};
    Series a_ms{"adaptive", {}, series_color(0)}, d_ms{"dense", {}, series_color(1)};
    Series a_tri{"adaptive", {}, series_color(0)}, d_tri{"dense", {}, series_color(1)};
    auto cell = [](double v, int digits) {
      if (v != v) return std::string();
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.*f", digits, v);
      return std::string(buf);
    };
    for (int f : frames) {
      const auto a = adaptive.find(f), d = dense.find(f);
      const double am = a == adaptive.end() ? kNaN : a->second.wall_ms;
      const double at = a == adaptive.end() ? kNaN : a->second.triangles;
      const double dm = d == dense.end() ? kNaN : d->second.wall_ms;
      const double dt = d == dense.end() ? kNaN : d->second.triangles;
      csv += std::to_string(f) + "," + cell(am, 1) + "," + cell(at, 0) + "," + cell(dm, 1) + "," +
             cell(dt, 0) + "\n";
      time.x.push_back(f);
      tris.x.push_back(f);
      a_ms.y.push_back(am);
      d_ms.y.push_back(dm);
      a_tri.y.push_back(at);
      d_tri.y.push_back(dt);
    }
    time.lines = {a_ms, d_ms};
    tris.lines = {a_tri, d_tri};
    lamina::write_file_atomic(prefix + ".csv", csv);

    // The two charts one above the other, as in the paper's figure.
    const int w = 800, h = 360;
    const lamina::Image top = draw_plot(time, w, h).rasterize(3);
    const lamina::Image bottom = draw_plot(tris, w, h).rasterize(3);
    lamina::Image both(top.width, top.height + bottom.height);
    std::copy(top.rgb.begin(), top.rgb.end(), both.rgb.begin());
    std::copy(bottom.rgb.begin(), bottom.rgb.end(),
              both.rgb.begin() + static_cast<std::ptrdiff_t>(top.rgb.size()));
    lamina::write_png(prefix + ".png", both);

    std::vector<double> am, dm, at, dt;
    for (const auto& [f, s] : adaptive) {
      am.push_back(s.wall_ms);
      at.push_back(s.triangles);
    }
    for (const auto& [f, s] : dense) {
      dm.push_back(s.wall_ms);
      dt.push_back(s.triangles);
    }
    std::printf("adaptive: %zu frames, median %.1f ms per frame, triangles %.0f to %.0f\n",
                am.size(), median(am), *std::min_element(at.begin(), at.end()),
                *std::max_element(at.begin(), at.end()));
    std::printf("dense:    %zu frames, median %.1f ms per frame, triangles %.0f to %.0f\n",
                dm.size(), median(dm), *std::min_element(dt.begin(), dt.end()),
                *std::max_element(dt.begin(), dt.end()));
    std::printf("dense / adaptive, median ms per frame: %.2f\n", median(dm) / median(am));
    std::printf("wrote %s.csv and %s.png\n", prefix.c_str(), prefix.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lamina_figure4: %s\n", e.what());
    return 1;
  }
  return 0;
}
