#include "lamina/scene/scene_fields.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <set>

namespace lamina::scene_detail {
namespace {

template <class S>
using SpecPtr = std::shared_ptr<const ObjectSpec<S>>;

// The object itself, for a nested JSON object that fills the same struct (texture noise,
// region circle).
constexpr auto self = [](auto& s) -> auto& { return s; };

// ---- codecs of the scene's own value types -------------------------------------------------

// [r, g, b] in 0..1 or "#rrggbb".
Codec<Vec3> color() {
  Codec<Vec3> rgb = vec3(between(0, 1));
  Codec<Vec3> c;
  c.read = [rgb](Vec3& out, const json& v, const std::string& p, const Context& ctx) {
    if (!v.is_string()) return rgb.read(out, v, p, ctx);
    const std::string s = v.get<std::string>();
    unsigned r = 0, g = 0, b = 0;
    int used = 0;
    const bool hex =
        s.size() == 7 && s[0] == '#' &&
        std::all_of(s.begin() + 1, s.end(), [](unsigned char ch) { return std::isxdigit(ch); }) &&
        std::sscanf(s.c_str(), "#%2x%2x%2x%n", &r, &g, &b, &used) == 3 && used == 7;
    if (!hex)
      ctx.fail(p, "got " + describe_value(v) + ", expected [r, g, b] in 0..1 or \"#rrggbb\"");
    out = Vec3(r, g, b) / 255.0;
  };
  c.write = rgb.write;
  c.schema = {{"type", "[number, number, number] | \"#rrggbb\""}, {"range", "each in [0, 1]"}};
  return c;
}

// A number in `n`'s range, or "auto" (the empty optional): k_b and G_c.
Codec<std::optional<double>> number_or_auto(Codec<double> n) {
  Codec<std::optional<double>> c;
  const std::string range = n.schema.value("range", "");
  c.read = [n, range](std::optional<double>& out, const json& v, const std::string& p,
                      const Context& ctx) {
    if (v == "auto") {
      out.reset();
      return;
    }
    if (!v.is_number())
      ctx.fail(p, "got " + describe_value(v) + ", expected a number " + range + " or \"auto\"");
    double d = 0;
    n.read(d, v, p, ctx);
    out = d;
  };
  c.write = [](const std::optional<double>& k) { return k ? json(*k) : json("auto"); };
  c.schema = {{"type", "number | \"auto\""}, {"range", range}};
  return c;
}

// A world point that may be left out (a keyframe pivot).
Codec<std::optional<Vec3>> optional_vec3() {
  Codec<Vec3> v3 = vec3();
  Codec<std::optional<Vec3>> c;
  c.read = [v3](std::optional<Vec3>& out, const json& v, const std::string& p, const Context& ctx) {
    Vec3 x = Vec3::Zero();
    v3.read(x, v, p, ctx);
    out = x;
  };
  c.write = [v3](const std::optional<Vec3>& x) { return x ? v3.write(*x) : json(); };
  c.schema = v3.schema;
  return c;
}

// "all" (empty list) or a non-empty list of distinct layer indices.
Codec<std::vector<int>> layer_selection() {
  Codec<std::vector<int>> indices = list(integer(at_least(0)), 1);
  Codec<std::vector<int>> c;
  c.read = [indices](std::vector<int>& out, const json& v, const std::string& p,
                     const Context& ctx) {
    if (v == "all") {
      out.clear();
      return;
    }
    if (!v.is_array())
      ctx.fail(p, "got " + describe_value(v) + ", expected \"all\" or a list of layer indices");
    indices.read(out, v, p, ctx);
    std::set<int> seen;
    for (std::size_t i = 0; i < out.size(); ++i)
      if (!seen.insert(out[i]).second)
        ctx.fail(child_pointer(p, i),
                 "got layer " + std::to_string(out[i]) + " twice, expected each layer once");
  };
  c.write = [indices](const std::vector<int>& l) {
    return l.empty() ? json("all") : indices.write(l);
  };
  c.schema = {{"type", "\"all\" | [integer, ...]"}, {"range", "indices of sheet.layers"}};
  return c;
}

// A closed ring of at least three points.
Codec<std::vector<Vec2>> polygon() {
  Codec<std::vector<Vec2>> c = list(vec2(), 3);
  c.schema["type"] = "[[x, y], ...]";
  return c;
}

// Two points: a notch or a box's corners.
Codec<std::array<Vec2, 2>> point_pair() {
  Codec<Vec2> v2 = vec2();
  Codec<std::array<Vec2, 2>> c;
  c.read = [v2](std::array<Vec2, 2>& out, const json& v, const std::string& p, const Context& ctx) {
    if (!v.is_array() || v.size() != 2)
      ctx.fail(p, "got " + describe_value(v) + ", expected two points [[x0, y0], [x1, y1]]");
    for (std::size_t i = 0; i < 2; ++i) v2.read(out[i], v[i], child_pointer(p, i), ctx);
  };
  c.write = [v2](const std::array<Vec2, 2>& a) {
    return json::array({v2.write(a[0]), v2.write(a[1])});
  };
  c.schema = {{"type", "[[x0, y0], [x1, y1]]"}};
  return c;
}

// [lo, hi] stretch ratios around 1: 0 < lo ≤ 1 ≤ hi.
Codec<Vec2> ratio_limits() {
  return checked<Vec2>(
      vec2(above(0)), "lo ≤ 1 ≤ hi",
      [](Vec2& r, const json& v, const std::string& p, const Context& ctx) {
        if (!(r[0] <= 1.0 && 1.0 <= r[1]))
          ctx.fail(p, "got " + describe_value(v) + ", expected [lo, hi] with lo ≤ 1 ≤ hi");
      });
}

}  // namespace

std::optional<std::string> scene_name_problem(const std::string& s) {
  if (s.empty()) return "it is empty";
  if (s[0] == '.') return "it starts with a dot";
  for (char ch : s)
    if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '-' && ch != '_' && ch != '.')
      return "only letters, digits, '-', '_' and '.' may appear: it names the output folder";
  return std::nullopt;
}

namespace {

// ---- the table ------------------------------------------------------------------------------

Codec<Texture> texture() {
  auto noise = std::make_shared<ObjectSpec<Texture>>();
  noise->name = "noise";
  noise->doc = "Seeded value noise.";
  noise->fields = {
      field("scale", &Texture::noise_scale, number(above(0)), "m", "size of one noise cell"),
      field("amplitude", &Texture::noise_amplitude, number(between(0, 1, false, true)), "",
            "the field varies in 1 ± amplitude"),
  };

  auto spec = std::make_shared<ObjectSpec<Texture>>();
  spec->name = "texture";
  spec->doc = "A scalar field over material space that averages 1 (grey 0.5 = ×1).";
  spec->fields = {
      field("image", &Texture::image, file_path("a greyscale PNG"), "",
            "greyscale PNG, relative to the scene file")
          .when([](const Texture& t) { return t.kind == Texture::Kind::Image; }, ""),
      field("size", &Texture::size, vec2(above(0)), "m", "material-space extent the image covers")
          .when([](const Texture& t) { return t.kind == Texture::Kind::Image; }, "with \"image\""),
      field_at<Texture, Texture>("noise", self, object<Texture>(noise), "",
                                 "procedural noise instead of an image")
          .when([](const Texture& t) { return t.kind == Texture::Kind::Noise; }, ""),
  };
  spec->one_of = {{"image", "noise"}};
  spec->finish = [](Texture& t, const json& v) {
    t.kind = v.contains("image") ? Texture::Kind::Image : Texture::Kind::Noise;
  };
  spec->omit = [](const Texture& t) { return t.kind == Texture::Kind::None; };
  return object<Texture>(spec);
}

SpecPtr<Anisotropy> anisotropy_spec() {
  auto spec = std::make_shared<ObjectSpec<Anisotropy>>();
  spec->name = "anisotropy";
  spec->doc = "Paper Eq. 4: stress is scaled along a fibre direction before the fracture test.";
  spec->fields = {
      field("fibre_angle_deg", &Anisotropy::fibre_angle_deg, number(), "deg",
            "fibre direction in material space, from +u towards +v"),
      field("scales", &Anisotropy::scales, vec2(above(0)), "",
            "S: stress scale along and across the fibre"),
      field("angle_texture", &Anisotropy::angle_texture, texture(), "",
            "per-point variation of the fibre angle (× 180°)")
          .default_note("none"),
  };
  return spec;
}

SpecPtr<Material> material_spec() {
  auto spec = std::make_shared<ObjectSpec<Material>>();
  spec->name = "material";
  spec->doc = "A material; every key may be left out (defaults: the paper's Table 1).";
  spec->fields = {
      field("density", &Material::density, number(above(0)), "kg/m³", "ρ, mass per volume"),
      field("youngs_modulus", &Material::youngs_modulus, number(above(0)), "Pa",
            "E, in-plane stiffness"),
      field("poisson_ratio", &Material::poisson_ratio, number(between(0, 0.5, false, true)), "",
            "ν, lateral contraction"),
      field("thickness", &Material::thickness, number(above(0)), "m", "d, plate thickness"),
      field("rayleigh_alpha", &Material::rayleigh_alpha, number(at_least(0)), "1/s",
            "α, mass-proportional damping"),
      field("rayleigh_beta", &Material::rayleigh_beta, number(at_least(0)), "s",
            "β, stiffness-proportional damping (Table 1 gives 0.05–0.1; see docs/dynamics.md)"),
      field("air_drag", &Material::air_drag, number(between(0, 1, true, false)), "",
            "γ, velocities are multiplied by it every substep"),
      field("bending_stiffness", &Material::bending_stiffness, number_or_auto(number(at_least(0))),
            "N·m",
            "k_b; \"auto\" calibrates it to the plate rigidity: D/3.2 with D = E d³ / 12(1 − ν²)"),
      field("toughness", &Material::toughness, number(above(0)), "N/m",
            "strength as a line traction (strength × thickness): what a node's traction, and "
            "under \"energy\" the averaged stress × thickness, must reach; a force in N under "
            "\"force\" (docs/fracture.md)"),
      field("toughness_texture", &Material::toughness_texture, texture(), "",
            "scales the toughness per point")
          .default_note("none"),
      field("fracture_energy", &Material::fracture_energy, number_or_auto(number(above(0))), "J/m²",
            "G_c, the energy per unit area of new crack face; under fracture.criterion "
            "\"energy\" a crack tip grows when the energy it releases pays it; "
            "\"auto\" gives the material paper's characteristic length E·G_c/σ_c² = 4 cm, "
            "σ_c = toughness / thickness (docs/fracture.md)"),
      field("fracture_energy_texture", &Material::fracture_energy_texture, texture(), "",
            "scales the fracture energy per point")
          .default_note("none"),
      field("anisotropy", &Material::anisotropy, object<Anisotropy>(anisotropy_spec()), "",
            "fibre direction and stress scales (Eq. 4)"),
  };
  return spec;
}

SpecPtr<Placement> placement_spec() {
  auto spec = std::make_shared<ObjectSpec<Placement>>();
  spec->name = "placement";
  spec->doc = "Material space → world at t = 0.";
  spec->fields = {
      field("origin", &Placement::origin, vec3(), "m", "world position of material (0, 0)"),
      field("rotation_deg", &Placement::rotation_deg, vec3(), "deg",
            "rotation about x, then y, then z"),
  };
  return spec;
}

Codec<LayerTexture> layer_texture() {
  auto spec = std::make_shared<ObjectSpec<LayerTexture>>();
  spec->name = "layer_texture";
  spec->doc = "A colour PNG over material space, shown by renders, OBJ/MTL and Blender.";
  spec->fields = {
      field("image", &LayerTexture::image, file_path("a PNG"), "",
            "colour PNG, relative to the scene file; its bottom-left corner at material (0, 0)")
          .required(),
      field("size", &LayerTexture::size, vec2(above(0)), "m",
            "material-space extent of one copy of the image (it repeats)"),
  };
  spec->omit = [](const LayerTexture& t) { return t.image.empty(); };
  return object<LayerTexture>(spec);
}

SpecPtr<Layer> layer_spec() {
  auto spec = std::make_shared<ObjectSpec<Layer>>();
  spec->name = "layer";
  spec->doc = "One layer of the sheet; layer 0 is on top.";
  spec->fields = {
      field("material", &Layer::material, text("a material name"), "", "a key of materials")
          .required(),
      field("color", &Layer::color, color(), "", "linear RGB for previews"),
      field("texture", &Layer::texture, layer_texture(), "",
            "colour image for previews, in place of the colour")
          .default_note("none"),
  };
  return spec;
}

SpecPtr<Sheet> sheet_spec() {
  auto spec = std::make_shared<ObjectSpec<Sheet>>();
  spec->name = "sheet";
  spec->doc = "The plate in material space (metres): its shape, pre-cuts, layers and springs.";
  Field<Sheet> size;
  {
    Codec<Vec2> wh = vec2(above(0));
    size.key = "size";
    size.schema = {{"key", "size"},
                   {"type", "[number, number]"},
                   {"range", "each > 0"},
                   {"unit", "m"},
                   {"doc", "[w, h]: the outline [[0,0],[w,0],[w,h],[0,h]]"}};
    size.read = [wh](Sheet& s, const json& v, const std::string& p, const Context& ctx) {
      Vec2 d(1, 1);
      wh.read(d, v, p, ctx);
      s.outline = {Vec2(0, 0), Vec2(d.x(), 0), Vec2(d.x(), d.y()), Vec2(0, d.y())};
    };
    // The outline is the canonical form, so a written scene never uses size.
    size.write = [](const Sheet&) { return json(); };
  }
  spec->fields = {
      field("outline", &Sheet::outline, polygon(), "m", "simple polygon; stored counter-clockwise"),
      std::move(size),
      field("holes", &Sheet::holes, list(polygon()), "m",
            "simple polygons inside the outline, apart from each other"),
      field("notches", &Sheet::notches, list(point_pair()), "m",
            "pre-cut segments, cut in every layer; ends inside or on the sheet"),
      field("placement", &Sheet::placement, object<Placement>(placement_spec()), "",
            "where the sheet starts in the world"),
      field("layers", &Sheet::layers, list(object<Layer>(layer_spec()), 1), "",
            "layer 0 on top, at most 32")
          .default_note("one layer of the only material, when exactly one is defined"),
      field("layer_gap", &Sheet::layer_gap, number(above(0)), "m",
            "Δ, the gap the springs hold between layers, along the normal"),
      field("spring_stiffness", &Sheet::spring_stiffness, number(above(0)), "N/m",
            "k, inter-layer adhesive springs (against separation and shear alike)"),
      field("spring_break", &Sheet::spring_break, number(above(1)), "",
            "stretch ratio that breaks a spring for good"),
      field("spring_limit", &Sheet::spring_limit, ratio_limits(), "",
            "stretch ratios springs are limited to"),
  };
  spec->one_of = {{"outline", "size"}};
  return spec;
}

SpecPtr<Region> region_spec();

SpecPtr<MeshOptions> mesh_spec() {
  auto spec = std::make_shared<ObjectSpec<MeshOptions>>();
  spec->name = "mesh";
  spec->doc = "Material-space triangulation and adaptive refinement (§5.4).";
  spec->fields = {
      field("max_edge", &MeshOptions::max_edge, number(above(0)), "m",
            "coarsest edge; the size of the first mesh when adaptive"),
      field("min_edge", &MeshOptions::min_edge, number(above(0)), "m",
            "h_min near cracks; the uniform size when not adaptive; ≤ max_edge"),
      field("adaptive", &MeshOptions::adaptive, boolean(), "",
            "refine near cracks (false: uniform at min_edge, the dense baseline)"),
      field("remesh", &MeshOptions::remesh, boolean(), "",
            "refine at the start of every frame where cracks may start or grow (adaptive "
            "only; docs/remeshing.md)"),
      field("coarsen", &MeshOptions::coarsen, boolean(), "",
            "with remesh: remove refinement where the field allows larger triangles again "
            "(false: the mesh only grows, as in the paper)"),
      field("refine_fraction", &MeshOptions::refine_fraction, number(between(0, 1, true, false)),
            "",
            "refine where a node's fracture ratio (its separation eigenvalue over its "
            "threshold, at a crack tip under \"energy\" √(G/G_c)) reaches this fraction"),
      field("gradation", &MeshOptions::gradation, number(above(0)), "",
            "dh/ds, how fast the size grows away from a crack tip"),
      field("min_angle_deg", &MeshOptions::min_angle_deg, number(between(0, 30, true, false)),
            "deg", "smallest triangle angle Delaunay refinement guarantees"),
      field("refine", &MeshOptions::refine, list(object<Region>(region_spec())), "",
            "material regions ({box} or {circle}) where the first mesh is at min_edge, graded "
            "to max_edge around them: where cracks are expected to start (a uniform mesh is at "
            "min_edge everywhere already)"),
  };
  return spec;
}

SpecPtr<FractureOptions> fracture_spec() {
  using C = FractureOptions::Criterion;
  auto spec = std::make_shared<ObjectSpec<FractureOptions>>();
  spec->name = "fracture";
  spec->doc = "Crack initiation and growth (§5.5).";
  spec->fields = {
      field("enabled", &FractureOptions::enabled, boolean(), "", "whether the sheet may tear"),
      field("criterion", &FractureOptions::criterion,
            choice<C>({{"traction", C::Traction}, {"force", C::Force}, {"energy", C::Energy}}), "",
            "\"traction\": eigenvalue per unit crack length against toughness in N/m, the "
            "same on any mesh; \"force\": eigenvalue against toughness in N (the paper); "
            "\"energy\": a crack tip grows when the energy it releases pays fracture_energy "
            "(a domain integral around the tip), and elsewhere a node cracks when its traction "
            "and the stress averaged over half the characteristic length both reach the "
            "toughness"),
      field("relaxation", &FractureOptions::relaxation, boolean(), "",
            "relax stress after every cut (paper Eq. 3); false shatters"),
      field("relaxation_radius", &FractureOptions::relaxation_radius, number(at_least(0)), "m",
            "relaxation also frees the nodes within this material distance of the cut (0: the "
            "cut's nodes only, as in the paper)"),
      field("min_vertex_distance", &FractureOptions::min_vertex_distance, number(above(0)), "m",
            "crack ends snap to vertices closer than this"),
      field("snap_fraction", &FractureOptions::snap_fraction, number(between(0, 0.5, false, true)),
            "",
            "crack ends also snap to vertices closer than this fraction of the crack's reach "
            "into its wedge (about the local edge length), so cracks that run close together, "
            "as two layers' cracks do, share vertices instead of leaving slivers between them "
            "(0: min_vertex_distance alone)"),
      field("min_crack_angle_deg", &FractureOptions::min_crack_angle_deg,
            number(between(0, 90, true, false)), "deg",
            "a branch closer than this to an existing cut is refused"),
      field("max_cuts_per_frame", &FractureOptions::max_cuts_per_frame, integer(at_least(1)), "",
            "cap on cuts inserted per frame"),
      field("cut_every", &FractureOptions::cut_every,
            choice<FractureOptions::CutEvery>({{"frame", FractureOptions::CutEvery::Frame},
                                               {"substep", FractureOptions::CutEvery::Substep}}),
            "",
            "when the cut loop runs: \"frame\", once after each frame's substeps (the paper); "
            "\"substep\", after every substep, so the frame rate is only an output rate"),
      field("max_crack_speed", &FractureOptions::max_crack_speed, number(at_least(0)), "m/s",
            "a crack tip runs at most this fast: one run of the cut loop grows a crack by at "
            "most this speed times a substep (or a frame), and a longer single step waits at "
            "its vertex for the time it takes; 0: the layer's Rayleigh wave speed, the limit "
            "of a running crack"),
  };
  return spec;
}

SpecPtr<SolverOptions> solver_spec() {
  using B = SolverOptions::Bending;
  using C = SolverOptions::CoarseSpace;
  auto spec = std::make_shared<ObjectSpec<SolverOptions>>();
  spec->name = "solver";
  spec->doc = "How the dynamics are integrated (lamina's addition to the paper).";
  spec->fields = {
      field("bending", &SolverOptions::bending,
            choice<B>({{"implicit", B::Implicit}, {"explicit", B::Explicit}}), "",
            "bending in the implicit solve, or the paper's explicit step"),
      field("pcg_tolerance", &SolverOptions::pcg_tolerance, number(between(0, 1, true, true)), "",
            "relative residual of the velocity solve"),
      field("pcg_max_iterations", &SolverOptions::pcg_max_iterations, integer(at_least(1)), "",
            "iteration cap of the velocity solve"),
      field("strain_limit", &SolverOptions::strain_limit, ratio_limits(), "",
            "[lo, hi]: in-plane singular values are clamped to this range"),
      field("bend_limit_deg", &SolverOptions::bend_limit_deg, number(between(0, 180, true, false)),
            "deg", "hinges may not fold past this dihedral angle"),
      field("strain_limit_iterations", &SolverOptions::strain_limit_iterations,
            integer(at_least(0)), "", "passes of the strain limiter per substep"),
      field("stress_stiffness", &SolverOptions::stress_stiffness, boolean(), "",
            "add the membrane's stress stiffness to the velocity solve; without it stretched "
            "sheets and torn ones gain energy from the solve (docs/dynamics.md)"),
      field(
          "coarse_space", &SolverOptions::coarse_space,
          choice<C>(
              {{"auto", C::Auto}, {"translations", C::Translations}, {"rotations", C::Rotations}}),
          "",
          "the multigrid's coarse levels: translations, rotations too (smoothed), or auto "
          "(rotations once a layer is in pieces; for sheets that come apart into large loose "
          "pieces, docs/performance.md)"),
      field("reuse_coarse_levels", &SolverOptions::reuse_coarse_levels, boolean(), "",
            "let the multigrid's coarse levels serve up to 5 substeps, refreshing only the "
            "finest level: faster, off by default (docs/performance.md)"),
  };
  return spec;
}

SpecPtr<ContactOptions> contact_spec() {
  auto spec = std::make_shared<ObjectSpec<ContactOptions>>();
  spec->name = "contact";
  spec->doc =
      "Self-contact of the sheet within a layer and between layers no longer held by springs "
      "(lamina's addition to the paper; docs/dynamics.md).";
  spec->fields = {
      field("self", &ContactOptions::self, boolean(), "",
            "keep the sheet from passing through itself: proximity, continuous collision "
            "detection and an impact-zone failsafe every substep"),
      field("thickness", &ContactOptions::thickness, number_or_auto(number(above(0))), "m",
            "the distance contact keeps around each layer's surface; \"auto\": half the "
            "layer's thickness, so a sheet folded onto itself rests one thickness apart "
            "(between layers at most sheet.layer_gap)"),
      field("friction", &ContactOptions::friction, number(at_least(0)), "",
            "Coulomb coefficient between the sheet's surfaces"),
      field("ccd_passes", &ContactOptions::ccd_passes, integer(between(0, 1000)), "",
            "collision passes per substep before the impact-zone failsafe"),
  };
  return spec;
}

SpecPtr<TimeOptions> time_spec() {
  auto spec = std::make_shared<ObjectSpec<TimeOptions>>();
  spec->name = "time";
  spec->doc = "Frames and substeps; Δt = 1 / (fps · substeps).";
  spec->fields = {
      field("fps", &TimeOptions::fps, number(above(0)), "1/s", "frames per simulated second"),
      field("substeps", &TimeOptions::substeps, integer(between(1, 10000)), "",
            "dynamics steps per frame"),
      field("frames", &TimeOptions::frames, integer(between(1, 1000000)), "", "frames to simulate"),
  };
  return spec;
}

SpecPtr<Keyframe> keyframe_spec() {
  auto spec = std::make_shared<ObjectSpec<Keyframe>>();
  spec->name = "keyframe";
  spec->doc = "A rigid pose relative to t = 0; poses interpolate linearly and hold outside.";
  spec->fields = {
      field("t", &Keyframe::t, number(at_least(0)), "s", "time; strictly increasing").required(),
      field("translate", &Keyframe::translate, vec3(), "m", "translation after the rotation"),
      field("rotate_deg", &Keyframe::rotate_deg, vec3(), "deg",
            "rotation about x, then y, then z, about pivot"),
      field("pivot", &Keyframe::pivot, optional_vec3(), "m", "world rotation centre")
          .default_note("the region's (or body's) centroid at t = 0"),
  };
  return spec;
}

SpecPtr<Region> region_spec() {
  auto circle = std::make_shared<ObjectSpec<Region>>();
  circle->name = "circle";
  circle->doc = "A disc in material space.";
  circle->fields = {
      field("center", &Region::center, vec2(), "m", "centre").required(),
      field("radius", &Region::radius, number(above(0)), "m", "radius").required(),
  };

  auto spec = std::make_shared<ObjectSpec<Region>>();
  spec->name = "region";
  spec->doc = "Material-space points a handle holds.";
  spec->fields = {
      field("box", &Region::box, point_pair(), "m", "[[x0, y0], [x1, y1]] with x0 < x1, y0 < y1")
          .when([](const Region& r) { return r.kind == Region::Kind::Box; }, ""),
      field_at<Region, Region>("circle", self, object<Region>(circle), "", "{center, radius}")
          .when([](const Region& r) { return r.kind == Region::Kind::Circle; }, ""),
  };
  spec->one_of = {{"box", "circle"}};
  spec->finish = [](Region& r, const json& v) {
    r.kind = v.contains("circle") ? Region::Kind::Circle : Region::Kind::Box;
  };
  return spec;
}

SpecPtr<Handle> handle_spec() {
  auto spec = std::make_shared<ObjectSpec<Handle>>();
  spec->name = "handle";
  spec->doc = "Sheet points moved rigidly by keyframes (no keyframes: held still).";
  spec->fields = {
      field("region", &Handle::region, object<Region>(region_spec()), "",
            "which material points it holds")
          .required(),
      field("layers", &Handle::layers, layer_selection(), "", "which layers it holds"),
      field("keyframes", &Handle::keyframes, list(object<Keyframe>(keyframe_spec())), "",
            "its motion"),
  };
  return spec;
}

SpecPtr<Obstacle> obstacle_spec() {
  using T = Obstacle::Type;
  auto is = [](std::initializer_list<T> types) {
    std::vector<T> list(types);
    return [list](const Obstacle& o) {
      return std::find(list.begin(), list.end(), o.type) != list.end();
    };
  };
  auto spec = std::make_shared<ObjectSpec<Obstacle>>();
  spec->name = "obstacle";
  spec->doc = "A rigid body the sheet collides with: kinematic (keyframed) or dynamic.";
  spec->fields = {
      field("type", &Obstacle::type,
            choice<T>(
                {{"sphere", T::Sphere}, {"plane", T::Plane}, {"box", T::Box}, {"mesh", T::Mesh}}),
            "", "shape")
          .required(),
      field("center", &Obstacle::center, vec3(), "m", "centre")
          .when(is({T::Sphere, T::Box}), "for type sphere or box"),
      field("radius", &Obstacle::radius, number(above(0)), "m", "sphere radius")
          .when(is({T::Sphere}), "for type sphere"),
      field("point", &Obstacle::point, vec3(), "m", "a point on the plane")
          .when(is({T::Plane}), "for type plane"),
      field("normal", &Obstacle::normal, vec3(), "", "plane normal, non-zero; normalised")
          .when(is({T::Plane}), "for type plane"),
      field("size", &Obstacle::size, vec3(above(0)), "m", "full extents of the box")
          .when(is({T::Box}), "for type box"),
      field("path", &Obstacle::path, file_path("an OBJ mesh"), "",
            "OBJ triangle mesh, relative to the scene file")
          .when(is({T::Mesh}), "for type mesh")
          .default_note("none; required for type mesh"),
      field("dynamic", &Obstacle::dynamic, boolean(), "",
            "moved by gravity and contact (two-way) instead of keyframes"),
      field("mass", &Obstacle::mass, number(above(0)), "kg", "mass of a dynamic body")
          .when([](const Obstacle& o) { return o.dynamic; }, "when dynamic is true"),
      field("velocity", &Obstacle::velocity, vec3(), "m/s", "initial velocity of a dynamic body")
          .when([](const Obstacle& o) { return o.dynamic; }, "when dynamic is true"),
      field("friction", &Obstacle::friction, number(at_least(0)), "", "Coulomb coefficient"),
      field("keyframes", &Obstacle::keyframes, list(object<Keyframe>(keyframe_spec())), "",
            "kinematic motion")
          .when([](const Obstacle& o) { return !o.dynamic; }, "when dynamic is false"),
  };
  return spec;
}

SpecPtr<Camera> camera_spec() {
  auto spec = std::make_shared<ObjectSpec<Camera>>();
  spec->name = "camera";
  spec->doc = "Preview camera; left out, the renderer frames the run itself.";
  spec->fields = {
      field("eye", &Camera::eye, vec3(), "m", "camera position"),
      field("target", &Camera::target, vec3(), "m", "point looked at"),
      field("up", &Camera::up, vec3(), "", "up direction, not along the view"),
      field("fov_deg", &Camera::fov_deg, number(between(0, 180, true, true)), "deg",
            "vertical field of view"),
  };
  spec->finish = [](Camera& c, const json&) { c.set = true; };
  spec->omit = [](const Camera& c) { return !c.set; };
  return spec;
}

SpecPtr<OutputOptions> output_spec() {
  Codec<std::vector<std::string>> formats = checked<std::vector<std::string>>(
      list(choice<std::string>({{"ply", "ply"}, {"obj", "obj"}, {"vtu", "vtu"}}), 1),
      "contains \"ply\", each once",
      [](std::vector<std::string>& f, const json& v, const std::string& p, const Context& ctx) {
        if (std::find(f.begin(), f.end(), "ply") == f.end())
          ctx.fail(p, "got " + describe_value(v) + ", expected a list that contains \"ply\"");
        for (std::size_t i = 0; i < f.size(); ++i)
          if (std::find(f.begin(), f.begin() + static_cast<std::ptrdiff_t>(i), f[i]) !=
              f.begin() + static_cast<std::ptrdiff_t>(i))
            ctx.fail(child_pointer(p, i), "got \"" + f[i] + "\" twice, expected each format once");
      });
  auto spec = std::make_shared<ObjectSpec<OutputOptions>>();
  spec->name = "output";
  spec->doc = "What the run writes into its output folder.";
  spec->fields = {
      field("every", &OutputOptions::every, integer(at_least(1)), "",
            "write meshes every this many frames"),
      field("formats", &OutputOptions::formats, formats, "", "mesh formats: ply, obj, vtu"),
      field("checkpoint_every", &OutputOptions::checkpoint_every, integer(at_least(1)), "",
            "write a checkpoint every this many frames"),
  };
  return spec;
}

SpecPtr<Scene> scene_spec() {
  auto spec = std::make_shared<ObjectSpec<Scene>>();
  spec->name = "scene";
  spec->doc = "A lamina scene file (JSON, SI units; unknown keys are errors).";
  spec->fields = {
      field("version", &Scene::version, integer(between(1, 1)), "", "scene format version")
          .required(),
      field("name", &Scene::name, text("a name", scene_name_problem), "",
            "names the output folder, out/NAME")
          .default_note("the scene file's name without .json"),
      field("seed", &Scene::seed, unsigned_integer(), "",
            "seeds noise textures; same seed, same bits"),
      field("time", &Scene::time, object<TimeOptions>(time_spec()), "", "frames and substeps"),
      field("gravity", &Scene::gravity, vec3(), "m/s²", "acceleration of gravity"),
      field("materials", &Scene::materials,
            map_of<Material>(object<Material>(material_spec()), 1,
                             [](Material& m, const std::string& name) { m.name = name; }),
            "", "NAME → material")
          .required(),
      field("sheet", &Scene::sheet, object<Sheet>(sheet_spec()), "", "the plate").required(),
      field("mesh", &Scene::mesh, object<MeshOptions>(mesh_spec()), "", "meshing"),
      field("fracture", &Scene::fracture, object<FractureOptions>(fracture_spec()), "", "tearing"),
      field("solver", &Scene::solver, object<SolverOptions>(solver_spec()), "", "integration"),
      field("contact", &Scene::contact, object<ContactOptions>(contact_spec()), "", "self-contact"),
      field("handles", &Scene::handles, list(object<Handle>(handle_spec())), "",
            "parts of the sheet moved by keyframes"),
      field("obstacles", &Scene::obstacles, list(object<Obstacle>(obstacle_spec())), "",
            "rigid bodies"),
      field("camera", &Scene::camera, object<Camera>(camera_spec()), "", "preview camera")
          .default_note("framed automatically"),
      field("output", &Scene::output, object<OutputOptions>(output_spec()), "", "output files"),
  };
  return spec;
}

}  // namespace

const Codec<Scene>& scene_codec() {
  static const Codec<Scene> codec = object<Scene>(scene_spec());
  return codec;
}

}  // namespace lamina::scene_detail
