#include "lamina/fracture/node_tests.hpp"

#include "lamina/fracture/separation_tensor.hpp"

namespace lamina {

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

std::vector<NodeFracture> fracture_tests(const SheetData& sheet, int layer,
                                         FractureOptions::Criterion criterion) {
  const auto l = static_cast<std::size_t>(layer);
  return evaluate_nodes(sheet.mesh, sheet.layers[l], *sheet.fans, layer, separations(sheet, layer),
                        sheet.fracture_fields[l].toughness, criterion);
}

NodeFracture node_test(const SheetData& sheet, int layer, int node,
                       FractureOptions::Criterion criterion) {
  const auto l = static_cast<std::size_t>(layer);
  return evaluate_node(sheet.mesh, sheet.layers[l], *sheet.fans, layer,
                       node_separation(sheet, layer, node), sheet.fracture_fields[l].toughness,
                       criterion, node);
}

std::vector<double> cut_ratios(const SheetData& sheet, int layer,
                               FractureOptions::Criterion criterion) {
  const auto l = static_cast<std::size_t>(layer);
  return screened_ratios(sheet.mesh, sheet.layers[l], *sheet.fans, layer, separations(sheet, layer),
                         sheet.fracture_fields[l].toughness, criterion, 1.0);
}

double cut_ratio(const SheetData& sheet, int layer, int node,
                 FractureOptions::Criterion criterion) {
  const auto l = static_cast<std::size_t>(layer);
  return screened_ratio(sheet.mesh, sheet.layers[l], *sheet.fans, layer,
                        node_separation(sheet, layer, node), sheet.fracture_fields[l].toughness,
                        criterion, node, 1.0);
}

}  // namespace lamina
