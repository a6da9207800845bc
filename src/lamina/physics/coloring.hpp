#pragma once
/// Greedy colouring of elements so that no two elements of one colour share a node. Elements
/// of one colour can then scatter into per-node arrays in parallel without races, and the
/// result is the same for any thread count (each node receives one write per colour).
#include <array>
#include <cstdint>
#include <vector>

namespace lamina {

/// Colours elements given by their nodes (arity K), in element order. Returns, per colour,
/// the element indices in increasing order.
template <std::size_t K>
std::vector<std::vector<int>> color_elements(const std::vector<std::array<int, K>>& elements,
                                             int num_nodes) {
  std::vector<std::vector<int>> colors;
  // used[node] holds a bit per colour (up to 64 colours; more spill into a second pass).
  std::vector<std::uint64_t> used(static_cast<std::size_t>(num_nodes), 0);
  std::vector<int> overflow;
  for (int e = 0; e < static_cast<int>(elements.size()); ++e) {
    std::uint64_t mask = 0;
    for (int n : elements[static_cast<std::size_t>(e)])
      if (n >= 0) mask |= used[static_cast<std::size_t>(n)];
    int c = 0;
    while (c < 64 && (mask >> c & 1u)) ++c;
    if (c == 64) {
      overflow.push_back(e);
      continue;
    }
    if (c >= static_cast<int>(colors.size())) colors.resize(static_cast<std::size_t>(c) + 1);
    colors[static_cast<std::size_t>(c)].push_back(e);
    for (int n : elements[static_cast<std::size_t>(e)])
      if (n >= 0) used[static_cast<std::size_t>(n)] |= std::uint64_t(1) << c;
  }
  // Elements that found no free colour among 64 each get a colour of their own.
  for (int e : overflow) colors.push_back({e});
  return colors;
}

}  // namespace lamina
