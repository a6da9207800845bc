#include "lamina/render/render_run.hpp"

#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cstdlib>
#include <memory>
#include <mutex>
#include <sstream>

#include "lamina/core/atomic_file.hpp"
#include "lamina/core/error.hpp"
#include "lamina/render/frame_scene.hpp"
#include "lamina/render/material_view.hpp"
#include "lamina/render/run_data.hpp"
#include "lamina/render/separation_ratio.hpp"
#include "lamina/render/stats_plots.hpp"
#include "lamina/render/video.hpp"
#include "lamina/render/world_view.hpp"

namespace lamina::render {
namespace {

namespace fs = std::filesystem;

bool parse_int(const std::string& s, int& out) {
  if (s.empty()) return false;
  char* end = nullptr;
  const long v = std::strtol(s.c_str(), &end, 10);
  if (*end != '\0' || v < 0 || v > 99999) return false;
  out = static_cast<int>(v);
  return true;
}

bool parse_vec3(const std::string& s, Vec3& out) {
  std::istringstream in(s);
  std::string part;
  int k = 0;
  while (std::getline(in, part, ',')) {
    if (k == 3) return false;
    char* end = nullptr;
    out[k++] = std::strtod(part.c_str(), &end);
    if (part.empty() || *end != '\0') return false;
  }
  return k == 3;
}

void make_dir(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw Error(ErrorKind::Io, dir.string(), "cannot create folder: " + ec.message());
}

/// Progress of a batch of tasks finishing on any thread: one line rewritten in place on a
/// terminal, otherwise a line each time another tenth of the tasks is done.
class Progress {
 public:
  Progress(std::ostream& out, std::string what, int total, bool redraw)
      : out_(out), what_(std::move(what)), total_(total), redraw_(redraw) {}
  void tick() {
    const std::lock_guard<std::mutex> lock(mutex_);
    ++done_;
    const std::string line =
        "render: " + what_ + " " + std::to_string(done_) + "/" + std::to_string(total_);
    if (redraw_) {
      out_ << "\r" << line << (done_ == total_ ? "\n" : "") << std::flush;
      return;
    }
    const int tenth = 10 * done_ / total_;
    if (tenth != last_tenth_) {
      last_tenth_ = tenth;
      out_ << line << "\n" << std::flush;
    }
  }

 private:
  std::ostream& out_;
  std::string what_;
  int total_, done_ = 0, last_tenth_ = 0;
  bool redraw_;
  std::mutex mutex_;
};

std::vector<int> select_frames(const std::vector<int>& all, const RenderOptions& opt) {
  std::vector<int> out;
  for (int f : all)
    if (!opt.frames || (f >= opt.frames->first && f <= opt.frames->second)) out.push_back(f);
  if (out.empty()) {
    std::string have =
        all.empty() ? "none" : std::to_string(all.front()) + ".." + std::to_string(all.back());
    throw Error(ErrorKind::Usage, "--frames",
                "no frames in " + std::to_string(opt.frames->first) + ":" +
                    std::to_string(opt.frames->second) + " (the run has frames " + have + ")");
  }
  return out;
}

void warn(RenderSummary& summary, std::ostream& progress, const std::string& text) {
  progress << "warning: " << text << "\n";
  summary.warnings.push_back(text);
}

void render_frames(const RunData& run, const RenderOptions& opt, std::ostream& progress,
                   RenderSummary& summary) {
  if (run.frames.empty())
    throw Error(ErrorKind::MissingInput, (run.dir / "frames").string(),
                "no layer<L>_<FFFFF>.ply files to render");
  const std::vector<int> frames = select_frames(run.frames, opt);
  const Eigen::AlignedBox3d box = run_bounds(run);
  const Camera camera = frame_camera(run, opt, box);
  WorldStyle style;
  style.supersample = opt.supersample;
  style.wireframe = opt.wireframe;

  const fs::path dir = run.dir / "render";
  make_dir(dir);
  std::vector<fs::path> pngs(frames.size());
  Progress bar(progress, "frames", static_cast<int>(frames.size()), opt.redraw_progress);
  tbb::parallel_for(std::size_t(0), frames.size(), [&](std::size_t i) {
    const FrameData fd = load_frame(run, frames[i]);
    pngs[i] = dir / ("frame_" + frame_tag(frames[i]) + ".png");
    write_png(pngs[i], draw_world(frame_scene(run, fd, box, opt.ground, opt.cuts), camera,
                                  opt.width, opt.height, style));
    bar.tick();
  });
  summary.frames = static_cast<int>(frames.size());

  if (!opt.mp4) return;
  if (!ffmpeg_available(opt.ffmpeg)) {
    warn(summary, progress,
         "ffmpeg (" + opt.ffmpeg + ") not found: no " + *opt.mp4 +
             " written; the PNG frames are in " + dir.string());
    return;
  }
  // Frames on disk are `output.every` simulated frames apart; play them in real time.
  const double fps = run.fps / std::max(1, run.output_every);
  progress << "render: encoding " << *opt.mp4 << "\n";
  encode_mp4(pngs, fps, *opt.mp4, opt.ffmpeg, dir / "ffmpeg.log");
  summary.mp4 = true;
}

void render_material(const RunData& run, const RenderOptions& opt, std::ostream& progress,
                     RenderSummary& summary) {
  // Every frame with layer files, or, without them, each saved material mesh.
  const std::vector<int>& all = run.frames.empty() ? run.material_frames : run.frames;
  if (run.material_frames.empty())
    throw Error(ErrorKind::MissingInput, (run.dir / "material").string(),
                "no material/<FFFFF>.ply files to draw");
  const std::vector<int> frames = select_frames(all, opt);
  const fs::path dir = run.dir / "render" / "material";
  make_dir(dir);
  Progress bar(progress, "material views", static_cast<int>(frames.size()), opt.redraw_progress);
  tbb::parallel_for(std::size_t(0), frames.size(), [&](std::size_t i) {
    const int frame = frames[i];
    const fs::path mp = run.material_path(frame);
    if (mp.empty()) {
      bar.tick();
      return;
    }
    MaterialViewInput in;
    const MaterialMesh mesh = read_material_ply(mp);
    in.mesh = &mesh;
    in.layer_colors = run.layer_colors;
    in.title =
        "frame " + std::to_string(frame) + "   " + std::to_string(mesh.num_faces()) + " triangles";
    if (opt.separation && !run.frames.empty() &&
        std::binary_search(run.frames.begin(), run.frames.end(), frame)) {
      std::vector<LayerFrame> layers;
      for (int l = 0; l < run.num_layers; ++l)
        layers.push_back(read_layer_ply(run.layer_path(l, frame)));
      in.separation =
          face_separation_ratio(layers, mesh, run.toughness, run.thickness, run.criterion);
      // A run at rest has no stress: keep the plain look rather than an all-pale one.
      if (std::all_of(in.separation.begin(), in.separation.end(), [](double r) { return r <= 0; }))
        in.separation.clear();
    }
    const Drawing d = material_view(in, opt.width, opt.height);
    write_png(dir / (frame_tag(frame) + ".png"), d.rasterize(opt.supersample));
    write_file_atomic(dir / (frame_tag(frame) + ".svg"), d.svg());
    bar.tick();
  });
  for (int f : frames)
    if (!run.material_path(f).empty()) ++summary.material_views;
  if (summary.material_views < static_cast<int>(frames.size()))
    warn(summary, progress, "frames before the first material mesh were skipped");
}

void render_plots(const RunData& run, const RenderOptions& opt, std::ostream& progress,
                  RenderSummary& summary) {
  if (!fs::exists(run.dir / "stats.jsonl"))
    throw Error(ErrorKind::MissingInput, (run.dir / "stats.jsonl").string(),
                "not found; plots need the run's statistics");
  std::map<int, FrameStats> stats;
  for (const auto& [frame, st] : run.stats)
    if (!opt.frames || (frame >= opt.frames->first && frame <= opt.frames->second))
      stats[frame] = st;
  if (stats.empty()) warn(summary, progress, "stats.jsonl has no frames to plot");
  const fs::path dir = run.dir / "render" / "plots";
  make_dir(dir);
  for (const NamedPlot& p : stats_plots(stats)) {
    const Drawing d = draw_plot(p.plot, opt.width, opt.height);
    write_png(dir / (p.name + ".png"), d.rasterize(opt.supersample));
    write_file_atomic(dir / (p.name + ".svg"), d.svg());
    ++summary.plots;
  }
  progress << "render: " << summary.plots << " plots in " << dir.string() << "\n";
}

}  // namespace

Camera frame_camera(const RunData& run, const RenderOptions& options,
                    const Eigen::AlignedBox3d& run_box) {
  if (options.camera) return *options.camera;
  if (run.camera) return *run.camera;
  return frame_box(run_box, options.width, options.height);
}

std::pair<int, int> parse_frame_range(const std::string& text) {
  const auto bad = [&](const std::string& why) {
    return Error(ErrorKind::Usage, "--frames",
                 "'" + text + "' " + why + "; expected A:B, A:, :B or N (frame numbers ≥ 0)");
  };
  const std::size_t colon = text.find(':');
  int a = 0, b = 99999;
  if (colon == std::string::npos) {
    if (!parse_int(text, a)) throw bad("is not a frame range");
    return {a, a};
  }
  const std::string lo = text.substr(0, colon), hi = text.substr(colon + 1);
  if (lo.empty() && hi.empty()) throw bad("is not a frame range");
  if ((!lo.empty() && !parse_int(lo, a)) || (!hi.empty() && !parse_int(hi, b)))
    throw bad("is not a frame range");
  if (a > b) throw bad("starts after it ends");
  return {a, b};
}

Camera parse_camera(const std::string& text) {
  const auto bad = [&]() {
    return Error(ErrorKind::Usage, "--camera",
                 "'" + text + "' is not a camera; expected ex,ey,ez:tx,ty,tz[:fov_deg]");
  };
  std::vector<std::string> parts(1);
  for (char c : text) {
    if (c == ':')
      parts.emplace_back();
    else
      parts.back() += c;
  }
  if (parts.size() < 2 || parts.size() > 3) throw bad();
  Camera cam;
  if (!parse_vec3(parts[0], cam.eye) || !parse_vec3(parts[1], cam.target)) throw bad();
  if (parts.size() == 3) {
    char* end = nullptr;
    cam.fov_deg = std::strtod(parts[2].c_str(), &end);
    if (parts[2].empty() || *end != '\0' || !(cam.fov_deg > 0 && cam.fov_deg < 180)) throw bad();
  }
  if ((cam.eye - cam.target).norm() == 0) throw bad();
  return cam;
}

RenderSummary render_run(const fs::path& out, const RenderOptions& opt, std::ostream& progress) {
  if (opt.width < 2 || opt.height < 2 || opt.width > 16384 || opt.height > 16384)
    throw Error(ErrorKind::Usage, "--width/--height",
                std::to_string(opt.width) + "×" + std::to_string(opt.height) +
                    " is not an image size; expected 2..16384 pixels each");
  if (opt.supersample < 1 || opt.supersample > 8)
    throw Error(ErrorKind::Usage, "supersample", "expected 1..8");
  std::unique_ptr<tbb::global_control> limit;
  if (opt.threads > 0)
    limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                  static_cast<std::size_t>(opt.threads));
  const RunData run = load_run(out);
  RenderSummary summary;
  if ((!opt.material && !opt.plot) || opt.mp4) render_frames(run, opt, progress, summary);
  if (opt.material) render_material(run, opt, progress, summary);
  if (opt.plot) render_plots(run, opt, progress, summary);
  return summary;
}

}  // namespace lamina::render
