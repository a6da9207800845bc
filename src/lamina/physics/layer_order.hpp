#pragma once
/// The ordering rule between layers (paper §8): an adhesive spring runs from its node in the
/// lower layer (b) to its node in the upper layer (a), along the sheet's normal. Where a
/// spring points against the average normal of its two nodes, the layers have passed
/// through each other there, and its two nodes are swapped back. This keeps layers in order
/// without collision tests between them.
#include <vector>

#include "lamina/core/types.hpp"
#include "lamina/physics/sheet_model.hpp"

namespace lamina {

/// Unit normal at every node: the area-weighted sum of the normals of the node's elements,
/// oriented as the material's counter-clockwise faces are (|N|×3; zero for a node of no
/// element or of a fully degenerate ring).
Points3 node_normals(const SheetModel& model, const Points3& x);

/// Per spring: the unit mean n_a + n_b of its two nodes' normals (zero where that sum is
/// zero), the direction the adhesive holds its upper node above its lower one (|S|×3).
Points3 spring_normals(const SheetModel& model, const Points3& x);

/// Applies the ordering rule to every alive spring: where (x_a − x_b)·(n_a + n_b) < 0, the
/// two nodes exchange positions, and both take the pair's mass-weighted mean velocity. The
/// exchange restores the order; the common velocity keeps the pair's momentum exactly and
/// stops the motion that carried them through each other (an inelastic collision of the two
/// layers at that point). When one node is pinned (a handle holds it), the free node is
/// mirrored instead, across the plane through the pinned node normal to n_a + n_b, and loses
/// its normal velocity relative to the pinned one: the same collision against an infinite
/// mass. Springs with both nodes pinned are left alone. Returns how many springs were
/// repaired. Springs are visited in order, each once.
int order_layers(const SheetModel& model, const std::vector<char>& pinned, Points3& x, Points3& v);

/// Alive springs that point against the average normal of their nodes: 0 after order_layers
/// (unless both nodes of a spring are pinned).
int springs_out_of_order(const SheetModel& model, const Points3& x);

}  // namespace lamina
