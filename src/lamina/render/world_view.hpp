#pragma once
/// The 3D picture of one frame: surfaces (triangle meshes with a front and a back colour)
/// and line segments, drawn with a z-buffer, per-face shading from a key and a fill light
/// fixed to the camera, near-plane clipping and supersampling.
#include <memory>
#include <vector>

#include "lamina/core/types.hpp"
#include "lamina/io/image.hpp"
#include "lamina/render/camera.hpp"
#include "lamina/render/color.hpp"
#include "lamina/render/texture_image.hpp"

namespace lamina::render {

/// A triangle mesh to draw.
struct Surface {
  Points3 x;                       ///< |V|×3 world positions
  Triangles faces;                 ///< |F|×3
  Color front{0.8f, 0.8f, 0.8f};   ///< side the face normal (corner order) points to
  Color back{0.5f, 0.5f, 0.6f};    ///< the other side
  std::vector<Color> face_colors;  ///< optional |F| front colours (checkered floors)
  /// Optional: the colour comes from this texture at the per-vertex material point `uv`
  /// (|V|×2) instead of `front`; the back shows it mixed towards `back` by `back_tint`.
  std::shared_ptr<const TextureImage> texture;
  Points2 uv;
  float back_tint = 0.55f;
  bool wireframe = false;  ///< draw its edges over it (when the style allows)
};

/// Line segments of one colour and width (cut edges, outlines).
struct Segments {
  std::vector<std::pair<Vec3, Vec3>> segments;
  Color color{1.0f, 0.2f, 0.05f};
  double width_px = 2.0;  ///< at a 540-pixel-high image; scales with the height
};

struct WorldScene {
  std::vector<Surface> surfaces;
  std::vector<Segments> lines;
};

struct WorldStyle {
  int supersample = 3;  ///< samples per pixel along each axis
  bool wireframe = false;
  Color background{0.0f, 0.0f, 0.0f};  ///< top of the vertical gradient (set in the .cpp)
  Color background_bottom{0.0f, 0.0f, 0.0f};
  WorldStyle();
};

/// Renders the scene as seen by `camera` into a width×height image.
Image draw_world(const WorldScene& scene, const Camera& camera, int width, int height,
                 const WorldStyle& style);

/// The light a face with unit normal `n` (turned towards the viewer) receives: camera-fixed
/// key and fill lights plus ambient, as a factor on its colour.
float face_light(const Vec3& n, const View& view);

/// Lambert shading of a face with unit normal `n` (already turned towards the viewer)
/// under the camera-fixed key and fill lights plus ambient.
Color shade_face(const Color& base, const Vec3& n, const View& view);

}  // namespace lamina::render
