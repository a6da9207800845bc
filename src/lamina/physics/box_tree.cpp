#include "lamina/physics/box_tree.hpp"

#include <algorithm>
#include <numeric>
#include <stdexcept>
#include <string>

#include "lamina/physics/median_split.hpp"

namespace lamina {
namespace {

constexpr int kLeafSize = 4;

}  // namespace

void BoxTree::build(const std::vector<Eigen::AlignedBox3d>& boxes) {
  const int n = static_cast<int>(boxes.size());
  nodes_.clear();
  boxes_ = boxes;
  order_.resize(static_cast<std::size_t>(n));
  std::iota(order_.begin(), order_.end(), 0);
  if (n == 0) return;
  std::vector<Vec3> centre(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i)
    centre[static_cast<std::size_t>(i)] = boxes[static_cast<std::size_t>(i)].center();
  nodes_.reserve(static_cast<std::size_t>(2 * (n / kLeafSize + 1)));
  build_node(0, n, boxes, centre);
}

int BoxTree::build_node(int begin, int end, const std::vector<Eigen::AlignedBox3d>& boxes,
                        const std::vector<Vec3>& centre) {
  const int id = static_cast<int>(nodes_.size());
  nodes_.emplace_back();
  Eigen::AlignedBox3d box, centres;
  for (int i = begin; i < end; ++i) {
    const int p = order_[static_cast<std::size_t>(i)];
    box.extend(boxes[static_cast<std::size_t>(p)]);
    centres.extend(centre[static_cast<std::size_t>(p)]);
  }
  nodes_[static_cast<std::size_t>(id)].box = box;
  nodes_[static_cast<std::size_t>(id)].begin = begin;
  nodes_[static_cast<std::size_t>(id)].end = end;
  if (end - begin <= kLeafSize) return id;
  const int mid = median_split(order_, begin, end, centre, centres);
  const int left = build_node(begin, mid, boxes, centre);
  const int right = build_node(mid, end, boxes, centre);
  nodes_[static_cast<std::size_t>(id)].left = left;
  nodes_[static_cast<std::size_t>(id)].right = right;
  return id;
}

void BoxTree::refit(const std::vector<Eigen::AlignedBox3d>& boxes) {
  if (static_cast<int>(boxes.size()) != size())
    throw std::invalid_argument("BoxTree::refit: " + std::to_string(boxes.size()) +
                                " boxes for a tree built over " + std::to_string(size()));
  boxes_ = boxes;
  // Children follow their parent, so a backward sweep meets them first.
  for (std::size_t k = nodes_.size(); k-- > 0;) {
    Node& node = nodes_[k];
    node.box.setEmpty();
    if (node.left < 0) {
      for (int i = node.begin; i < node.end; ++i)
        node.box.extend(boxes[static_cast<std::size_t>(order_[static_cast<std::size_t>(i)])]);
    } else {
      node.box.extend(nodes_[static_cast<std::size_t>(node.left)].box);
      node.box.extend(nodes_[static_cast<std::size_t>(node.right)].box);
    }
  }
}

std::vector<std::pair<int, int>> BoxTree::node_pairs_to_descend() const {
  // Open pairs breadth-first until there are enough to share between threads; the list
  // depends on the tree alone.
  constexpr std::size_t kTasks = 256;
  std::vector<std::pair<int, int>> tasks;
  if (nodes_.empty()) return tasks;
  tasks.emplace_back(0, 0);
  for (std::size_t opened = 0; opened < tasks.size() && tasks.size() < kTasks;) {
    const auto [a, b] = tasks[opened];
    const Node& na = nodes_[static_cast<std::size_t>(a)];
    const Node& nb = nodes_[static_cast<std::size_t>(b)];
    if (na.left < 0 && nb.left < 0) {
      ++opened;
      continue;
    }
    std::vector<std::pair<int, int>> children;
    if (a == b) {
      children = {{na.left, na.left}, {na.right, na.right}, {na.left, na.right}};
    } else if (opens_first(a, b)) {
      children = {{na.left, b}, {na.right, b}};
    } else {
      children = {{a, nb.left}, {a, nb.right}};
    }
    tasks.erase(tasks.begin() + static_cast<std::ptrdiff_t>(opened));
    for (const auto& c : children)
      if (c.first == c.second || nodes_[static_cast<std::size_t>(c.first)].box.intersects(
                                     nodes_[static_cast<std::size_t>(c.second)].box))
        tasks.push_back(c);
  }
  return tasks;
}

bool BoxTree::opens_first(int a, int b) const {
  const Node& na = nodes_[static_cast<std::size_t>(a)];
  const Node& nb = nodes_[static_cast<std::size_t>(b)];
  return na.left >= 0 &&
         (nb.left < 0 || na.box.diagonal().squaredNorm() >= nb.box.diagonal().squaredNorm());
}

}  // namespace lamina
