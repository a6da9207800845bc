#include "lamina/physics/amg.hpp"

#include <tbb/parallel_for.h>

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "lamina/core/parallel.hpp"

namespace lamina {
namespace {

using Index = std::ptrdiff_t;
inline std::size_t at(Index i) { return static_cast<std::size_t>(i); }

// Calls body(i) for i in [0, n) in parallel. Every body writes only its own row and reads
// nothing written in the same loop, so any chunking gives the same bits; the grain is finer
// than core's kChunk because one Gauss–Seidel colour holds only a few thousand nodes. Up to
// 1 024 rows the loop runs on the calling thread: there a fork-join costs more than it saves
// (a 1.35 K-triangle substep took 2.45 ms with 2 threads against 2.16 with 1 when loops of
// 257+ rows went parallel, 2.10 against 2.09 now; 10 K triangles, 2 threads: 23.2 before,
// 22.3 and 22.7 in two runs after).
template <class Body>
void for_rows(Index n, const Body& body) {
  constexpr Index kGrain = 256;
  constexpr Index kSerialUpTo = 1024;
  if (n <= kSerialUpTo) {
    for (Index i = 0; i < n; ++i) body(i);
    return;
  }
  tbb::parallel_for(tbb::blocked_range<Index>(0, n, kGrain),
                    [&](const tbb::blocked_range<Index>& r) {
                      for (Index i = r.begin(); i < r.end(); ++i) body(i);
                    });
}

// Adjacency lists (CSR) of an undirected graph on n nodes, self-loops dropped.
struct Graph {
  std::vector<int> start, adj;
  int degree(int i) const { return start[at(i) + 1] - start[at(i)]; }
};

Graph make_graph(int n, std::vector<std::pair<int, int>> edges) {
  const std::size_t m = edges.size();
  edges.reserve(2 * m);
  for (std::size_t k = 0; k < m; ++k) edges.emplace_back(edges[k].second, edges[k].first);
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  Graph g;
  g.start.assign(at(n) + 1, 0);
  for (const auto& [a, b] : edges)
    if (a != b) ++g.start[at(a) + 1];
  for (int i = 0; i < n; ++i) g.start[at(i) + 1] += g.start[at(i)];
  g.adj.reserve(edges.size());
  for (const auto& [a, b] : edges)
    if (a != b) g.adj.push_back(b);
  return g;
}

// Greedy aggregation (Vaněk, Mandel & Brezina 1996) in node order. Returns the aggregate of
// every node and the number of aggregates.
int aggregate_graph(const Graph& g, std::vector<int>& agg) {
  const int n = static_cast<int>(g.start.size()) - 1;
  agg.assign(at(n), -1);
  int count = 0;
  // 1. Roots: a node whose whole neighbourhood is still free takes it.
  for (int i = 0; i < n; ++i) {
    if (agg[at(i)] >= 0) continue;
    bool all_free = true;
    for (int k = g.start[at(i)]; k < g.start[at(i) + 1] && all_free; ++k)
      all_free = agg[at(g.adj[at(k)])] < 0;
    if (!all_free) continue;
    agg[at(i)] = count;
    for (int k = g.start[at(i)]; k < g.start[at(i) + 1]; ++k) agg[at(g.adj[at(k)])] = count;
    ++count;
  }
  // 2. Leftovers join the root aggregate they have most links to (lowest index on ties);
  //    reading the phase-1 snapshot keeps aggregates from growing chains.
  const std::vector<int> roots = agg;
  for (int i = 0; i < n; ++i) {
    if (roots[at(i)] >= 0) continue;
    int best = -1, best_links = 0;
    for (int k = g.start[at(i)]; k < g.start[at(i) + 1]; ++k) {
      const int a = roots[at(g.adj[at(k)])];
      if (a < 0) continue;
      int links = 0;
      for (int l = g.start[at(i)]; l < g.start[at(i) + 1]; ++l)
        links += roots[at(g.adj[at(l)])] == a;
      if (links > best_links || (links == best_links && a < best)) {
        best = a;
        best_links = links;
      }
    }
    agg[at(i)] = best;
  }
  // 3. Nodes with no aggregated neighbour group with their unassigned neighbours.
  for (int i = 0; i < n; ++i) {
    if (agg[at(i)] >= 0) continue;
    agg[at(i)] = count;
    for (int k = g.start[at(i)]; k < g.start[at(i) + 1]; ++k)
      if (agg[at(g.adj[at(k)])] < 0) agg[at(g.adj[at(k)])] = count;
    ++count;
  }
  return count;
}

// Aggregates units instead of nodes (n_graph nodes, group_of: each node's group or −1):
// fills graph_agg (|n_graph|) with each node's aggregate and returns the number of aggregates.
int aggregate_units(int n_graph, const std::vector<std::pair<int, int>>& graph_edges,
                    const std::vector<int>& group_of, std::vector<int>& graph_agg) {
  // A group is one unit, every other node its own; units are numbered by their smallest
  // node, so the greedy pass meets them in node order.
  std::vector<int> unit(at(n_graph)), group_unit;
  int units = 0;
  for (int i = 0; i < n_graph; ++i) {
    const int g = group_of[at(i)];
    if (g < 0) {
      unit[at(i)] = units++;
      continue;
    }
    if (at(g) >= group_unit.size()) group_unit.resize(at(g) + 1, -1);
    if (group_unit[at(g)] < 0) group_unit[at(g)] = units++;
    unit[at(i)] = group_unit[at(g)];
  }
  std::vector<std::pair<int, int>> unit_edges;
  unit_edges.reserve(graph_edges.size());
  for (const auto& [u, v] : graph_edges)
    if (unit[at(u)] != unit[at(v)]) unit_edges.emplace_back(unit[at(u)], unit[at(v)]);
  std::vector<int> unit_agg;
  const int nc = aggregate_graph(make_graph(units, std::move(unit_edges)), unit_agg);
  graph_agg.resize(at(n_graph));
  for (int i = 0; i < n_graph; ++i) graph_agg[at(i)] = unit_agg[at(unit[at(i)])];
  return nc;
}

// The graph edges between different aggregates (graph_agg: each node's), in aggregate numbers:
// the next level's graph.
std::vector<std::pair<int, int>> coarse_graph_edges(
    const std::vector<std::pair<int, int>>& graph_edges, const std::vector<int>& graph_agg) {
  std::vector<std::pair<int, int>> coarse_edges;
  for (const auto& [u, v] : graph_edges)
    if (graph_agg[at(u)] != graph_agg[at(v)])
      coarse_edges.emplace_back(graph_agg[at(u)], graph_agg[at(v)]);
  return coarse_edges;
}

// Greedy colouring of the nodes of A's pattern in node order: no two coupled nodes share a
// colour. Returns the nodes of each colour, increasing.
std::vector<std::vector<int>> color_nodes(const BlockMatrix& A) {
  const int n = A.block_rows();
  std::vector<int> color(at(n), -1);
  std::vector<int> seen;  // seen[c] == i marks colour c as taken by a neighbour of i
  std::vector<std::vector<int>> colors;
  for (int i = 0; i < n; ++i) {
    for (int k = A.row_start()[at(i)]; k < A.row_start()[at(i) + 1]; ++k) {
      const int c = color[at(A.cols()[at(k)])];
      if (c >= 0) seen[at(c)] = i;
    }
    int c = 0;
    while (c < static_cast<int>(seen.size()) && seen[at(c)] == i) ++c;
    if (c == static_cast<int>(seen.size())) {
      seen.push_back(-1);
      colors.emplace_back();
    }
    color[at(i)] = c;
    colors[at(c)].push_back(i);
  }
  return colors;
}

// Inverse of a diagonal block; a singular block falls back to the inverse of its diagonal.
Mat3 invert_block(const Mat3& D) {
  Mat3 inv;
  bool ok = false;
  D.computeInverseWithCheck(inv, ok, 1e-300);
  if (!ok || !inv.allFinite()) {
    inv.setZero();
    for (int k = 0; k < 3; ++k) inv(k, k) = D(k, k) != 0.0 ? 1.0 / D(k, k) : 1.0;
  }
  return inv;
}

}  // namespace

Amg::Amg(AmgOptions options) : options_(options) {}

void Amg::setup_structure(const BlockMatrix& A) {
  std::vector<std::pair<int, int>> edges;
  for (int i = 0; i < A.block_rows(); ++i)
    for (int k = A.row_start()[at(i)]; k < A.row_start()[at(i) + 1]; ++k)
      if (A.cols()[at(k)] > i) edges.emplace_back(i, A.cols()[at(k)]);
  setup_structure(A, edges);
}

void Amg::setup_structure(const BlockMatrix& A, const std::vector<std::pair<int, int>>& edges,
                          const std::vector<std::vector<int>>& groups) {
  const int n = A.block_rows();
  std::vector<int> group_of(at(n), -1);
  std::vector<std::vector<int>> members;  // the groups, each increasing
  for (const std::vector<int>& g : groups) {
    if (g.size() < 2 || static_cast<int>(g.size()) > kMaxGroup)
      throw std::invalid_argument("Amg: a group has " + std::to_string(g.size()) +
                                  " nodes, expected 2 to " + std::to_string(kMaxGroup));
    std::vector<int> nodes = g;
    std::sort(nodes.begin(), nodes.end());
    for (int i : nodes) {
      if (i < 0 || i >= n || group_of[at(i)] >= 0)
        throw std::invalid_argument("Amg: group node " + std::to_string(i) +
                                    " is out of range or in two groups");
      group_of[at(i)] = static_cast<int>(members.size());
    }
    members.push_back(std::move(nodes));
  }
  setup_structure(A, edges, options_.aggregate_groups && !members.empty() ? &group_of : nullptr);
  if (!options_.relax_groups) return;
  const BlockMatrix& A0 = levels_[0].A;
  group_nodes_ = std::move(members);
  group_blocks_.assign(group_nodes_.size(), {});
  for (std::size_t g = 0; g < group_nodes_.size(); ++g) {
    const std::vector<int>& m = group_nodes_[g];
    for (int p : m)
      for (int q : m) group_blocks_[g].push_back(A0.find(p, q));
  }
  group_inv_.assign(group_nodes_.size(), Eigen::MatrixXd());
  pair_.assign(group_nodes_.size(), {-1, -1, -1, -1});
  pair_inv_.assign(36 * group_nodes_.size(), 0.0);
  for (std::size_t g = 0; g < group_nodes_.size(); ++g)
    if (group_nodes_[g].size() == 2)
      pair_[g] = {group_nodes_[g][0], group_nodes_[g][1], group_blocks_[g][1], group_blocks_[g][2]};
  // Colour the units in order of their first node: no two coupled units share a colour.
  std::vector<int> color(at(n), -1);
  std::vector<int> seen;
  unit_colors_.clear();
  for (int i = 0; i < n; ++i) {
    const int g = group_of[at(i)];
    if (g >= 0 && group_nodes_[at(g)].front() != i) continue;
    const std::vector<int> single{i};
    const std::vector<int>& members = g >= 0 ? group_nodes_[at(g)] : single;
    for (int m : members)
      for (int k = A0.row_start()[at(m)]; k < A0.row_start()[at(m) + 1]; ++k) {
        const int c = color[at(A0.cols()[at(k)])];
        if (c >= 0) seen[at(c)] = i;
      }
    int c = 0;
    while (c < static_cast<int>(seen.size()) && seen[at(c)] == i) ++c;
    if (c == static_cast<int>(seen.size())) {
      seen.push_back(-1);
      unit_colors_.emplace_back();
    }
    for (int m : members) color[at(m)] = c;
    unit_colors_[at(c)].push_back(g >= 0 ? -1 - g : i);
  }
}

void Amg::invert_groups() {
  const Level& f = levels_[0];
  const BlockMatrix& A0 = f.A;
  tbb::parallel_for(std::size_t(0), group_nodes_.size(), [&](std::size_t g) {
    const std::vector<int>& m = group_nodes_[g];
    const int k = static_cast<int>(m.size());
    Eigen::MatrixXd M = Eigen::MatrixXd::Zero(3 * k, 3 * k);
    for (int p = 0; p < k; ++p)
      for (int q = 0; q < k; ++q) {
        const int b = group_blocks_[g][at(p * k + q)];
        if (b >= 0) M.block<3, 3>(3 * p, 3 * q) = A0.block(b);
      }
    // Fixed members: decoupled identity rows, zeroed in the inverse (they stay at zero).
    for (int p = 0; p < k; ++p) {
      if (!f.fixed[at(m[at(p)])]) continue;
      M.block(3 * p, 0, 3, 3 * k).setZero();
      M.block(0, 3 * p, 3 * k, 3).setZero();
      M.block<3, 3>(3 * p, 3 * p).setIdentity();
    }
    Eigen::LDLT<Eigen::MatrixXd> ldlt(M);
    Eigen::MatrixXd inv = ldlt.solve(Eigen::MatrixXd::Identity(3 * k, 3 * k));
    if (ldlt.info() != Eigen::Success || !inv.allFinite()) {
      // A singular group falls back to its members' own diagonal blocks.
      inv.setZero();
      for (int p = 0; p < k; ++p) inv.block<3, 3>(3 * p, 3 * p) = f.dinv[at(m[at(p)])];
    }
    for (int p = 0; p < k; ++p) {
      if (!f.fixed[at(m[at(p)])]) continue;
      inv.block(3 * p, 0, 3, 3 * k).setZero();
      inv.block(0, 3 * p, 3 * k, 3).setZero();
    }
    if (k == 2)
      std::copy(inv.data(), inv.data() + 36,
                pair_inv_.begin() + static_cast<std::ptrdiff_t>(36 * g));
    else
      group_inv_[g] = std::move(inv);
  });
}

void Amg::setup_structure(const BlockMatrix& A, const std::vector<std::pair<int, int>>& edges) {
  setup_structure(A, edges, nullptr);
}

void Amg::setup_structure(const BlockMatrix& A, const std::vector<std::pair<int, int>>& edges,
                          const std::vector<int>* group_of) {
  group_nodes_.clear();
  group_blocks_.clear();
  group_inv_.clear();
  pair_.clear();
  pair_inv_.clear();
  unit_colors_.clear();
  const int nb = options_.rotations ? 2 : 1;  // coarse block rows per aggregate
  levels_.clear();
  levels_.emplace_back();
  levels_[0].n = A.block_rows();
  std::vector<std::pair<int, int>> graph_edges = edges;
  build_fine_level(A, edges);
  const BlockMatrix* Af = &levels_[0].A;
  while (true) {
    const std::size_t l = levels_.size() - 1;
    const int n = levels_[l].n;
    reset_level(levels_[l], *Af);
    if (n <= options_.coarse_size || static_cast<int>(levels_.size()) >= options_.max_levels) break;

    // Aggregate the graph nodes (each holding per_super consecutive block rows); stop if
    // coarsening stalls (a graph with no edges left, say).
    const int per = levels_[l].per_super;
    const int n_graph = n / per;
    std::vector<int> graph_agg;
    int nc = 0;
    if (l == 0 && per == 1 && group_of != nullptr) {
      nc = aggregate_units(n_graph, graph_edges, *group_of, graph_agg);
    } else {
      nc = aggregate_graph(make_graph(n_graph, graph_edges), graph_agg);
    }
    if (nc == 0 || nc * nb > (9 * n) / 10) break;

    Level& f = levels_[l];
    f.aggregate.resize(at(n));
    for (int i = 0; i < n; ++i) f.aggregate[at(i)] = graph_agg[at(i / per)];
    f.T.assign(at(n), Mat36::Zero());
    list_members(f, nc);
    build_prolongation_pattern(f, *Af, nc);
    build_product_pattern(f, *Af, nc);
    Level c;
    c.n = nb * nc;
    c.per_super = nb;
    build_coarse_pattern(f, nc, nb, c);
    locate_coarse_products(f, c, nc, nb);
    f.p_val.assign(f.p_agg.size() * at(9 * nb), 0.0);
    f.ap_val.assign(f.ap_agg.size() * at(9 * nb), 0.0);
    c.dead.assign(at(c.n), Vec3::Zero());

    std::vector<std::pair<int, int>> coarse_edges = coarse_graph_edges(graph_edges, graph_agg);
    levels_.push_back(std::move(c));
    graph_edges = std::move(coarse_edges);
    Af = &levels_.back().A;
  }
  const int nc = levels_.back().n;
  coarse_dense_.setZero(3 * nc, 3 * nc);
  coarse_ok_ = false;
}

void Amg::build_fine_level(const BlockMatrix& A, const std::vector<std::pair<int, int>>& edges) {
  // Level 0 keeps only A's blocks along graph edges; the rest (hinge wing tips, light
  // couplings) are dropped onto the diagonal in setup_numeric, which halves the smoother's
  // work and leaves a matrix Ã ⪰ A that is as good a preconditioner.
  levels_[0].A.build_pattern(A.block_rows(), edges);
  fine_map_.resize(static_cast<std::size_t>(A.num_blocks()));
  // Both rows are sorted: one merge per row finds where each of A's blocks went.
  const BlockMatrix& A0 = levels_[0].A;
  for (int i = 0; i < A.block_rows(); ++i) {
    int q = A0.row_start()[at(i)];
    const int q_end = A0.row_start()[at(i) + 1];
    for (int k = A.row_start()[at(i)]; k < A.row_start()[at(i) + 1]; ++k) {
      const int j = A.cols()[at(k)];
      while (q < q_end && A0.cols()[at(q)] < j) ++q;
      fine_map_[at(k)] = q < q_end && A0.cols()[at(q)] == j ? q : -1;
    }
  }
}

void Amg::reset_level(Level& f, const BlockMatrix& Af) {
  const int n = f.n;
  f.fixed.assign(at(n), 0);
  if (f.dead.empty()) f.dead.assign(at(n), Vec3::Zero());
  f.dinv.assign(at(n), Mat3::Zero());
  f.B.assign(at(n), Mat36::Zero());
  f.colors = color_nodes(Af);
  f.b.setZero(3 * n);
  f.x.setZero(3 * n);
  f.r.setZero(3 * n);
}

void Amg::list_members(Level& f, int nc) {
  // Members of each aggregate, by counting sort (keeps them increasing).
  const int n = f.n;
  const std::vector<int>& agg = f.aggregate;
  f.member_start.assign(at(nc) + 1, 0);
  for (int i = 0; i < n; ++i) ++f.member_start[at(agg[at(i)]) + 1];
  for (int J = 0; J < nc; ++J) f.member_start[at(J) + 1] += f.member_start[at(J)];
  f.members.resize(at(n));
  std::vector<int> fill(f.member_start.begin(), f.member_start.end() - 1);
  for (int i = 0; i < n; ++i) f.members[at(fill[at(agg[at(i)])]++)] = i;
}

void Amg::build_prolongation_pattern(Level& f, const BlockMatrix& Af, int nc) const {
  // Pattern of P: a row's own aggregate, or (smoothed) every aggregate its blocks reach.
  const int n = f.n;
  const std::vector<int>& agg = f.aggregate;
  f.p_start.assign(at(n) + 1, 0);
  f.p_agg.clear();
  f.p_row.clear();
  f.tent_slot.assign(at(Af.num_blocks()), -1);
  std::vector<int> reach;
  for (int i = 0; i < n; ++i) {
    reach.clear();
    if (options_.smoothed) {
      for (int k = Af.row_start()[at(i)]; k < Af.row_start()[at(i) + 1]; ++k)
        reach.push_back(agg[at(Af.cols()[at(k)])]);
      std::sort(reach.begin(), reach.end());
      reach.erase(std::unique(reach.begin(), reach.end()), reach.end());
    } else {
      reach.push_back(agg[at(i)]);
    }
    const int base = static_cast<int>(f.p_agg.size());
    for (int K : reach) {
      f.p_agg.push_back(K);
      f.p_row.push_back(i);
    }
    f.p_start[at(i) + 1] = static_cast<int>(f.p_agg.size());
    if (options_.smoothed)
      for (int k = Af.row_start()[at(i)]; k < Af.row_start()[at(i) + 1]; ++k)
        f.tent_slot[at(k)] = base + static_cast<int>(std::lower_bound(reach.begin(), reach.end(),
                                                                      agg[at(Af.cols()[at(k)])]) -
                                                     reach.begin());
  }
  const int np = static_cast<int>(f.p_agg.size());
  // Transpose of P's pattern: the entries on each aggregate, by row.
  f.pt_start.assign(at(nc) + 1, 0);
  for (int e = 0; e < np; ++e) ++f.pt_start[at(f.p_agg[at(e)]) + 1];
  for (int J = 0; J < nc; ++J) f.pt_start[at(J) + 1] += f.pt_start[at(J)];
  f.pt_entry.resize(at(np));
  std::vector<int> fill(f.pt_start.begin(), f.pt_start.end() - 1);
  for (int e = 0; e < np; ++e) f.pt_entry[at(fill[at(f.p_agg[at(e)])]++)] = e;
}

void Amg::build_product_pattern(Level& f, const BlockMatrix& Af, int nc) {
  // Pattern of A·P: per row, the aggregates reached through its blocks' P rows.
  const int n = f.n;
  f.ap_start.assign(at(n) + 1, 0);
  f.ap_dest_start.assign(at(n) + 1, 0);
  f.ap_agg.clear();
  f.ap_dest.clear();
  // Each aggregate once per row (marked with the row), sorted; then where each product
  // of the row goes among them.
  std::vector<int> reach;
  std::vector<int> seen(at(nc), -1), where(at(nc), -1);
  for (int i = 0; i < n; ++i) {
    reach.clear();
    for (int k = Af.row_start()[at(i)]; k < Af.row_start()[at(i) + 1]; ++k) {
      const int j = Af.cols()[at(k)];
      for (int e = f.p_start[at(j)]; e < f.p_start[at(j) + 1]; ++e) {
        const int K = f.p_agg[at(e)];
        if (seen[at(K)] == i) continue;
        seen[at(K)] = i;
        reach.push_back(K);
      }
    }
    std::sort(reach.begin(), reach.end());
    const int base = static_cast<int>(f.ap_agg.size());
    for (std::size_t r = 0; r < reach.size(); ++r) where[at(reach[r])] = static_cast<int>(r);
    f.ap_agg.insert(f.ap_agg.end(), reach.begin(), reach.end());
    f.ap_start[at(i) + 1] = static_cast<int>(f.ap_agg.size());
    for (int k = Af.row_start()[at(i)]; k < Af.row_start()[at(i) + 1]; ++k) {
      const int j = Af.cols()[at(k)];
      for (int e = f.p_start[at(j)]; e < f.p_start[at(j) + 1]; ++e)
        f.ap_dest.push_back(base + where[at(f.p_agg[at(e)])]);
    }
    f.ap_dest_start[at(i) + 1] = static_cast<int>(f.ap_dest.size());
  }
}

void Amg::build_coarse_pattern(const Level& f, int nc, int nb, Level& c) {
  // Coarse pattern: aggregates J, K are coupled where a row with a P entry on J has an
  // A·P entry on K; every pair fills nb×nb blocks.
  std::vector<std::vector<int>> coarse_cols(at(nc));
  std::vector<int> seen(at(nc), -1);
  for (int J = 0; J < nc; ++J) {
    std::vector<int>& cols = coarse_cols[at(J)];
    for (int g = f.pt_start[at(J)]; g < f.pt_start[at(J) + 1]; ++g) {
      const int i = f.p_row[at(f.pt_entry[at(g)])];
      for (int q = f.ap_start[at(i)]; q < f.ap_start[at(i) + 1]; ++q) {
        const int K = f.ap_agg[at(q)];
        if (seen[at(K)] == J) continue;
        seen[at(K)] = J;
        cols.push_back(K);
      }
    }
    std::sort(cols.begin(), cols.end());
  }
  std::vector<std::pair<int, int>> pairs;
  for (int J = 0; J < nc; ++J)
    for (int K : coarse_cols[at(J)])
      for (int a = 0; a < nb; ++a)
        for (int b = 0; b < nb; ++b)
          if (nb * J + a < nb * K + b) pairs.emplace_back(nb * J + a, nb * K + b);
  c.A.build_pattern(c.n, std::move(pairs));
}

void Amg::locate_coarse_products(Level& f, const Level& c, int nc, int nb) {
  // Where each product lands in the coarse matrix: c.A.find for every one, read from the
  // coarse rows of J laid out by column (stamped with the row) instead of searched.
  f.ac_start.assign(at(nc) + 1, 0);
  f.ac_dest.clear();
  std::vector<int> slot(at(nb) * at(c.n), -1), stamp(at(nb) * at(c.n), -1);
  for (int J = 0; J < nc; ++J) {
    for (int a = 0; a < nb; ++a) {
      const int row = nb * J + a;
      for (int k = c.A.row_start()[at(row)]; k < c.A.row_start()[at(row) + 1]; ++k) {
        const std::size_t at_col = at(a) * at(c.n) + at(c.A.cols()[at(k)]);
        slot[at_col] = k;
        stamp[at_col] = row;
      }
    }
    for (int g = f.pt_start[at(J)]; g < f.pt_start[at(J) + 1]; ++g) {
      const int i = f.p_row[at(f.pt_entry[at(g)])];
      for (int q = f.ap_start[at(i)]; q < f.ap_start[at(i) + 1]; ++q)
        for (int a = 0; a < nb; ++a)
          for (int b = 0; b < nb; ++b) {
            const std::size_t at_col = at(a) * at(c.n) + at(nb * f.ap_agg[at(q)] + b);
            f.ac_dest.push_back(stamp[at_col] == nb * J + a ? slot[at_col] : -1);
          }
    }
    f.ac_start[at(J) + 1] = static_cast<int>(f.ac_dest.size());
  }
}

const BlockMatrix& Amg::matrix(int l) const { return levels_[at(l)].A; }

// The smoother's copy holds the same rows in sweep order and multiplies them faster; a level
// without one (Jacobi smoothing) multiplies its own rows.
Index Amg::sweep_row(int l, Index k) const {
  const Level& f = levels_[at(l)];
  return f.S.block_rows() == f.n ? f.order[at(k)] : k;
}

Vec3 Amg::sweep_product(int l, Index k, const Eigen::VectorXd& x) const {
  const Level& f = levels_[at(l)];
  return f.S.block_rows() == f.n ? f.S.multiply_row(static_cast<int>(k), x)
                                 : matrix(l).multiply_row(static_cast<int>(k), x);
}

double Amg::spectral_radius(int l) const {
  // Power iteration on D⁻¹A (free rows) from a fixed, deterministic start; a dozen steps
  // get within a few per cent, which is all the damping weight needs.
  const Level& f = levels_[at(l)];
  const Index n = f.n;
  Eigen::VectorXd v(3 * n), w(3 * n);
  for_rows(n, [&](Index i) {
    for (int k = 0; k < 3; ++k)
      v[3 * i + k] =
          f.fixed[at(i)] ? 0.0 : 1.0 + 0.5 * std::sin(0.7 * static_cast<double>(3 * i + k));
  });
  auto norm = [&](const Eigen::VectorXd& u) {
    return std::sqrt(parallel_sum(n, [&](Index i) { return u.segment<3>(3 * i).squaredNorm(); }));
  };
  double rho = 0.0;
  double vn = norm(v);
  for (int it = 0; it < 12 && vn > 0.0; ++it) {
    for_rows(n, [&](Index k) {
      const Index i = sweep_row(l, k);
      w.segment<3>(3 * i) = f.dinv[at(i)] * sweep_product(l, k, v) / vn;
    });
    const double wn = norm(w);
    rho = wn;
    v.swap(w);
    vn = wn;
  }
  return rho > 0.0 && std::isfinite(rho) ? rho : 1.0;
}

template <int NB>
void Amg::numeric_transfer(int l) {
  constexpr int W = 3 * NB;  // columns of a P block
  using MatP = Eigen::Matrix<double, 3, W>;
  using MatC = Eigen::Matrix<double, W, W>;
  Level& f = levels_[at(l)];
  Level& c = levels_[at(l) + 1];
  const BlockMatrix& Af = matrix(l);
  auto pv = [&](int e) { return Eigen::Map<MatP>(f.p_val.data() + at(e) * (3 * W)); };
  auto apv = [&](int q) { return Eigen::Map<MatP>(f.ap_val.data() + at(q) * (3 * W)); };

  // P = (I − ω D⁻¹A) T row by row (free rows; T and D⁻¹ are zero on fixed ones), or T.
  if (options_.smoothed) {
    const double omega = options_.prolongation_weight / spectral_radius(l);
    for_rows(f.n, [&](Index i) {
      for (int e = f.p_start[at(i)]; e < f.p_start[at(i) + 1]; ++e) pv(e).setZero();
      for (int k = Af.row_start()[at(i)]; k < Af.row_start()[at(i) + 1]; ++k)
        pv(f.tent_slot[at(k)]).noalias() +=
            Af.block(k) * f.T[at(Af.cols()[at(k)])].template leftCols<W>();
      const Mat3 wd = omega * f.dinv[at(i)];
      for (int e = f.p_start[at(i)]; e < f.p_start[at(i) + 1]; ++e) {
        MatP Pe = -(wd * pv(e));
        if (f.p_agg[at(e)] == f.aggregate[at(i)]) Pe += f.T[at(i)].template leftCols<W>();
        pv(e) = Pe;
      }
    });
  } else {
    for_rows(f.n, [&](Index i) { pv(f.p_start[at(i)]) = f.T[at(i)].template leftCols<W>(); });
  }

  // A·P by rows.
  for_rows(f.n, [&](Index i) {
    for (int q = f.ap_start[at(i)]; q < f.ap_start[at(i) + 1]; ++q) apv(q).setZero();
    int d = f.ap_dest_start[at(i)];
    for (int k = Af.row_start()[at(i)]; k < Af.row_start()[at(i) + 1]; ++k) {
      const int j = Af.cols()[at(k)];
      for (int e = f.p_start[at(j)]; e < f.p_start[at(j) + 1]; ++e)
        apv(f.ap_dest[at(d++)]).noalias() += Af.block(k) * pv(e);
    }
  });

  // Pᵀ(A·P) by coarse rows: aggregate J sums over the rows where P has an entry on J.
  const int nc = c.n / NB;
  for_rows(nc, [&](Index J) {
    for (int a = 0; a < NB; ++a) {
      const int I = NB * static_cast<int>(J) + a;
      for (int k = c.A.row_start()[at(I)]; k < c.A.row_start()[at(I) + 1]; ++k)
        c.A.block(k).setZero();
    }
    int d = f.ac_start[at(J)];
    for (int g = f.pt_start[at(J)]; g < f.pt_start[at(J) + 1]; ++g) {
      const int e = f.pt_entry[at(g)];
      const int i = f.p_row[at(e)];
      for (int q = f.ap_start[at(i)]; q < f.ap_start[at(i) + 1]; ++q) {
        const MatC S = pv(e).transpose() * apv(q);
        for (int a = 0; a < NB; ++a)
          for (int b = 0; b < NB; ++b)
            c.A.block(f.ac_dest[at(d++)]) += S.template block<3, 3>(3 * a, 3 * b);
      }
    }
  });
}

template <int NB>
void Amg::restrict_residual(int l) const {
  constexpr int W = 3 * NB;
  using MatP = Eigen::Matrix<double, 3, W>;
  const Level& f = levels_[at(l)];
  const Level& c = levels_[at(l) + 1];
  for_rows(c.n / NB, [&](Index J) {
    Eigen::Matrix<double, W, 1> s = Eigen::Matrix<double, W, 1>::Zero();
    for (int g = f.pt_start[at(J)]; g < f.pt_start[at(J) + 1]; ++g) {
      const int e = f.pt_entry[at(g)];
      s.noalias() += Eigen::Map<const MatP>(f.p_val.data() + at(e) * (3 * W)).transpose() *
                     f.r.template segment<3>(3 * f.p_row[at(e)]);
    }
    c.b.template segment<W>(W * J) = s;
  });
}

template <int NB>
void Amg::prolong_correction(int l, Eigen::VectorXd& x) const {
  constexpr int W = 3 * NB;
  using MatP = Eigen::Matrix<double, 3, W>;
  const Level& f = levels_[at(l)];
  const Level& c = levels_[at(l) + 1];
  const double w = options_.coarse_scale;
  for_rows(f.n, [&](Index i) {
    Vec3 s = Vec3::Zero();
    for (int e = f.p_start[at(i)]; e < f.p_start[at(i) + 1]; ++e)
      s.noalias() += Eigen::Map<const MatP>(f.p_val.data() + at(e) * (3 * W)) *
                     c.x.template segment<W>(W * f.p_agg[at(e)]);
    x.template segment<3>(3 * i) += w * s;
  });
}

void Amg::fill_fine(const BlockMatrix& A, const std::vector<char>& fixed) {
  // Level-0 operator Ã: A's blocks on the kept pattern; a dropped block B_ij (free j) adds
  // ‖B_ij‖_F·I to the diagonal, so [[cI, −B], [−Bᵀ, cI]] ⪰ 0 makes Ã_ff ⪰ A_ff.
  BlockMatrix& A0 = levels_[0].A;
  for_rows(A.block_rows(), [&](Index i) {
    for (int k = A0.row_start()[at(i)]; k < A0.row_start()[at(i) + 1]; ++k) A0.block(k).setZero();
    double dropped = 0.0;
    for (int k = A.row_start()[at(i)]; k < A.row_start()[at(i) + 1]; ++k) {
      const int k0 = fine_map_[at(k)];
      if (k0 >= 0) {
        A0.block(k0) = A.block(k);
      } else if (!fixed[at(A.cols()[at(k)])]) {
        dropped += A.block(k).norm();
      }
    }
    A0.block(A0.diagonal(static_cast<int>(i))).diagonal().array() += dropped;
  });
}

void Amg::gather_smoothing_rows(int l) {
  Level& f = levels_[at(l)];
  if (options_.smoother != AmgOptions::Smoother::GaussSeidel || l + 1 == num_levels()) return;
  // The sweep order is fixed by the structure (setup_structure starts from empty levels).
  const bool fresh = f.order.empty();
  if (fresh) {
    f.color_start.assign(1, 0);
    if (l == 0 && !group_nodes_.empty()) {
      unit_rows_.assign(unit_colors_.size(), {});
      for (std::size_t c = 0; c < unit_colors_.size(); ++c) {
        for (int unit : unit_colors_[c]) {
          unit_rows_[c].push_back(static_cast<int>(f.order.size()));
          if (unit >= 0) {
            f.order.push_back(unit);
          } else {
            const std::vector<int>& m = group_nodes_[at(-1 - unit)];
            f.order.insert(f.order.end(), m.begin(), m.end());
          }
        }
        f.color_start.push_back(static_cast<int>(f.order.size()));
      }
    } else {
      for (const std::vector<int>& nodes : f.colors) {
        f.order.insert(f.order.end(), nodes.begin(), nodes.end());
        f.color_start.push_back(static_cast<int>(f.order.size()));
      }
    }
  }
  f.S.gather_rows(f.A, f.order, !fresh);
}

void Amg::refresh_fine(const BlockMatrix& A, const std::vector<char>& fixed) {
  fill_fine(A, fixed);
  gather_smoothing_rows(0);
  Level& f = levels_[0];
  for_rows(f.n, [&](Index i) {
    f.dinv[at(i)] = f.fixed[at(i)] ? Mat3(Mat3::Zero())
                                   : invert_block(f.A.block(f.A.diagonal(static_cast<int>(i))));
  });
  invert_groups();
}

void Amg::setup_numeric(const BlockMatrix& A, const std::vector<char>& fixed,
                        const Points3& positions) {
  const int nb = options_.rotations ? 2 : 1;
  const int L = num_levels();

  fill_fine(A, fixed);
  set_near_null_space(fixed, positions);

  for (int l = 0; l < L; ++l) {
    setup_smoother(l);
    if (l == 0) invert_groups();
    if (l + 1 == L) break;
    tentative_prolongation(l);

    if (nb == 1) {
      numeric_transfer<1>(l);
    } else {
      numeric_transfer<2>(l);
    }
  }
  factor_coarsest();
}

void Amg::set_near_null_space(const std::vector<char>& fixed, const Points3& positions) {
  // Near-null space of level 0: translations, and rotations about the centroid.
  Level& f = levels_[0];
  f.fixed = fixed;
  const Vec3 centre =
      options_.rotations ? Vec3(positions.colwise().mean().transpose()) : Vec3::Zero();
  for_rows(f.n, [&](Index i) {
    Mat36& B = f.B[at(i)];
    B.setZero();
    B.leftCols<3>().setIdentity();
    if (!options_.rotations) return;
    const Vec3 d = positions.row(i).transpose() - centre;
    // Column 3 + k is e_k × d.
    B.col(3) << 0.0, -d.z(), d.y();
    B.col(4) << d.z(), 0.0, -d.x();
    B.col(5) << -d.y(), d.x(), 0.0;
  });
}

void Amg::setup_smoother(int l) {
  Level& f = levels_[at(l)];
  const BlockMatrix& Af = matrix(l);
  // A decoupled unit diagonal on unknowns no coarse basis function reaches.
  if (l > 0) {
    for_rows(f.n, [&](Index i) {
      f.A.block(f.A.diagonal(static_cast<int>(i))).diagonal() += f.dead[at(i)];
    });
  }
  gather_smoothing_rows(l);
  for_rows(f.n, [&](Index i) {
    if (f.fixed[at(i)]) {
      f.dinv[at(i)].setZero();
    } else {
      f.dinv[at(i)] = invert_block(Af.block(Af.diagonal(static_cast<int>(i))));
    }
  });
}

void Amg::tentative_prolongation(int l) {
  const int nb = options_.rotations ? 2 : 1;
  const int ncol = 3 * nb;
  Level& f = levels_[at(l)];
  Level& c = levels_[at(l) + 1];
  const int nc = c.n / nb;

  // Tentative prolongation: per aggregate, modified Gram–Schmidt (twice, for accuracy) on
  // the members' rows of B, fixed rows zeroed, gives T. The factor R is the coarse near-null
  // space.
  for_rows(nc, [&](Index J) {
    const int m0 = f.member_start[at(J)], m1 = f.member_start[at(J) + 1];
    for (int m = m0; m < m1; ++m) {
      const int i = f.members[at(m)];
      if (f.fixed[at(i)]) {
        f.T[at(i)].setZero();
      } else {
        f.T[at(i)] = f.B[at(i)];
      }
    }
    Eigen::Matrix<double, 6, 6> R = Eigen::Matrix<double, 6, 6>::Zero();
    for (int a = 0; a < ncol; ++a) {
      double before = 0.0;
      for (int m = m0; m < m1; ++m) before += f.T[at(f.members[at(m)])].col(a).squaredNorm();
      for (int pass = 0; pass < 2; ++pass)
        for (int b = 0; b < a; ++b) {
          double dot = 0.0;
          for (int m = m0; m < m1; ++m) {
            const Mat36& Pi = f.T[at(f.members[at(m)])];
            dot += Pi.col(b).dot(Pi.col(a));
          }
          R(b, a) += dot;
          for (int m = m0; m < m1; ++m) {
            Mat36& Pi = f.T[at(f.members[at(m)])];
            Pi.col(a) -= dot * Pi.col(b);
          }
        }
      double after = 0.0;
      for (int m = m0; m < m1; ++m) after += f.T[at(f.members[at(m)])].col(a).squaredNorm();
      // A column (nearly) in the span of the previous ones carries nothing new.
      const bool dead = !(after > 1e-12 * before) || !(after > 0.0);
      const double norm = dead ? 0.0 : std::sqrt(after);
      for (int m = m0; m < m1; ++m) {
        Mat36& Pi = f.T[at(f.members[at(m)])];
        Pi.col(a) = dead ? Vec3(Vec3::Zero()) : Vec3(Pi.col(a) / norm);
      }
      R(a, a) = norm;
      c.dead[at(nb * J + a / 3)](a % 3) = dead ? 1.0 : 0.0;
    }
    for (int q = 0; q < nb; ++q) {
      Mat36& Bc = c.B[at(nb * J + q)];
      Bc.setZero();
      Bc.leftCols(ncol) = R.block(3 * q, 0, 3, ncol);
    }
  });
}

void Amg::factor_coarsest() {
  // Coarsest level: dense Cholesky, with identity rows for fixed nodes.
  const Level& c = levels_.back();
  const BlockMatrix& Ac = matrix(num_levels() - 1);
  coarse_dense_.setZero();
  for (int I = 0; I < c.n; ++I) {
    if (c.fixed[at(I)]) {
      coarse_dense_.block<3, 3>(3 * I, 3 * I).setIdentity();
      continue;
    }
    for (int k = Ac.row_start()[at(I)]; k < Ac.row_start()[at(I) + 1]; ++k) {
      const int J = Ac.cols()[at(k)];
      if (!c.fixed[at(J)]) coarse_dense_.block<3, 3>(3 * I, 3 * J) = Ac.block(k);
    }
  }
  coarse_llt_.compute(coarse_dense_);
  coarse_ok_ = coarse_llt_.info() == Eigen::Success;
}

void Amg::coarse_solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) const {
  const Level& c = levels_.back();
  if (coarse_ok_) {
    x = b;
    coarse_llt_.solveInPlace(x);
  } else {
    for (int I = 0; I < c.n; ++I) x.segment<3>(3 * I) = c.dinv[at(I)] * b.segment<3>(3 * I);
  }
  for (int I = 0; I < c.n; ++I)
    if (c.fixed[at(I)]) x.segment<3>(3 * I).setZero();
}

void Amg::smooth(int l, const Eigen::VectorXd& b, Eigen::VectorXd& x, bool forward) const {
  const Level& f = levels_[at(l)];
  const BlockMatrix& A = matrix(l);
  if (options_.smoother == AmgOptions::Smoother::Jacobi) {
    const double w = options_.jacobi_weight;
    for (int sweep = 0; sweep < options_.sweeps; ++sweep) {
      for_rows(f.n, [&](Index i) {
        f.r.segment<3>(3 * i) = b.segment<3>(3 * i) - A.multiply_row(static_cast<int>(i), x);
      });
      for_rows(f.n, [&](Index i) {
        x.segment<3>(3 * i) += w * (f.dinv[at(i)] * f.r.segment<3>(3 * i));
      });
    }
    return;
  }
  // Gauss–Seidel: within one colour no two nodes are coupled, so each update reads only other
  // colours' values.
  if (l == 0 && !group_nodes_.empty()) {
    smooth_units(b, x, forward);
    return;
  }
  const SweepMatrix& S = f.S;
  const int C = static_cast<int>(f.colors.size());
  for (int sweep = 0; sweep < options_.sweeps; ++sweep) {
    for (int cc = 0; cc < C; ++cc) {
      const int c = forward ? cc : C - 1 - cc;
      const int k0 = f.color_start[at(c)];
      for_rows(f.color_start[at(c) + 1] - k0, [&](Index q) {
        const int k = k0 + static_cast<int>(q);  // row k of S is block row i of A
        const int i = f.order[at(k)];
        if (f.fixed[at(i)]) return;
        // b − Σ_{j≠i} A_ij x_j, as the full row product plus the diagonal term (no branch).
        const Vec3 xi = x.segment<3>(3 * i);
        const Vec3 s =
            b.segment<3>(3 * i) - S.multiply_row(k, x) + S.multiply_block(S.diagonal(k), xi);
        x.segment<3>(3 * i) = f.dinv[at(i)] * s;
      });
    }
  }
}

void Amg::smooth_units(const Eigen::VectorXd& b, Eigen::VectorXd& x, bool forward) const {
  const Level& f = levels_[0];
  const BlockMatrix& A = f.A;
  const SweepMatrix& S = f.S;  // unit u of colour c starts at row unit_rows_[c][u] of S
  using Work = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 3 * kMaxGroup, 1>;
  // Block k of A's row i, where it lies in S's row r.
  const auto in_s = [&](int k, int i, int r) {
    return k < 0 ? -1 : S.row_start()[at(r)] + (k - A.row_start()[at(i)]);
  };
  const int C = static_cast<int>(unit_colors_.size());
  for (int sweep = 0; sweep < options_.sweeps; ++sweep) {
    for (int cc = 0; cc < C; ++cc) {
      const int c = forward ? cc : C - 1 - cc;
      const std::vector<int>& units = unit_colors_[at(c)];
      const std::vector<int>& rows = unit_rows_[at(c)];
      for_rows(static_cast<Index>(units.size()), [&](Index u) {
        const int unit = units[at(u)];
        const int r = rows[at(u)];
        if (unit >= 0) {
          const int i = unit;
          if (f.fixed[at(i)]) return;
          const Vec3 xi = x.segment<3>(3 * i);
          const Vec3 s =
              b.segment<3>(3 * i) - S.multiply_row(r, x) + S.multiply_block(S.diagonal(r), xi);
          x.segment<3>(3 * i) = f.dinv[at(i)] * s;
          return;
        }
        // A group: b − Σ_{j outside} A_ij x_j for each member, then all members at once.
        const std::size_t g = at(-1 - unit);
        const std::array<int, 4>& pair = pair_[g];
        if (pair[0] >= 0) {  // two layers: flat arrays, fixed-size 6×6 arithmetic
          const int i = pair[0], j = pair[1];
          const int bij = in_s(pair[2], i, r), bji = in_s(pair[3], j, r + 1);
          // b − Σ A x over the rows' blocks outside the pair (its own four are in the inverse).
          Eigen::Matrix<double, 6, 1> s2;
          s2.head<3>() = b.segment<3>(3 * i) - S.multiply_row_except(r, x, S.diagonal(r), bij);
          s2.tail<3>() =
              b.segment<3>(3 * j) - S.multiply_row_except(r + 1, x, S.diagonal(r + 1), bji);
          const Eigen::Matrix<double, 6, 1> y2 =
              Eigen::Map<const Eigen::Matrix<double, 6, 6>>(pair_inv_.data() + 36 * g) * s2;
          if (!f.fixed[at(i)]) x.segment<3>(3 * i) = y2.head<3>();
          if (!f.fixed[at(j)]) x.segment<3>(3 * j) = y2.tail<3>();
          return;
        }
        const std::vector<int>& m = group_nodes_[g];
        const int k = static_cast<int>(m.size());
        Work s(3 * k), y(3 * k);
        for (int p = 0; p < k; ++p) {
          Vec3 sp = b.segment<3>(3 * m[at(p)]) - S.multiply_row(r + p, x);
          for (int q = 0; q < k; ++q) {
            const int blk = group_blocks_[g][at(p * k + q)];
            if (blk >= 0) sp += A.block(blk) * x.segment<3>(3 * m[at(q)]);
          }
          s.segment<3>(3 * p) = sp;
        }
        y.noalias() = group_inv_[g] * s;
        for (int p = 0; p < k; ++p)
          if (!f.fixed[at(m[at(p)])]) x.segment<3>(3 * m[at(p)]) = y.segment<3>(3 * p);
      });
    }
  }
}

void Amg::cycle(int l, const Eigen::VectorXd& b, Eigen::VectorXd& x) const {
  if (l + 1 == num_levels()) {
    coarse_solve(b, x);
    return;
  }
  const Level& f = levels_[at(l)];
  const Level& c = levels_[at(l) + 1];

  // Pre-smooth from zero.
  x.setZero();
  smooth(l, b, x, true);

  // Restrict the residual: r_c = Pᵀ r.
  for_rows(f.n, [&](Index k) {
    const Index i = sweep_row(l, k);
    if (f.fixed[at(i)]) {
      f.r.segment<3>(3 * i).setZero();
    } else {
      f.r.segment<3>(3 * i) = b.segment<3>(3 * i) - sweep_product(l, k, x);
    }
  });
  if (options_.rotations) {
    restrict_residual<2>(l);
  } else {
    restrict_residual<1>(l);
  }

  cycle(l + 1, c.b, c.x);

  // Prolong the correction to the free nodes and post-smooth in reverse colour order, which
  // makes the cycle symmetric.
  if (options_.rotations) {
    prolong_correction<2>(l, x);
  } else {
    prolong_correction<1>(l, x);
  }
  smooth(l, b, x, false);
}

void Amg::apply(const Eigen::VectorXd& r, Eigen::VectorXd& z) const {
  cycle(0, r, z);
  const Level& f = levels_[0];
  for_rows(f.n, [&](Index i) {
    if (f.fixed[at(i)]) z.segment<3>(3 * i).setZero();
  });
}

}  // namespace lamina
