#include "lamina/physics/box_tree.hpp"

#include <algorithm>
#include <numeric>

#include <stdexcept>
#include <string>

namespace lamina {
namespace {

constexpr int kLeafSize = 4;
/// A median split halves the range, so the depth is at most log2(|boxes|) + 1.
constexpr int kStackSize = 128;

}  // namespace

void BoxTree::build(const std::vector<Eigen::AlignedBox3d>& boxes) {
  const int n = static_cast<int>(boxes.size());
  nodes_.clear();
  boxes_ = boxes;
  order_.resize(static_cast<std::size_t>(n));
  std::iota(order_.begin(), order_.end(), 0);
  if (n == 0) return;
  std::vector<Eigen::Vector3d> centre(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i)
    centre[static_cast<std::size_t>(i)] = boxes[static_cast<std::size_t>(i)].center();
  nodes_.reserve(static_cast<std::size_t>(2 * (n / kLeafSize + 1)));
  build_node(0, n, boxes, centre);
}

int BoxTree::build_node(int begin, int end, const std::vector<Eigen::AlignedBox3d>& boxes,
                        const std::vector<Eigen::Vector3d>& centre) {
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
  // Median split along the widest axis of the centres; the index breaks ties.
  int axis = 0;
  centres.sizes().maxCoeff(&axis);
  const int mid = begin + (end - begin) / 2;
  std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
                   [&](int a, int b) {
                     const double ca = centre[static_cast<std::size_t>(a)][axis];
                     const double cb = centre[static_cast<std::size_t>(b)][axis];
                     return ca < cb || (ca == cb && a < b);
                   });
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

void BoxTree::query(const Eigen::AlignedBox3d& box, std::vector<int>* out) const {
  if (nodes_.empty()) return;
  const std::size_t first = out->size();
  int stack[kStackSize];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[static_cast<std::size_t>(stack[--top])];
    if (!node.box.intersects(box)) continue;
    if (node.left < 0) {
      for (int i = node.begin; i < node.end; ++i) {
        const int p = order_[static_cast<std::size_t>(i)];
        if (boxes_[static_cast<std::size_t>(p)].intersects(box)) out->push_back(p);
      }
      continue;
    }
    stack[top++] = node.left;
    stack[top++] = node.right;
  }
  // The order of the leaves is the tree's; the answer's is the primitives'.
  std::sort(out->begin() + static_cast<std::ptrdiff_t>(first), out->end());
}

std::vector<std::pair<int, int>> BoxTree::overlapping_pairs() const {
  return overlapping_pairs([](int, int) { return true; });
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
