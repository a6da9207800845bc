#pragma once
/// The resolved scene: every field of the scene file (DESIGN §6.2) with its default filled
/// in and validated. Units are SI; angles given in degrees in the file stay in degrees here.
#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "lamina/core/types.hpp"

namespace lamina {

/// A scalar field over material space: a greyscale PNG stretched over `size` metres, or
/// seeded value noise. Sampling gives 1 on average (image grey 0.5 ⇒ ×1).
struct Texture {
  enum class Kind { None, Image, Noise };
  Kind kind = Kind::None;
  std::string image;          ///< absolute path once resolved
  Vec2 size{1.0, 1.0};        ///< metres covered by the image
  double noise_scale = 0.05;  ///< metres per noise cell
  double noise_amplitude = 0.0;
};

/// Paper Eq. 4: stress is scaled along a fibre direction before the fracture test.
struct Anisotropy {
  double fibre_angle_deg = 0.0;  ///< fibre direction in material space, from +u towards +v
  Vec2 scales{1.0, 1.0};         ///< S: stress scale along and across the fibre
  Texture angle_texture;         ///< optional per-point variation of the angle (× 180°)
};

struct Material {
  std::string name;
  double density = 800.0;          ///< kg/m³
  double youngs_modulus = 1.75e6;  ///< Pa (Table 1: graphics values)
  double poisson_ratio = 0.18;
  double thickness = 0.25e-3;    ///< m
  double rayleigh_alpha = 0.45;  ///< 1/s, mass-proportional damping
  double rayleigh_beta = 0.002;  ///< s, stiffness-proportional damping (see docs/dynamics.md)
  double air_drag = 0.999;       ///< γ: velocities are multiplied by it every substep
  std::optional<double> bending_stiffness;  ///< k_b in N·m; empty = "auto" from E, ν, d
  /// Strength of the fracture test: a line traction in N/m under fracture.criterion
  /// "energy" (the default, where no crack tip governs) and "traction" (docs/fracture.md), a
  /// force in N under "force".
  double toughness = 15.0;
  Texture toughness_texture;
  /// G_c, J/m²: the energy a crack takes per unit area of new crack face (thickness × length).
  /// Under fracture.criterion "energy" a crack tip grows only when the energy it would
  /// release pays it (docs/fracture.md). Empty ("auto"): the G_c that gives the material
  /// paper's characteristic length, see fracture_energy_of.
  std::optional<double> fracture_energy;
  Texture fracture_energy_texture;
  Anisotropy anisotropy;
};

/// Paper's characteristic length E·G_c/σ_c², m: with E 3–9 GPa, tensile strength 23–51 MPa
/// and a fracture energy of about 10 kJ/m², about 4 cm (docs/fracture.md).
constexpr double kPaperCharacteristicLength = 0.04;

/// The material's G_c at toughness `toughness` (N/m, the material's own or a texture's
/// sample of it): its fracture_energy, or for "auto" σ_c²·ℓ/E with σ_c = toughness / d and
/// ℓ = kPaperCharacteristicLength, J/m².
inline double fracture_energy_of(const Material& m, double toughness) {
  if (m.fracture_energy) return *m.fracture_energy;
  const double strength = toughness / m.thickness;
  return strength * strength * kPaperCharacteristicLength / m.youngs_modulus;
}

/// A colour image over material space for pictures only (render, OBJ/MTL, Blender): material
/// point (u, v) shows the image at (u / size.x, v / size.y), repeated, the image's bottom-left
/// corner at material (0, 0). No image = the layer's plain colour.
struct LayerTexture {
  std::string image;    ///< absolute path once resolved; empty = none
  Vec2 size{1.0, 1.0};  ///< metres covered by one copy of the image
};

struct Layer {
  std::string material;
  Vec3 color{0.85, 0.85, 0.8};  ///< linear RGB in [0, 1]
  LayerTexture texture;
};

struct Placement {
  Vec3 origin{0.0, 0.0, 0.0};
  Vec3 rotation_deg{0.0, 0.0, 0.0};  ///< applied about x, then y, then z
};

struct Sheet {
  std::vector<Vec2> outline;                 ///< CCW simple polygon (size [w,h] ⇒ [0,w]×[0,h])
  std::vector<std::vector<Vec2>> holes;      ///< simple polygons inside the outline
  std::vector<std::array<Vec2, 2>> notches;  ///< pre-cut segments, cut in every layer
  Placement placement;
  std::vector<Layer> layers;      ///< layer 0 on top
  double layer_gap = 0.15e-3;     ///< Δ, m
  double spring_stiffness = 2e4;  ///< k, N/m
  double spring_break = 1.2;      ///< stretch ratio that breaks a spring
  Vec2 spring_limit{0.8, 1.2};    ///< stretch ratios springs are limited to
};

struct Region {
  enum class Kind { Box, Circle };
  Kind kind = Kind::Box;
  std::array<Vec2, 2> box{Vec2(0, 0), Vec2(0, 0)};  ///< [min, max] corners
  Vec2 center{0.0, 0.0};
  double radius = 0.0;
  bool contains(const Vec2& p) const {
    if (kind == Kind::Box)
      return p.x() >= box[0].x() && p.x() <= box[1].x() && p.y() >= box[0].y() &&
             p.y() <= box[1].y();
    return (p - center).squaredNorm() <= radius * radius;
  }
};

struct MeshOptions {
  double max_edge = 0.04;  ///< m, the coarsest edge (and the uniform size of the first mesh)
  double min_edge = 0.01;  ///< m, h_min near cracks; the uniform size when not adaptive
  bool adaptive = true;
  /// RE_MESH every frame (docs/remeshing.md); off by default while refined crack tips
  /// crack at lower loads than coarse ones.
  bool remesh = false;
  /// With remesh: also remove Steiner vertices where the field allows larger triangles again.
  bool coarsen = true;
  /// Nodes whose fracture ratio is at least this seed refinement. Under "energy" a plate is
  /// often stretched to over half its strength everywhere before its notch grows (a 4 cm
  /// notch grows at 0.56 of it), so 0.5 refined whole sheets (docs/remeshing.md).
  double refine_fraction = 0.8;
  double gradation = 0.5;  ///< dh/ds: how fast the size grows away from a crack tip
  double min_angle_deg = 20.7;
  /// Where the first mesh is already at min_edge, graded to max_edge around it as at notch
  /// ends: the places a scene expects cracks to start. A uniform mesh (adaptive false) is at
  /// min_edge everywhere, so they change nothing there.
  std::vector<Region> refine;
};

struct FractureOptions {
  /// What the separation tensor's eigenvalue is compared with (docs/fracture.md).
  enum class Criterion { Traction, Force, Energy };
  bool enabled = true;
  Criterion criterion = Criterion::Energy;
  bool relaxation = true;
  double relaxation_radius = 0.0;      ///< m; 0 relaxes the nodes of the cut only (the paper)
  double min_vertex_distance = 0.001;  ///< m
  /// Crack ends also snap to vertices closer than this fraction of the crack's reach into
  /// its wedge (about the local edge length).
  double snap_fraction = 0.0;
  double min_crack_angle_deg = 11.25;
  int max_cuts_per_frame = 200;
  /// When the cut loop runs: after every substep (the frame rate is then only an output rate)
  /// or once after a frame's substeps (the paper's Algorithm 1).
  enum class CutEvery { Substep, Frame };
  CutEvery cut_every = CutEvery::Substep;
  /// How fast a crack tip may run, m/s: within one run of the cut loop a crack grows at most
  /// this speed times the time the run stands for. 0: the layer's Rayleigh wave speed.
  double max_crack_speed = 0.0;
};

/// Solver settings (an addition to DESIGN §6.2): how the dynamics are integrated.
struct SolverOptions {
  enum class Bending { Implicit, Explicit };
  Bending bending = Bending::Implicit;
  double pcg_tolerance = 1e-6;  ///< relative residual of the velocity solve
  int pcg_max_iterations = 2000;
  Vec2 strain_limit{0.9, 1.1};       ///< in-plane singular values are clamped to this range
  double bend_limit_deg = 150.0;     ///< hinges may not fold past this dihedral angle
  int strain_limit_iterations = 16;  ///< sweeps at most; they stop when nothing moves
  /// Add the membrane's stress stiffness to the velocity solve (docs/dynamics.md). Without it
  /// a stretched sheet is integrated unstably once Δt passes h/c, and torn sheets, whose
  /// crack tips hold small stretched triangles, gain energy from every solve and shatter.
  bool stress_stiffness = true;
  /// What the multigrid preconditioner's coarse levels represent (docs/performance.md):
  /// translations only, rotations as well (with smoothed prolongation), or Auto: translations
  /// while every layer is whole, rotations once a layer is in pieces. Auto pays off on sheets
  /// that come apart into large loose pieces; a sheet that sheds small pieces while still
  /// under tension solves faster with translations.
  enum class CoarseSpace { Auto, Translations, Rotations };
  CoarseSpace coarse_space = CoarseSpace::Translations;
  /// Let the multigrid's coarse levels serve up to 5 substeps, refreshing only the finest
  /// level in between (docs/performance.md). They are built afresh every 5 substeps of the
  /// run, on every frame's first substep, after every change of the mesh, when the held nodes
  /// change and when the solve needs markedly more iterations than when they were built, so
  /// resume stays exact and the frame rate stays an output rate wherever the substeps per
  /// frame are a multiple of 5. Off by default: 5-20 % faster on whole sheets, but a tear
  /// under a body went more ragged with it (docs/performance.md).
  bool reuse_coarse_levels = false;
};

/// Self-contact of the sheet (an addition to DESIGN §6.2; docs/dynamics.md, *Self-contact*):
/// within a layer, and between layers where no spring holds them any more.
struct ContactOptions {
  /// On by default; what it does not stop yet is measured in docs/dynamics.md, *Self-contact*.
  bool self = true;
  /// The distance contact keeps around each layer's surface, m; empty ("auto"): half the
  /// layer's thickness, so a sheet folded onto itself rests one thickness apart.
  std::optional<double> thickness;
  double friction = 0.3;  ///< Coulomb coefficient between the sheet's surfaces
  int ccd_passes = 8;     ///< collision passes per substep before the impact-zone failsafe
};

struct TimeOptions {
  double fps = 30.0;
  int substeps = 10;
  int frames = 100;
  double dt() const { return 1.0 / (fps * substeps); }
};

/// A rigid keyframe: at time t the body is rotated by rotate_deg (x, then y, then z) about
/// pivot and then translated by translate, relative to its pose at t = 0.
struct Keyframe {
  double t = 0.0;
  Vec3 translate{0.0, 0.0, 0.0};
  Vec3 rotate_deg{0.0, 0.0, 0.0};
  std::optional<Vec3> pivot;  ///< world; empty ⇒ the region's / body's centroid at t = 0
};

struct Handle {
  Region region;
  std::vector<int> layers;  ///< empty ⇒ all layers
  std::vector<Keyframe> keyframes;
};

struct Obstacle {
  enum class Type { Sphere, Plane, Box, Mesh };
  Type type = Type::Sphere;
  Vec3 center{0.0, 0.0, 0.0};  ///< sphere, box
  double radius = 0.1;         ///< sphere
  Vec3 point{0.0, 0.0, 0.0};   ///< plane
  Vec3 normal{0.0, 0.0, 1.0};  ///< plane (unit once resolved)
  Vec3 size{0.1, 0.1, 0.1};    ///< box: full extents
  std::string path;            ///< mesh: absolute OBJ path once resolved
  bool dynamic = false;
  double mass = 1.0;                ///< kg, dynamic only
  Vec3 velocity{0.0, 0.0, 0.0};     ///< m/s, initial, dynamic only
  double friction = 0.3;            ///< Coulomb coefficient
  std::vector<Keyframe> keyframes;  ///< kinematic motion (not with dynamic)
};

struct Camera {
  bool set = false;  ///< false ⇒ the renderer frames the run itself
  Vec3 eye{0.0, -2.0, 1.0};
  Vec3 target{0.0, 0.0, 0.0};
  Vec3 up{0.0, 0.0, 1.0};
  double fov_deg = 40.0;
};

struct OutputOptions {
  int every = 1;
  std::vector<std::string> formats{"ply"};
  int checkpoint_every = 10;
};

struct Scene {
  int version = 1;
  std::string name = "scene";
  std::uint64_t seed = 0;
  std::string directory;  ///< folder of the scene file; relative paths resolve against it
  TimeOptions time;
  Vec3 gravity{0.0, 0.0, -9.81};
  std::map<std::string, Material> materials;
  Sheet sheet;
  MeshOptions mesh;
  FractureOptions fracture;
  SolverOptions solver;
  ContactOptions contact;
  std::vector<Handle> handles;
  std::vector<Obstacle> obstacles;
  Camera camera;
  OutputOptions output;

  const Material& layer_material(int layer) const {
    return materials.at(sheet.layers.at(static_cast<std::size_t>(layer)).material);
  }
};

}  // namespace lamina
