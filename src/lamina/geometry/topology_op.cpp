#include "lamina/geometry/topology_op.hpp"

#include "lamina/geometry/triangulation.hpp"

namespace lamina {

RefineOptions refine_options(const TopologyOp& op) {
  RefineOptions options;
  options.max_edge = op.max_edge;
  options.shape_bound_b = op.shape_bound_b;
  if (op.kind != TopologyOp::Kind::Refine) options.keep_below = kRemeshKeepBelow * op.sizing.h_min;
  return options;
}

}  // namespace lamina
