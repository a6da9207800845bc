#pragma once
/// One frame of a run as something to draw: each layer's world mesh in its colour, its cut
/// edges highlighted, and the obstacles at their pose.
#include <Eigen/Geometry>
#include <vector>

#include "lamina/io/ply.hpp"
#include "lamina/mesh/material_mesh.hpp"
#include "lamina/render/run_data.hpp"
#include "lamina/render/world_view.hpp"

namespace lamina::render {

/// The files of one frame, read.
struct FrameData {
  int frame = 0;
  std::vector<LayerFrame> layers;  ///< one per layer
  MaterialMesh material;           ///< the newest material mesh numbered ≤ frame
  bool has_material = false;
  std::vector<ObstaclePose> poses;  ///< one per obstacle
};

/// Reads the layer PLYs, the material mesh and the obstacle poses of `frame`.
FrameData load_frame(const RunData& run, int frame);

/// The world edges cut in `layer`: each material edge whose mask has bit `layer`, on every
/// face that has it (so both lips of a crack are drawn). Needs the layer's faces in the
/// material mesh's face order; returns nothing if the face counts differ.
std::vector<std::pair<Vec3, Vec3>> cut_segments(const LayerFrame& layer, const MaterialMesh& mesh,
                                                int layer_index);

/// Bounding box of the vertices of a layer's pieces (nodes joined by faces) that hold at
/// least `min_share` of its faces; the largest piece always counts. Empty without faces.
Eigen::AlignedBox3d sheet_bounds(const LayerFrame& layer, double min_share);

/// What the camera frames at one frame: the sheet, without fragments of less than 5 % of a
/// layer's faces (they fall away and would shrink the sheet to a speck), and the sphere, box
/// and mesh obstacles no larger than twice the sheet that come within a quarter of its size
/// of it (a floor-sized box, or a ball flying off after it passed, would do the same).
Eigen::AlignedBox3d frame_bounds(const RunData& run, const FrameData& frame);

/// The union of frame_bounds over every frame of the run (frames are read in parallel,
/// combined in order).
Eigen::AlignedBox3d run_bounds(const RunData& run);

/// Where the ground goes for a run whose frames fill `focus`: against gravity (+z without
/// it), on the highest plane obstacle facing up that lies below the focus's centre (not
/// drawn again, but shadowed), else just under the focus's lowest point; its square and
/// fade scale with the focus's size. `plane_obstacle`, if given, receives that obstacle's
/// index, or -1.
Ground ground_for(const RunData& run, const Eigen::AlignedBox3d& focus,
                  int* plane_obstacle = nullptr);

/// Everything to draw for a frame; `focus` (the run's box) places the planes' squares and
/// the ground, which is left out when `ground` is false; the cut edges are stroked unless
/// `cuts` is false. Layers shade smooth and cast the ground's shadow, as do the sphere, box
/// and mesh obstacles.
WorldScene frame_scene(const RunData& run, const FrameData& frame, const Eigen::AlignedBox3d& focus,
                       bool ground = true, bool cuts = true);

}  // namespace lamina::render
