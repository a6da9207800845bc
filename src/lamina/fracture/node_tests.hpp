#pragma once
/// The fracture tests of a sheet's nodes in its current state: separation tensors from the
/// layer's stresses, compared with the layer's fields under the scene's criterion
/// (fracture_criterion.hpp). The per-node forms equal, bit for bit, their entries in the
/// per-layer ones, at the cost of the node's own faces.
#include <vector>

#include "lamina/core/types.hpp"
#include "lamina/fracture/fracture_criterion.hpp"
#include "lamina/fracture/sheet.hpp"

namespace lamina {

/// The separation tensor of every node of `layer`, from its stress.
std::vector<Mat2> separations(const SheetData& sheet, int layer);

/// The separation tensor of node `node` of `layer` alone.
Mat2 node_separation(const SheetData& sheet, int layer, int node);

/// The fracture test of every node of `layer`.
std::vector<NodeFracture> fracture_tests(const SheetData& sheet, int layer,
                                         FractureOptions::Criterion criterion);

/// The fracture test of node `node` of `layer` alone.
NodeFracture node_test(const SheetData& sheet, int layer, int node,
                       FractureOptions::Criterion criterion);

/// What the cut loop keeps of every node's test of `layer`: its ratio where it reaches 1,
/// a bound below 1 where that shows it does not (screened_ratio).
std::vector<double> cut_ratios(const SheetData& sheet, int layer,
                               FractureOptions::Criterion criterion);

/// cut_ratios' entry of node `node` of `layer` alone.
double cut_ratio(const SheetData& sheet, int layer, int node, FractureOptions::Criterion criterion);

}  // namespace lamina
