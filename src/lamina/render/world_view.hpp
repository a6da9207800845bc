#pragma once
/// The 3D picture of one frame: surfaces (triangle meshes with a front and a back colour)
/// and line segments, drawn with a z-buffer, shading from a key and a fill light fixed to
/// the camera (per face, or per pixel from per-node normals), an optional ground that takes
/// the sheet's soft shadow, near-plane clipping and supersampling.
#include <memory>
#include <optional>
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
  /// Shade with per-node normals (vertex_normals) instead of per face. A crack stays sharp
  /// because its two lips are different nodes; a corner whose face bends away from the
  /// node normal by more than kCreaseDeg keeps the face normal, so a crease stays crisp.
  bool smooth = false;
  bool casts_shadow = false;     ///< its faces darken the ground
  bool receives_shadow = false;  ///< darkened where the ground's shadow falls on it
};

/// Corners whose face normal is further than this from the node normal shade flat.
constexpr double kCreaseDeg = 35.0;

/// A horizontal ground under everything: the plane through `point` with normal `up`, drawn
/// (when `draw`) as a square of half-size `half_size` that fades into `horizon` between
/// `fade_start` and `half_size` from `point`, and receiving the soft shadow of the surfaces
/// that cast one. The shadow light comes from above, tilted `tilt` (radians) away from the
/// camera's upper left so the shadow shows beside the sheet; `softness` is its angular
/// radius (radians), so a penumbra is about 2·tan(softness)·height wide.
struct Ground {
  Vec3 point{0, 0, 0};
  Vec3 up{0, 0, 1};
  bool draw = true;
  double half_size = 10.0;
  double fade_start = 3.0;
  Color color{0.62f, 0.62f, 0.6f};
  Color horizon{0.62f, 0.64f, 0.68f};
  double tilt = 0.35;
  double softness = 0.06;
  float strength = 0.6f;  ///< darkening under a fully covered point
};

/// The ground's shadow as a coverage map in the plane: 0 lit, 1 fully shaded.
struct ShadowMap {
  Vec3 origin{0, 0, 0};  ///< a point of the plane at map coordinates (0, 0)
  Vec3 u{1, 0, 0}, v{0, 1, 0}, up{0, 0, 1};
  Vec3 light{0, 0, 1};  ///< unit direction towards the light
  double cell = 1.0;    ///< m per texel
  int nu = 0, nv = 0;
  std::vector<float> coverage;  ///< nu×nv, row by row along v
  /// Coverage of the point `p`, projected along the light onto the plane (bilinear).
  float at(const Vec3& p) const;
};

/// Per-node unit normals of a mesh, each the angle-weighted mean of its faces' normals
/// (zero for a node on no face of non-zero area).
Points3 vertex_normals(const Points3& x, const Triangles& faces);

/// The shadow the surfaces with casts_shadow throw on `ground`, seen by `view`: each face
/// projected along the light into a map of about `texels` texels along its longer side,
/// then blurred by the penumbra of the faces' mean height above the ground.
ShadowMap ground_shadow(const std::vector<Surface>& surfaces, const Ground& ground,
                        const View& view, int texels = 384);

/// Line segments of one colour and width (cut edges, outlines).
struct Segments {
  std::vector<std::pair<Vec3, Vec3>> segments;
  Color color{1.0f, 0.2f, 0.05f};
  double width_px = 2.0;  ///< at a 540-pixel-high image; scales with the height
};

struct WorldScene {
  std::vector<Surface> surfaces;
  std::vector<Segments> lines;
  std::optional<Ground> ground;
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

/// The key and fill lights, fixed to the camera of `view` (unit directions towards them).
struct CameraLights {
  explicit CameraLights(const View& view);
  Vec3 key, fill;
  /// The light a surface with unit normal `n` (turned towards the viewer) receives from
  /// them plus ambient, as a factor on its colour.
  float at(const Vec3& n) const;
};

/// Lambert shading of a face with unit normal `n` (already turned towards the viewer).
Color shade_face(const Color& base, const Vec3& n, const CameraLights& lights);

}  // namespace lamina::render
