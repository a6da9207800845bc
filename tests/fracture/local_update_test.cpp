// The local update after a topology change (mesh_change, update_layer_topology,
// update_fracture_fields, update_sheet_model, the transfer with a ChangeMap, and the tests of
// single nodes) against building everything from scratch: after every one of a run of random
// cuts, and after refinements between them, the two give the same arrays bit for bit, while
// the change touches only a few dozen vertices of thousands.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <optional>

#include "geometry/random_cuts.hpp"
#include "lamina/fracture/fracture_criterion.hpp"
#include "lamina/fracture/separation_tensor.hpp"
#include "lamina/fracture/state_transfer.hpp"
#include "lamina/fracture/texture_field.hpp"
#include "lamina/mesh/mesh_change.hpp"
#include "lamina/physics/sheet_model.hpp"
#include "lamina/scene/scene_io.hpp"
#include "support/test_support.hpp"

namespace lamina {
namespace {

/// Two layers: an anisotropic one with a noisy fibre angle and a noisy toughness, and a
/// plain one, held by springs.
Scene two_layer_scene() {
  return parse_scene(R"({"version": 1, "seed": 5, "sheet": {"size": [1, 1],
      "layers": [{"material": "fibre"}, {"material": "plain"}]},
      "materials": {
        "fibre": {"toughness_texture": {"noise": {"scale": 0.07, "amplitude": 0.4}},
                  "anisotropy": {"fibre_angle_deg": 30, "scales": [1.5, 0.7],
                                 "angle_texture": {"noise": {"scale": 0.1, "amplitude": 0.2}}}},
        "plain": {}}})",
                     "test.json", test::source_dir() / "tests" / "scenes");
}

/// Everything built for one mesh, with a state on it.
struct Sheet {
  MaterialMesh mesh;
  std::unique_ptr<VertexFans> fans;
  std::vector<LayerTopology> layers;
  std::vector<LayerFractureFields> fields;
  SheetModel model;
  Points3 x, v;
};

/// Each layer's textures, with seeds of their own.
std::vector<LayerTextures> textures(const Scene& scene) {
  std::vector<LayerTextures> t;
  for (int l = 0; l < 2; ++l) {
    const Material& m = scene.layer_material(l);
    const auto salt = static_cast<std::uint64_t>(l);
    t.push_back({TextureField(m.toughness_texture, 11 + salt),
                 TextureField(m.anisotropy.angle_texture, 21 + salt),
                 TextureField(m.fracture_energy_texture, 31 + salt)});
  }
  return t;
}

void build_all(const Scene& scene, const std::vector<LayerTextures>& tex, Sheet& s) {
  s.fans = std::make_unique<VertexFans>(s.mesh, 2);
  s.layers.clear();
  s.fields.clear();
  for (int l = 0; l < 2; ++l) {
    s.layers.push_back(build_layer_topology(s.mesh, l));
    s.fields.push_back(
        layer_fracture_fields(s.mesh, scene.layer_material(l), tex[static_cast<std::size_t>(l)]));
  }
  s.model = build_sheet_model(scene, s.mesh, s.layers);
}

/// A smooth, non-affine deformation (so that interpolation is not exact by accident) and a
/// velocity; every 7th spring broken.
void deform(Sheet& s) {
  const int N = s.model.num_nodes();
  s.x.resize(N, 3);
  s.v.resize(N, 3);
  for (int n = 0; n < N; ++n) {
    const Vec2 p = s.mesh.X.row(s.model.node_vertex[static_cast<std::size_t>(n)]);
    const double l = s.model.node_layer[static_cast<std::size_t>(n)];
    s.x.row(n) << 1.01 * p.x() + 0.02 * std::sin(5 * p.y()), 0.99 * p.y() + 0.01 * p.x() * p.x(),
        0.03 * std::sin(3 * p.x() + 2 * p.y()) - 1e-3 * l;
    s.v.row(n) << std::cos(p.x()), p.y() * p.y(), 0.1 * l;
  }
  for (std::size_t k = 0; k < s.model.springs.size(); k += 7) s.model.springs[k].alive = false;
}

bool same_bits(const double* a, const double* b, std::size_t n) {
  return std::memcmp(a, b, n * sizeof(double)) == 0;
}

template <class M>
bool same_matrix(const M& a, const M& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         same_bits(a.data(), b.data(), static_cast<std::size_t>(a.size()));
}

void expect_same_model(const SheetModel& a, const SheetModel& b) {
  ASSERT_EQ(a.node_offset, b.node_offset);
  ASSERT_EQ(a.node_vertex, b.node_vertex);
  ASSERT_EQ(a.node_layer, b.node_layer);
  ASSERT_EQ(a.elements.size(), b.elements.size());
  for (std::size_t e = 0; e < a.elements.size(); ++e) {
    const MembraneElement &p = a.elements[e], &q = b.elements[e];
    ASSERT_EQ(p.nodes, q.nodes) << "element " << e;
    ASSERT_EQ(p.face, q.face);
    ASSERT_EQ(p.layer, q.layer);
    ASSERT_TRUE(same_matrix(p.rest.Dm_inv, q.rest.Dm_inv) &&
                same_bits(&p.rest.area, &q.rest.area, 1))
        << "rest state of element " << e;
  }
  ASSERT_TRUE(same_bits(a.mass.data(), b.mass.data(), a.mass.size()) &&
              a.mass.size() == b.mass.size());
  ASSERT_EQ(a.hinges.size(), b.hinges.size());
  for (std::size_t h = 0; h < a.hinges.size(); ++h) {
    ASSERT_EQ(a.hinges[h].nodes, b.hinges[h].nodes) << "hinge " << h;
    ASSERT_TRUE(same_matrix(a.hinges[h].q.w, b.hinges[h].q.w) &&
                same_matrix(a.hinges[h].q.k, b.hinges[h].q.k))
        << "hinge " << h;
    ASSERT_EQ(a.hinges[h].stiffness, b.hinges[h].stiffness);
    const HingeSides &p = a.hinge_sides[h], &q = b.hinge_sides[h];
    ASSERT_TRUE(p.layer == q.layer && p.face0 == q.face0 && p.corner0 == q.corner0 &&
                p.face1 == q.face1 && p.corner1 == q.corner1)
        << "hinge " << h;
  }
  ASSERT_EQ(a.springs.size(), b.springs.size());
  for (std::size_t k = 0; k < a.springs.size(); ++k) {
    ASSERT_EQ(a.springs[k].a, b.springs[k].a) << "spring " << k;
    ASSERT_EQ(a.springs[k].b, b.springs[k].b) << "spring " << k;
  }
}

TEST(LocalUpdate, EqualsBuildingFromScratchAfterEveryCutAndRefinement) {
  const Scene scene = two_layer_scene();
  const std::vector<LayerTextures> tex = textures(scene);
  test::CutSquare square(3, test::DrawOrder::XFirst);
  Sheet sheet;
  sheet.mesh = square.t.extract();
  build_all(scene, tex, sheet);
  deform(sheet);
  std::vector<int> touched;
  int refinements = 0, interpolated = 0, split = 0;
  for (int k = 1; k <= 60; ++k) {
    SCOPED_TRACE("change " + std::to_string(k));
    if (k % 30 == 0) {
      RefineOptions ro;
      ro.max_edge = k == 30 ? 0.025 : 0.022;  // finer than the square's 0.03: all over
      square.t.refine(ro);
      ++refinements;
    } else {
      square.cut();
    }
    Sheet full;
    full.mesh = square.t.extract();
    build_all(scene, tex, full);
    const std::optional<MeshChange> change = mesh_change(sheet.mesh, full.mesh);
    ASSERT_TRUE(change.has_value()) << "no vertex was removed, so the change is local";
    if (k % 30 != 0) touched.push_back(change->num_touched);

    // The local update, from the sheet before.
    Sheet local;
    local.mesh = full.mesh;
    local.fans = std::make_unique<VertexFans>(local.mesh, 2);
    std::vector<std::vector<int>> kept(2);
    for (int l = 0; l < 2; ++l) {
      const auto lu = static_cast<std::size_t>(l);
      local.layers.push_back(
          update_layer_topology(sheet.layers[lu], local.mesh, *change, *local.fans, l, kept[lu]));
      ASSERT_EQ(local.layers[lu].corner_node, full.layers[lu].corner_node) << "layer " << l;
      ASSERT_EQ(local.layers[lu].node_vertex, full.layers[lu].node_vertex) << "layer " << l;
      local.fields.push_back(update_fracture_fields(sheet.fields[lu], local.mesh, *change,
                                                    scene.layer_material(l), tex[lu]));
      ASSERT_EQ(local.fields[lu].toughness, full.fields[lu].toughness);
      ASSERT_EQ(local.fields[lu].fracture_energy, full.fields[lu].fracture_energy);
      ASSERT_EQ(local.fields[lu].transform.size(), full.fields[lu].transform.size());
      for (std::size_t f = 0; f < full.fields[lu].transform.size(); ++f)
        ASSERT_TRUE(same_matrix(local.fields[lu].transform[f], full.fields[lu].transform[f]));
      // A node that continues is at an untouched vertex, where the old node was.
      for (std::size_t n = 0; n < kept[lu].size(); ++n) {
        const int o = kept[lu][n];
        if (o < 0) continue;
        const int v = local.layers[lu].node_vertex[n];
        ASSERT_FALSE(change->touched[static_cast<std::size_t>(v)]);
        ASSERT_EQ(sheet.layers[lu].node_vertex[static_cast<std::size_t>(o)], v);
      }
    }
    std::vector<int> spring_source;
    update_sheet_model(sheet.model, scene, local.mesh, local.layers, *change, kept, *local.fans,
                       spring_source, local.model);
    expect_same_model(local.model, full.model);
    if (HasFatalFailure()) return;

    // The state: the local transfer equals the whole one, bit for bit.
    const SheetView before{sheet.mesh, sheet.layers, sheet.model, sheet.x, sheet.v};
    const TransferredState whole = transfer_state(before, full.mesh, full.layers, full.model);
    const TransferredState part =
        transfer_state(before, local.mesh, local.layers, local.model,
                       ChangeMap{*change, kept, spring_source, *sheet.fans, *local.fans});
    ASSERT_TRUE(same_matrix(part.x, whole.x));
    ASSERT_TRUE(same_matrix(part.v, whole.v));
    ASSERT_EQ(part.source_node, whole.source_node);
    ASSERT_EQ(part.spring_alive, whole.spring_alive);
    for (int s : whole.source_node) interpolated += s < 0 ? 1 : 0;
    split += full.model.num_nodes() - sheet.model.num_nodes() -
             (full.mesh.num_vertices() - sheet.mesh.num_vertices()) * 2;

    // One node's separation tensor and test equal those of the whole layer.
    full.x = whole.x;
    for (int l = 0; l < 2; ++l) {
      const auto lu = static_cast<std::size_t>(l);
      const double d = full.model.materials[lu].elastic.thickness;
      const std::vector<Mat2> sep =
          separation_tensors(full.mesh, full.layers[lu], layer_stress(full.model, full.x, l),
                             full.fields[lu].transform, d);
      // The parallel gather over the wedges equals the scatter over the faces.
      const std::vector<Mat2> gathered =
          separation_tensors(full.mesh, full.layers[lu], *full.fans,
                             layer_stress(full.model, full.x, l), full.fields[lu].transform, d);
      ASSERT_EQ(gathered.size(), sep.size());
      for (std::size_t n = 0; n < sep.size(); ++n)
        ASSERT_TRUE(same_matrix(gathered[n], sep[n])) << "node " << n;
      const std::vector<NodeFracture> tests =
          evaluate_nodes(full.mesh, full.layers[lu], *full.fans, l, sep, full.fields[lu].toughness,
                         FractureOptions::Criterion::Traction);
      for (int n = 0; n < full.layers[lu].num_nodes(); n += 5) {
        const Mat2 one = node_separation_tensor(full.mesh, full.layers[lu], *full.fans, full.model,
                                                full.x, l, full.fields[lu].transform, d, n);
        ASSERT_TRUE(same_matrix(one, sep[static_cast<std::size_t>(n)])) << "node " << n;
        const NodeFracture t =
            evaluate_node(full.mesh, full.layers[lu], *full.fans, l, one, full.fields[lu].toughness,
                          FractureOptions::Criterion::Traction, n);
        ASSERT_TRUE(same_bits(&t.ratio, &tests[static_cast<std::size_t>(n)].ratio, 1));
      }
    }

    // The next change starts from the sheet just built, with the state carried over.
    sheet = std::move(full);
    sheet.v = whole.v;
    for (std::size_t s = 0; s < sheet.model.springs.size(); ++s)
      sheet.model.springs[s].alive = whole.spring_alive[s] != 0;
  }
  EXPECT_EQ(refinements, 2);
  EXPECT_GT(interpolated, 2000);  // new vertices were interpolated (5 776 when written)
  EXPECT_GT(split, 150);          // and cuts split nodes of existing vertices (239)
  // A cut touches a few dozen of the square's thousands of vertices (10 of 5 727 when this
  // was written).
  std::sort(touched.begin(), touched.end());
  const int median = touched[touched.size() / 2];
  const int vertices = sheet.mesh.num_vertices();
  EXPECT_LE(median, 40) << "of " << vertices << " vertices";
  EXPECT_GT(vertices, 2000);
  EXPECT_GE(median, 3);
}

// What the cut loop keeps of each node's test (screened_ratio): the ratio, to the bit,
// wherever it reaches the floor; elsewhere a value below the floor and never below the ratio.
// Under "force" every ratio is exact. The floor is the median of the positive ratios, and the
// square has 40 cuts (vertices with constraints, whose ratios are never bounded), so that
// every kind of node occurs.
TEST(LocalUpdate, ScreenedRatiosAreExactFromTheFloorUpAndBoundsBelowIt) {
  const Scene scene = two_layer_scene();
  const std::vector<LayerTextures> tex = textures(scene);
  test::CutSquare square(3, test::DrawOrder::XFirst);
  for (int k = 0; k < 40; ++k) square.cut();
  Sheet sheet;
  sheet.mesh = square.t.extract();
  build_all(scene, tex, sheet);
  deform(sheet);
  int below = 0, bounded = 0;  // under "traction": free nodes well below the floor, bounded
  for (int l = 0; l < 2; ++l) {
    const auto lu = static_cast<std::size_t>(l);
    const std::vector<Mat2> sep =
        separation_tensors(sheet.mesh, sheet.layers[lu], layer_stress(sheet.model, sheet.x, l),
                           sheet.fields[lu].transform, sheet.model.materials[lu].elastic.thickness);
    for (const auto criterion :
         {FractureOptions::Criterion::Traction, FractureOptions::Criterion::Force}) {
      const std::vector<NodeFracture> tests = evaluate_nodes(
          sheet.mesh, sheet.layers[lu], *sheet.fans, l, sep, sheet.fields[lu].toughness, criterion);
      std::vector<double> positive;
      for (const NodeFracture& t : tests)
        if (t.ratio > 0.0) positive.push_back(t.ratio);
      ASSERT_GT(positive.size(), tests.size() / 2);
      std::nth_element(positive.begin(), positive.begin() + positive.size() / 2, positive.end());
      const double floor = positive[positive.size() / 2];
      const std::vector<double> screened =
          screened_ratios(sheet.mesh, sheet.layers[lu], *sheet.fans, l, sep,
                          sheet.fields[lu].toughness, criterion, floor);
      ASSERT_EQ(screened.size(), tests.size());
      for (std::size_t n = 0; n < tests.size(); ++n) {
        const double r = tests[n].ratio, got = screened[n];
        if (r >= floor || criterion == FractureOptions::Criterion::Force) {
          ASSERT_TRUE(same_bits(&got, &r, 1)) << "node " << n << ": " << got << " vs " << r;
        } else {
          ASSERT_LT(got, floor) << "node " << n;
          ASSERT_GE(got, r * (1.0 - 1e-12)) << "node " << n;
        }
        // A free node at under half the floor: the bound is within 2× of the ratio unless
        // its ring is badly shaped, so it should nearly always be bounded.
        const int v = sheet.layers[lu].node_vertex[n];
        if (criterion == FractureOptions::Criterion::Traction && r > 0.0 && r < 0.5 * floor &&
            sheet.fans->constraints(l, v).empty()) {
          ++below;
          if (!same_bits(&got, &r, 1)) ++bounded;
        }
      }
    }
  }
  std::printf("%d of %d free nodes under half the floor bounded\n", bounded, below);
  EXPECT_GT(below, 500);
  EXPECT_GE(bounded, 0.9 * below);  // 701 of 737 when written
}

}  // namespace
}  // namespace lamina
