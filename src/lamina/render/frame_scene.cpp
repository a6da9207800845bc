#include "lamina/render/frame_scene.hpp"

#include <tbb/parallel_for.h>

#include <limits>
#include <map>

#include "lamina/render/obstacle_mesh.hpp"

namespace lamina::render {

FrameData load_frame(const RunData& run, int frame) {
  FrameData fd;
  fd.frame = frame;
  for (int l = 0; l < run.num_layers; ++l)
    fd.layers.push_back(read_layer_ply(run.layer_path(l, frame)));
  const std::filesystem::path mp = run.material_path(frame);
  if (!mp.empty()) {
    fd.material = read_material_ply(mp);
    fd.has_material = true;
  }
  fd.poses = run.obstacle_poses(frame);
  return fd;
}

std::vector<std::pair<Vec3, Vec3>> cut_segments(const LayerFrame& layer, const MaterialMesh& mesh,
                                                int layer_index) {
  std::vector<std::pair<Vec3, Vec3>> out;
  if (layer.faces.rows() != mesh.F.rows() || layer_index < 0 || layer_index >= 32) return out;
  std::map<std::pair<int, int>, std::uint32_t> cut;
  for (const ConstrainedEdge& e : mesh.edges)
    if (e.layer_mask & (1u << layer_index))
      cut[{std::min(e.va, e.vb), std::max(e.va, e.vb)}] = e.layer_mask;
  if (cut.empty()) return out;
  const Eigen::Index n = layer.x.rows();
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int a = mesh.F(f, k), b = mesh.F(f, (k + 1) % 3);
      if (!cut.count({std::min(a, b), std::max(a, b)})) continue;
      const int na = layer.faces(f, k), nb = layer.faces(f, (k + 1) % 3);
      if (na < 0 || nb < 0 || na >= n || nb >= n) continue;
      out.emplace_back(layer.x.row(na).transpose(), layer.x.row(nb).transpose());
    }
  }
  return out;
}

Eigen::AlignedBox3d sheet_bounds(const LayerFrame& layer, double min_share) {
  // Pieces: nodes joined by faces, by union–find.
  const Eigen::Index n = layer.x.rows();
  std::vector<int> parent(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) parent[static_cast<std::size_t>(i)] = static_cast<int>(i);
  auto root = [&](int i) {
    while (parent[static_cast<std::size_t>(i)] != i)
      i = parent[static_cast<std::size_t>(i)] =
          parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(i)])];
    return i;
  };
  auto valid = [&](int i) { return i >= 0 && i < n; };
  for (Eigen::Index f = 0; f < layer.faces.rows(); ++f)
    for (int k = 1; k < 3; ++k) {
      const int a = layer.faces(f, 0), b = layer.faces(f, k);
      if (!valid(a) || !valid(b)) continue;
      const int ra = root(a), rb = root(b);
      if (ra != rb) parent[static_cast<std::size_t>(std::max(ra, rb))] = std::min(ra, rb);
    }
  std::vector<int> faces_of(static_cast<std::size_t>(n), 0);
  int counted = 0;
  for (Eigen::Index f = 0; f < layer.faces.rows(); ++f)
    if (valid(layer.faces(f, 0))) {
      ++faces_of[static_cast<std::size_t>(root(layer.faces(f, 0)))];
      ++counted;
    }
  int largest = 0;
  for (int c : faces_of) largest = std::max(largest, c);
  // Pieces of at least min_share of the faces count; the largest always does.
  const double keep = std::min(static_cast<double>(largest), min_share * counted);
  Eigen::AlignedBox3d box;
  for (Eigen::Index f = 0; f < layer.faces.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = layer.faces(f, k);
      if (!valid(a) || faces_of[static_cast<std::size_t>(root(a))] < keep) continue;
      if (layer.x.row(a).allFinite()) box.extend(layer.x.row(a).transpose());
    }
  return box;
}

Eigen::AlignedBox3d frame_bounds(const RunData& run, const FrameData& frame) {
  constexpr double kPieceShare = 0.05;  // smaller fragments do not move the camera
  Eigen::AlignedBox3d sheet;
  for (const LayerFrame& l : frame.layers) {
    const Eigen::AlignedBox3d b = sheet_bounds(l, kPieceShare);
    if (!b.isEmpty()) sheet.extend(b);
  }
  Eigen::AlignedBox3d box = sheet;
  const double size = sheet.isEmpty() ? 0.0 : sheet.diagonal().norm();
  // Obstacles count where they are near the sheet: a quarter of its size around it.
  Eigen::AlignedBox3d near = sheet;
  if (!sheet.isEmpty()) {
    near.min().array() -= 0.25 * size;
    near.max().array() += 0.25 * size;
  }
  for (std::size_t i = 0; i < run.obstacles.size() && i < frame.poses.size(); ++i) {
    const Eigen::AlignedBox3d ob = obstacle_bounds(run.obstacles[i], frame.poses[i]);
    if (ob.isEmpty()) continue;
    if (sheet.isEmpty() || (ob.diagonal().norm() <= 2.0 * size && ob.intersects(near)))
      box.extend(ob);
  }
  return box;
}

Eigen::AlignedBox3d run_bounds(const RunData& run) {
  std::vector<Eigen::AlignedBox3d> boxes(run.frames.size());
  tbb::parallel_for(std::size_t(0), run.frames.size(), [&](std::size_t i) {
    boxes[i] = frame_bounds(run, load_frame(run, run.frames[i]));
  });
  Eigen::AlignedBox3d box;
  for (const auto& b : boxes)
    if (!b.isEmpty()) box.extend(b);
  return box;
}

namespace {

/// The plane obstacle that serves as the ground, or -1: facing up within about 18°, below
/// the focus's centre, the highest of them.
int ground_plane(const RunData& run, const Vec3& up, const Vec3& centre) {
  int best = -1;
  double best_height = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < run.obstacles.size(); ++i) {
    const ObstacleShape& o = run.obstacles[i];
    if (o.type != "plane" || !(o.normal.norm() > 0)) continue;
    if (std::abs(o.normal.normalized().dot(up)) < 0.95) continue;
    const double h = o.reference.dot(up);
    if (h <= centre.dot(up) && h > best_height) {
      best = static_cast<int>(i);
      best_height = h;
    }
  }
  return best;
}

}  // namespace

Ground ground_for(const RunData& run, const Eigen::AlignedBox3d& focus, int* plane_obstacle) {
  Ground g;
  g.up = run.gravity.norm() > 0 ? Vec3(-run.gravity.normalized()) : Vec3(0, 0, 1);
  const Vec3 centre = focus.isEmpty() ? Vec3(Vec3::Zero()) : Vec3(focus.center());
  const double size = focus.isEmpty() ? 1.0 : std::max(focus.diagonal().norm(), 1e-3);
  g.half_size = 12.0 * size;
  g.fade_start = 1.2 * size;
  g.color = srgb8(206, 204, 198);
  g.horizon = srgb8(200, 205, 214);
  const int plane = ground_plane(run, g.up, centre);
  if (plane_obstacle) *plane_obstacle = plane;
  if (plane >= 0) {
    g.draw = false;  // the obstacle's own squares are the ground
    const Vec3 p = run.obstacles[static_cast<std::size_t>(plane)].reference;
    g.point = centre - (centre - p).dot(g.up) * g.up;
    return g;
  }
  double lowest = centre.dot(g.up);
  if (!focus.isEmpty())
    for (int k = 0; k < 8; ++k)
      lowest =
          std::min(lowest, focus.corner(static_cast<Eigen::AlignedBox3d::CornerType>(k)).dot(g.up));
  // A little below the lowest point, so a sheet that hangs its whole run casts a visible
  // shadow and one that lands on nothing still does not sink into the ground.
  g.point = centre - (centre.dot(g.up) - lowest + 0.03 * size) * g.up;
  return g;
}

WorldScene frame_scene(const RunData& run, const FrameData& frame, const Eigen::AlignedBox3d& focus,
                       bool ground, bool cuts) {
  WorldScene scene;
  int plane_ground = -1;  // the plane obstacle the ground lies on
  if (ground) scene.ground = ground_for(run, focus, &plane_ground);
  for (std::size_t l = 0; l < frame.layers.size(); ++l) {
    Surface s;
    s.x = frame.layers[l].x;
    s.faces = frame.layers[l].faces;
    s.front = run.layer_colors[l];
    // The underside in a cooler, darker tint, so folds and curls read at a glance.
    s.back = mix(run.layer_colors[l], srgb8(70, 95, 150), 0.55f);
    s.wireframe = true;
    s.smooth = true;
    s.casts_shadow = true;
    if (l < run.layer_textures.size() && run.layer_textures[l] &&
        frame.layers[l].uv.rows() == s.x.rows()) {
      s.texture = run.layer_textures[l];
      s.uv = frame.layers[l].uv;
      s.back = srgb8(70, 95, 150);
    }
    scene.surfaces.push_back(std::move(s));
  }
  for (std::size_t i = 0; i < run.obstacles.size() && i < frame.poses.size(); ++i) {
    Surface s = obstacle_surface(run.obstacles[i], frame.poses[i], focus);
    const bool is_plane = run.obstacles[i].type == "plane";
    s.casts_shadow = !is_plane;
    s.receives_shadow = static_cast<int>(i) == plane_ground;
    s.smooth = run.obstacles[i].type == "sphere" || run.obstacles[i].type == "mesh";
    if (s.faces.rows() > 0) scene.surfaces.push_back(std::move(s));
  }
  if (cuts && frame.has_material) {
    Segments strokes;
    strokes.color = srgb8(230, 40, 20);
    strokes.width_px = 2.5;
    for (std::size_t l = 0; l < frame.layers.size(); ++l) {
      auto segs = cut_segments(frame.layers[l], frame.material, static_cast<int>(l));
      strokes.segments.insert(strokes.segments.end(), segs.begin(), segs.end());
    }
    if (!strokes.segments.empty()) scene.lines.push_back(std::move(strokes));
  }
  return scene;
}

}  // namespace lamina::render
