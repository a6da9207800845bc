#pragma once
/// `lamina render OUT`: the entry point the command line calls. Renders a run folder's
/// frames to PNG (and an MP4), its material-space view, and plots of its statistics.
#include <filesystem>
#include <optional>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "lamina/render/camera.hpp"
#include "lamina/render/run_data.hpp"

namespace lamina::render {

struct RenderOptions {
  std::optional<std::string> mp4;             ///< --mp4 FILE: also encode the frames as H.264
  int width = 960;                            ///< --width, pixels
  int height = 540;                           ///< --height, pixels
  std::optional<std::pair<int, int>> frames;  ///< --frames A:B, inclusive; default all
  std::optional<Camera> camera;               ///< --camera; beats the scene's camera
  bool material = false;                      ///< --material: the material-space view
  bool plot = false;                          ///< --plot: charts from stats.jsonl
  bool wireframe = false;                     ///< --wireframe: edges over the 3D surfaces
  bool ground = true;      ///< a ground with the sheet's soft shadow (--no-ground leaves it out)
  bool cuts = true;        ///< cut edges stroked in red (--no-cuts leaves them out)
  bool separation = true;  ///< colour material-view triangles by separation/threshold
  int supersample = 3;     ///< anti-aliasing: samples per pixel along each axis
  int threads = 0;         ///< frames rendered at once; 0 = all cores
  std::string ffmpeg = "ffmpeg";  ///< the ffmpeg program (name on PATH or path)
  /// Progress as one line rewritten in place (for a terminal); otherwise a plain line at
  /// each tenth of the work, so logs hold no carriage returns.
  bool redraw_progress = false;
};

/// What a render produced.
struct RenderSummary {
  int frames = 0;                     ///< 3D frames written (OUT/render/frame_<FFFFF>.png)
  int material_views = 0;             ///< OUT/render/material/<FFFFF>.png + .svg
  int plots = 0;                      ///< OUT/render/plots/<name>.png + .svg
  bool mp4 = false;                   ///< the MP4 was written
  std::vector<std::string> warnings;  ///< also printed to the progress stream
};

/// Parses --frames: "A:B" (inclusive), "A:" (A to the end), ":B", or "N" (one frame).
/// Throws Error(Usage) naming the text on anything else or when A > B or A < 0.
std::pair<int, int> parse_frame_range(const std::string& text);

/// Parses --camera "ex,ey,ez:tx,ty,tz[:fov_deg]" (eye, target, optional vertical field of
/// view; up is +z). Throws Error(Usage) on malformed text.
Camera parse_camera(const std::string& text);

/// The camera of the 3D frames: options.camera, else the scene's camera, else one framing
/// `run_box` (run_bounds of the run: every frame, not only those rendered, so a partial
/// render matches the full one).
Camera frame_camera(const RunData& run, const RenderOptions& options,
                    const Eigen::AlignedBox3d& run_box);

/// Renders the run in `out`. The 3D frames are drawn unless only --material or --plot is
/// asked for (with --mp4 they always are). A line of progress goes to `progress`, and
/// warnings too. Output files do not depend on `threads`.
/// Throws Error(MissingInput) if `out`, its scene.resolved.json, its frames (for 3D and
/// material views) or its stats.jsonl (for plots) are missing; Error(Usage) for bad options
/// or an empty frame range; Error(Io) if a file cannot be written or ffmpeg fails.
RenderSummary render_run(const std::filesystem::path& out, const RenderOptions& options,
                         std::ostream& progress);

}  // namespace lamina::render
