#include "lamina/fracture/node_tests.hpp"

#include <algorithm>
#include <cmath>

#include "lamina/fracture/averaged_strength.hpp"
#include "lamina/fracture/energy_release.hpp"
#include "lamina/fracture/separation_tensor.hpp"

namespace lamina {
namespace {

using Criterion = FractureOptions::Criterion;

/// The criterion the separation tensor is compared under: "energy" tests a node that no crack
/// tip governs as "traction" does.
Criterion base_criterion(Criterion criterion) {
  return criterion == Criterion::Energy ? Criterion::Traction : criterion;
}

/// What the energy criterion knows of a layer: its crack tips, each tip's node and the radius
/// of the zone around it where only the tip may crack: ℓ_ch = E·G_c/σ², with the strength
/// σ = toughness / thickness of the tip's wedge. Nearer the tip than ℓ_ch/2π the stress of
/// its field, K/√(2πr), exceeds the strength before K reaches √(E·G_c), so a node there
/// would crack by strength at a load set by its distance to the tip, that is by the mesh. At
/// ℓ_ch the field at the Griffith load is √(2π) ≈ 2.5 times below the strength, which covers
/// the field's angular factor (up to about 1.3 off the crack's line) and the averaging over
/// a node's wedge: with ℓ_ch/2π nodes 4–5 mm off a tip cracked first, at 76–92 % of
/// Griffith's load.
struct TipZones {
  std::vector<CrackTip> tips;
  std::vector<int> node;       ///< per tip, its node in the layer
  std::vector<double> radius;  ///< per tip, m
  std::vector<int> tip_at;     ///< |nodes of the layer|: the tip at the node, −1 if none
};

TipZones tip_zones(const SheetData& sheet, int layer) {
  const auto l = static_cast<std::size_t>(layer);
  const LayerTopology& topo = sheet.layers[l];
  const LayerFractureFields& fields = sheet.fracture_fields[l];
  const PlaneStress& material = sheet.model.materials[l].elastic;
  TipZones z;
  z.tips = layer_crack_tips(sheet.mesh, layer);
  z.tip_at.assign(static_cast<std::size_t>(topo.num_nodes()), -1);
  for (std::size_t i = 0; i < z.tips.size(); ++i) {
    const int v = z.tips[i].vertex;
    const int* f = sheet.fans->faces_begin(v);
    const int node = topo.corner_node(*f, sheet.mesh.corner_of(*f, v));
    const double toughness = node_toughness(sheet.mesh, topo, *sheet.fans, fields.toughness, node);
    const double energy =
        node_toughness(sheet.mesh, topo, *sheet.fans, fields.fracture_energy, node);
    const double strength = toughness / material.thickness;
    z.node.push_back(node);
    z.radius.push_back(material.youngs_modulus * energy / (strength * strength));
    z.tip_at[static_cast<std::size_t>(node)] = static_cast<int>(i);
  }
  return z;
}

/// Whether node `node` lies in the zone of a tip other than itself.
bool in_tip_zone(const SheetData& sheet, int layer, const TipZones& z, int node) {
  const auto l = static_cast<std::size_t>(layer);
  const Vec2 X = sheet.mesh.X.row(sheet.layers[l].node_vertex[static_cast<std::size_t>(node)]);
  for (std::size_t i = 0; i < z.tips.size(); ++i)
    if (z.node[i] != node && (X - Vec2(sheet.mesh.X.row(z.tips[i].vertex))).norm() < z.radius[i])
      return true;
  return false;
}

/// How much the fibres (materials.NAME.anisotropy) favour a crack along `direction` at node
/// `node`: |A·n|², n the crack's opening direction (a quarter turn from it) and A the fibre
/// transform averaged over the node's wedge by area. The tests see the stress as A·σ·A, so a
/// uniaxial stress opening the crack counts |A·n|² times; a tip's √(G/G_c) is scaled the same
/// way, which makes its fracture energy G_c / |A·n|⁴. 1 for an isotropic material.
double fibre_factor(const SheetData& sheet, int layer, int node, const Vec2& direction) {
  const auto l = static_cast<std::size_t>(layer);
  const std::vector<Mat2>& transform = sheet.fracture_fields[l].transform;
  if (transform.empty()) return 1.0;
  const LayerTopology& topo = sheet.layers[l];
  const int v = topo.node_vertex[static_cast<std::size_t>(node)];
  Mat2 mean = Mat2::Zero();
  double area = 0.0;
  for (const int* f = sheet.fans->faces_begin(v); f != sheet.fans->faces_end(v); ++f)
    if (topo.corner_node(*f, sheet.mesh.corner_of(*f, v)) == node) {
      const double a = sheet.mesh.face_area(*f);
      mean += a * transform[static_cast<std::size_t>(*f)];
      area += a;
    }
  if (!(area > 0.0)) return 1.0;
  const Vec2 t = direction.normalized();
  return (mean / area * Vec2(-t.y(), t.x())).squaredNorm();
}

/// A tip node's test under "energy": its ratio becomes √(G / G_c) (times the fibres' factor),
/// G by the domain integral (energy_release.hpp), the crack growing along the path of its
/// traction test `test`.
void energy_test(const SheetData& sheet, int layer, int node, const CrackTip& tip,
                 NodeFracture& test) {
  const auto l = static_cast<std::size_t>(layer);
  const LayerTopology& topo = sheet.layers[l];
  const TipRelease release = tip_energy_release(sheet.mesh, *sheet.fans, sheet.model, sheet.state.x,
                                                layer, tip, test.path);
  const double energy =
      node_toughness(sheet.mesh, topo, *sheet.fans, sheet.fracture_fields[l].fracture_energy, node);
  test.ratio = energy > 0.0 ? std::sqrt(release.energy_release / energy) *
                                  fibre_factor(sheet, layer, node, test.path.direction)
                            : 0.0;
  test.threshold = test.ratio > 0.0 ? test.eigenvalue / test.ratio : 0.0;
}

/// A test's ratio lowered to `ratio` where that is less, its threshold following.
void cap_ratio(double ratio, NodeFracture& test) {
  if (!(ratio < test.ratio)) return;
  test.ratio = ratio;
  test.threshold = ratio > 0.0 ? test.eigenvalue / ratio : 0.0;
}

/// Under "energy": a tip's test becomes its energy test, a node in another tip's zone does not
/// crack (ratio 0), and any other node cracks only where the averaged stress also reaches the
/// strength (averaged_strength.hpp): its ratio is the lesser of the two. `averaged` is the
/// averaged ratio of the node.
void apply_tip_zones(const SheetData& sheet, int layer, const TipZones& zones, int node,
                     double averaged, NodeFracture& test) {
  const int tip = zones.tip_at[static_cast<std::size_t>(node)];
  if (tip >= 0)
    energy_test(sheet, layer, node, zones.tips[static_cast<std::size_t>(tip)], test);
  else if (in_tip_zone(sheet, layer, zones, node))
    test.ratio = 0.0;
  else
    cap_ratio(averaged, test);
}

/// The full test of node `node` under `criterion`, with the layer's tip zones under "energy".
NodeFracture full_test(const SheetData& sheet, int layer, int node, const Mat2& separation,
                       Criterion criterion, const TipZones* zones) {
  const auto l = static_cast<std::size_t>(layer);
  NodeFracture test =
      evaluate_node(sheet.mesh, sheet.layers[l], *sheet.fans, layer, separation,
                    sheet.fracture_fields[l].toughness, base_criterion(criterion), node);
  if (zones != nullptr) {
    const bool tip = zones->tip_at[static_cast<std::size_t>(node)] >= 0;
    apply_tip_zones(sheet, layer, *zones, node,
                    tip ? 0.0 : averaged_strength_ratio(sheet, layer, node), test);
  }
  return test;
}

}  // namespace

std::vector<Mat2> separations(const SheetData& sheet, int layer) {
  const auto l = static_cast<std::size_t>(layer);
  return separation_tensors(
      sheet.mesh, sheet.layers[l], *sheet.fans, layer_stress(sheet.model, sheet.state.x, layer),
      sheet.fracture_fields[l].transform, sheet.model.materials[l].elastic.thickness);
}

Mat2 node_separation(const SheetData& sheet, int layer, int node) {
  const auto l = static_cast<std::size_t>(layer);
  return node_separation_tensor(sheet.mesh, sheet.layers[l], *sheet.fans, sheet.model,
                                sheet.state.x, layer, sheet.fracture_fields[l].transform,
                                sheet.model.materials[l].elastic.thickness, node);
}

std::vector<NodeFracture> fracture_tests(const SheetData& sheet, int layer, Criterion criterion) {
  const auto l = static_cast<std::size_t>(layer);
  std::vector<NodeFracture> tests =
      evaluate_nodes(sheet.mesh, sheet.layers[l], *sheet.fans, layer, separations(sheet, layer),
                     sheet.fracture_fields[l].toughness, base_criterion(criterion));
  if (criterion != Criterion::Energy) return tests;
  const TipZones zones = tip_zones(sheet, layer);
  const std::vector<double> averaged = averaged_strength_ratios(sheet, layer);
  for (int n = 0; n < sheet.layers[l].num_nodes(); ++n)
    apply_tip_zones(sheet, layer, zones, n, averaged[static_cast<std::size_t>(n)],
                    tests[static_cast<std::size_t>(n)]);
  return tests;
}

NodeFracture node_test(const SheetData& sheet, int layer, int node, Criterion criterion) {
  if (criterion != Criterion::Energy)
    return full_test(sheet, layer, node, node_separation(sheet, layer, node), criterion, nullptr);
  const TipZones zones = tip_zones(sheet, layer);
  return full_test(sheet, layer, node, node_separation(sheet, layer, node), criterion, &zones);
}

std::vector<double> cut_ratios(const SheetData& sheet, int layer, Criterion criterion) {
  const auto l = static_cast<std::size_t>(layer);
  const std::vector<Mat2> tensors = separations(sheet, layer);
  std::vector<double> ratios =
      screened_ratios(sheet.mesh, sheet.layers[l], *sheet.fans, layer, tensors,
                      sheet.fracture_fields[l].toughness, base_criterion(criterion), 1.0);
  if (criterion != Criterion::Energy) return ratios;
  const TipZones zones = tip_zones(sheet, layer);
  // A ratio here counts only above 1 (the loop cuts no node at or below it), and the lesser of
  // the traction and averaged ratios is above 1 only where the traction ratio is: the average
  // is taken only there.
  std::vector<char> zoned(ratios.size(), 0), wanted(ratios.size(), 0);
  for (std::size_t n = 0; n < ratios.size(); ++n) {
    if (zones.tip_at[n] >= 0) continue;
    zoned[n] = in_tip_zone(sheet, layer, zones, static_cast<int>(n));
    wanted[n] = !zoned[n] && ratios[n] > 1.0;
  }
  const std::vector<double> averaged = averaged_strength_ratios(sheet, layer, &wanted);
  for (int n = 0; n < sheet.layers[l].num_nodes(); ++n) {
    const auto nu = static_cast<std::size_t>(n);
    if (zones.tip_at[nu] >= 0)
      ratios[nu] = full_test(sheet, layer, n, tensors[nu], criterion, &zones).ratio;
    else if (zoned[nu])
      ratios[nu] = 0.0;
    else
      ratios[nu] = std::min(ratios[nu], averaged[nu]);
  }
  return ratios;
}

double cut_ratio(const SheetData& sheet, int layer, int node, Criterion criterion) {
  const auto l = static_cast<std::size_t>(layer);
  const Mat2 tensor = node_separation(sheet, layer, node);
  if (criterion == Criterion::Energy) {
    const TipZones zones = tip_zones(sheet, layer);
    if (zones.tip_at[static_cast<std::size_t>(node)] >= 0)
      return full_test(sheet, layer, node, tensor, criterion, &zones).ratio;
    if (in_tip_zone(sheet, layer, zones, node)) return 0.0;
    return std::min(
        screened_ratio(sheet.mesh, sheet.layers[l], *sheet.fans, layer, tensor,
                       sheet.fracture_fields[l].toughness, base_criterion(criterion), node, 1.0),
        averaged_strength_ratio(sheet, layer, node));
  }
  return screened_ratio(sheet.mesh, sheet.layers[l], *sheet.fans, layer, tensor,
                        sheet.fracture_fields[l].toughness, base_criterion(criterion), node, 1.0);
}

}  // namespace lamina
