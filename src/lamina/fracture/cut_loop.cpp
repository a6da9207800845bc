#include "lamina/fracture/cut_loop.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <utility>

#include "lamina/fracture/node_tests.hpp"
#include "lamina/fracture/stress_relaxation.hpp"
#include "lamina/physics/sheet_energy.hpp"

namespace lamina {
namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

/// Every node's ratio, kept from one cut to the next: after a cut only the nodes at the
/// vertices it touched and those beside the nodes relaxation moved are tested again
/// (`stale`); the others would give the same test bit for bit. Only the ratios are kept (a
/// whole test is 21 times the size, and a cut carries them all over to the new numbering),
/// exact where they reach 1 and otherwise perhaps a bound below 1 (screened_ratio); the node
/// that cuts is tested again whole.
struct KeptRatios {
  std::vector<std::vector<double>> ratio;  ///< per layer and node
  std::vector<std::vector<char>> stale;    ///< per layer and node: to be tested again
};

/// Every node of every layer tested.
KeptRatios test_all(const SheetData& sheet, FractureOptions::Criterion criterion) {
  const std::size_t num_layers = sheet.layers.size();
  KeptRatios kept{std::vector<std::vector<double>>(num_layers),
                  std::vector<std::vector<char>>(num_layers)};
  for (std::size_t l = 0; l < num_layers; ++l) {
    kept.ratio[l] = cut_ratios(sheet, static_cast<int>(l), criterion);
    kept.stale[l].assign(kept.ratio[l].size(), 0);
  }
  return kept;
}

/// Tests again the nodes flagged stale, clearing the flags. Under "energy" a layer with a
/// stale node is tested whole: its crack tips and their zones are found once, not per node
/// (the entries are the same bit for bit).
void retest_stale(const SheetData& sheet, FractureOptions::Criterion criterion, KeptRatios& kept) {
  for (std::size_t l = 0; l < sheet.layers.size(); ++l) {
    std::vector<char>& stale = kept.stale[l];
    if (criterion == FractureOptions::Criterion::Energy) {
      if (std::find(stale.begin(), stale.end(), 1) == stale.end()) continue;
      kept.ratio[l] = cut_ratios(sheet, static_cast<int>(l), criterion);
      std::fill(stale.begin(), stale.end(), 0);
      continue;
    }
    for (int n = 0; n < sheet.layers[l].num_nodes(); ++n) {
      if (!kept.stale[l][static_cast<std::size_t>(n)]) continue;
      kept.ratio[l][static_cast<std::size_t>(n)] =
          cut_ratio(sheet, static_cast<int>(l), n, criterion);
      kept.stale[l][static_cast<std::size_t>(n)] = 0;
    }
  }
}

/// After a topology change: the ratios of the nodes that continue (sheet.kept) move to their
/// new numbers; the others, and the ones still stale, are flagged to be tested again.
void carry_ratios_over(const SheetData& sheet, KeptRatios& kept) {
  for (std::size_t l = 0; l < sheet.layers.size(); ++l) {
    const auto nn = static_cast<std::size_t>(sheet.layers[l].num_nodes());
    if (sheet.kept.empty()) {  // the sheet was built again: every node is tested again
      kept.ratio[l].assign(nn, 0.0);
      kept.stale[l].assign(nn, 1);
      continue;
    }
    std::vector<double> carried(nn, 0.0);
    std::vector<char> again(nn, 1);
    for (std::size_t n = 0; n < nn; ++n) {
      const int o = sheet.kept[l][n];
      if (o < 0 || kept.stale[l][static_cast<std::size_t>(o)]) continue;
      carried[n] = kept.ratio[l][static_cast<std::size_t>(o)];
      again[n] = 0;
    }
    kept.ratio[l] = std::move(carried);
    kept.stale[l] = std::move(again);
  }
}

/// The node with the largest ratio over 1 among those not refused, over all layers; layer −1
/// when there is none.
std::pair<int, int> strongest_node(const SheetData& sheet, const KeptRatios& kept,
                                   const std::set<std::pair<int, std::int64_t>>& refused) {
  int best_layer = -1, best_node = -1;
  double best_ratio = 0.0;
  for (int l = 0; l < static_cast<int>(sheet.layers.size()); ++l) {
    const auto layer = static_cast<std::size_t>(l);
    for (int n = 0; n < sheet.layers[layer].num_nodes(); ++n) {
      const double r = kept.ratio[layer][static_cast<std::size_t>(n)];
      if (!(r > 1.0) || !(r > best_ratio)) continue;
      const int v = sheet.layers[layer].node_vertex[static_cast<std::size_t>(n)];
      if (refused.count({l, sheet.mesh.vertex_id[static_cast<std::size_t>(v)]})) continue;
      best_ratio = r;
      best_layer = l;
      best_node = n;
    }
  }
  return {best_layer, best_node};
}

/// The cut ops of a node's crack in `layer`: the used halves of the line through it, each
/// long enough not to snap back onto the node. Empty when a half runs too close to a
/// constraint at the vertex (no back-cracking) or no half is used.
std::vector<TopologyOp> crack_ops(const NodeFracture& test, int layer,
                                  const FractureOptions& options) {
  const double min_angle = options.min_crack_angle_deg * M_PI / 180.0;
  std::vector<TopologyOp> ops;
  for (const CrackRay& ray : test.path.ray) {
    if (!ray.used) continue;
    if (ray.constraint_angle < min_angle || !(ray.reach > options.min_vertex_distance)) return {};
    TopologyOp op;
    op.kind = TopologyOp::Kind::Cut;
    op.a = test.path.origin;
    op.b = ray.end;
    op.mask = 1u << layer;
    op.snap = std::max(options.min_vertex_distance, options.snap_fraction * ray.reach);
    ops.push_back(op);
  }
  return ops;
}

/// The faces at a node that relaxation moved (`free`, |N|) have other stresses: their nodes
/// in `layer` are flagged to be tested again.
void mark_moved_faces(const SheetData& sheet, int layer, const std::vector<char>& free,
                      KeptRatios& kept) {
  const auto l = static_cast<std::size_t>(layer);
  const int off = sheet.model.node_offset[l];
  const auto nf = static_cast<std::size_t>(sheet.mesh.num_faces());
  for (std::size_t f = 0; f < nf; ++f) {
    const auto& en = sheet.model.elements[l * nf + f].nodes;
    if (!free[static_cast<std::size_t>(en[0])] && !free[static_cast<std::size_t>(en[1])] &&
        !free[static_cast<std::size_t>(en[2])])
      continue;
    for (int n : en) kept.stale[l][static_cast<std::size_t>(n - off)] = 1;
  }
}

/// Relaxation (paper Eq. 3) of the crack just cut in `layer` through the vertices `ids`;
/// returns the energy it released, J.
double relax_cut(SheetData& sheet, const Scene& scene, int layer,
                 const std::vector<std::int64_t>& ids, KeptRatios& kept, CutLoopReport& report) {
  const std::vector<char> free = relaxation_nodes(sheet.mesh, sheet.model, sheet.held.pinned, layer,
                                                  ids, scene.fracture.relaxation_radius);
  RelaxOptions options;
  options.dt = scene.time.dt();
  const RelaxReport relaxed = relax_stress(sheet.model, free, sheet.state.x, options);
  report.relax_iterations += relaxed.pcg_iterations;
  mark_moved_faces(sheet, layer, free, kept);
  return relaxed.energy_before - relaxed.energy_after;
}

/// Every node flagged to be tested again: under "energy" a cut moves the tips, and with them
/// the zones where only a tip may crack.
void mark_all_stale(KeptRatios& kept) {
  for (std::vector<char>& layer : kept.stale) std::fill(layer.begin(), layer.end(), 1);
}

/// The sheet's kinetic plus elastic energy, J.
double sheet_total_energy(const SheetData& sheet) {
  return sheet_energy(sheet.model, sheet.state.x, sheet.state.v).total();
}

/// When the cracks' fronts reached their vertices (by layer and stable vertex id), s, as the
/// run goes: a cut from a vertex reaches its far end `reach / speed` after it starts, and it
/// starts when the crack reached the vertex, or at the earliest `max(interval, reach /
/// speed)` before the run's time. So within a run a crack runs at most speed × interval, as
/// far as its steps allow; and a step longer than that, which no run could make, is taken
/// once its crack has waited the time it stands for since reaching its vertex. A node no
/// crack has reached (a new crack, or a notch's end) starts at that earliest time.
class CrackFront {
 public:
  CrackFront(const CrackArrivals& arrivals, double now, double interval)
      : now_(now), interval_(interval) {
    for (const CrackArrival& a : arrivals) arrival_[{a.layer, a.vertex_id}] = a.time;
  }

  /// How far the node's crack reaches from it: its longer used half, m.
  static double reach_of(const NodeFracture& test) {
    double reach = 0.0;
    for (const CrackRay& ray : test.path.ray)
      if (ray.used) reach = std::max(reach, (ray.end - test.path.origin).norm());
    return reach;
  }

  /// When the cut of `test` from vertex `id` at `speed` (m/s) would start, s.
  double start(int layer, std::int64_t id, const NodeFracture& test, double speed) const {
    const double earliest = now_ - std::max(interval_, reach_of(test) / speed);
    const auto it = arrival_.find({layer, id});
    return it == arrival_.end() ? earliest : std::max(it->second, earliest);
  }

  /// Whether a cut starting at `start` with `test`'s reach ends by the run's time.
  bool in_time(double start, const NodeFracture& test, double speed) const {
    return start + reach_of(test) / speed <= now_ + 1e-12 * std::max(1.0, std::abs(now_));
  }

  /// Records the vertices `ids` of the crack `test` just cut from `origin`, started at
  /// `start`, as far as `reach` from it (a crack that ends on the boundary also lists the
  /// boundary's vertices it runs along; those a little past the crack's own reach, where it
  /// snapped, count as reached at its end).
  void record(const MaterialMesh& mesh, int layer, const NodeFracture& test, double start,
              double speed, double reach, const std::vector<std::int64_t>& ids) {
    const Vec2& origin = test.path.origin;
    const double end = start + reach_of(test) / speed;
    for (std::int64_t v : ids) {
      const auto it = std::lower_bound(mesh.vertex_id.begin(), mesh.vertex_id.end(), v);
      if (it == mesh.vertex_id.end() || *it != v) continue;
      const double distance = (Vec2(mesh.X.row(it - mesh.vertex_id.begin())) - origin).norm();
      if (distance > reach) continue;
      const double t = std::min(start + distance / speed, end);
      const auto [entry, fresh] = arrival_.try_emplace({layer, v}, t);
      if (!fresh) entry->second = std::max(entry->second, t);
    }
  }

  /// The arrivals that can still hold a step back, sorted: those later than `span / speed`
  /// before the run's time, `span` the longest step the sheet allows (its material
  /// diagonal) and `speeds` per layer.
  CrackArrivals kept(double span, const std::vector<double>& speeds) const {
    CrackArrivals out;
    for (const auto& [key, t] : arrival_)
      if (t > now_ - span / speeds[static_cast<std::size_t>(key.first)])
        out.push_back({key.first, key.second, t});
    return out;
  }

 private:
  double now_, interval_;
  std::map<std::pair<int, std::int64_t>, double> arrival_;
};

/// The diagonal of the material mesh's bounding box, m.
double material_diagonal(const MaterialMesh& mesh) {
  if (mesh.num_vertices() == 0) return 0.0;
  return (mesh.X.colwise().maxCoeff() - mesh.X.colwise().minCoeff()).norm();
}

}  // namespace

CutBudget cut_budget(const Scene& scene, int cuts_so_far, double time) {
  CutBudget budget;
  budget.time = time;
  budget.max_cuts = std::max(0, scene.fracture.max_cuts_per_frame - cuts_so_far);
  budget.interval = scene.fracture.cut_every == FractureOptions::CutEvery::Substep
                        ? scene.time.dt()
                        : 1.0 / scene.time.fps;
  return budget;
}

double max_crack_speed(const Scene& scene, int layer) {
  if (scene.fracture.max_crack_speed > 0.0) return scene.fracture.max_crack_speed;
  const Material& m = scene.layer_material(layer);
  const double nu = m.poisson_ratio;
  const double shear_speed = std::sqrt(m.youngs_modulus / (2.0 * (1.0 + nu) * m.density));
  return shear_speed * (0.862 + 1.14 * nu) / (1.0 + nu);
}

CutLoopReport run_cut_loop(SheetData& sheet, const Scene& scene) {
  return run_cut_loop(sheet, scene, cut_budget(scene, 0, 0.0));
}

CutLoopReport run_cut_loop(SheetData& sheet, const Scene& scene, const CutBudget& budget) {
  const FractureOptions& options = scene.fracture;
  CutLoopReport report;
  // Nodes refused this frame (a cut too close to a constraint), by layer and material vertex.
  std::set<std::pair<int, std::int64_t>> refused;
  auto refuse = [&](int layer, std::int64_t id, RefusedNode::Reason reason) {
    refused.insert({layer, id});
    report.refused.push_back({layer, id, reason, static_cast<int>(report.cuts.size())});
  };
  auto t_step = Clock::now();
  KeptRatios kept = test_all(sheet, options.criterion);
  report.tests_ms += ms_since(t_step);
  const bool limited = budget.interval > 0.0;
  CrackFront front(sheet.crack_arrivals, budget.time, budget.interval);
  std::vector<double> speed;
  for (int l = 0; l < static_cast<int>(sheet.layers.size()); ++l)
    speed.push_back(max_crack_speed(scene, l));
  while (static_cast<int>(report.cuts.size()) < budget.max_cuts) {
    t_step = Clock::now();
    retest_stale(sheet, options.criterion, kept);
    const auto [layer, node] = strongest_node(sheet, kept, refused);
    if (layer < 0) {
      report.tests_ms += ms_since(t_step);
      break;
    }
    const NodeFracture best = node_test(sheet, layer, node, options.criterion);
    report.tests_ms += ms_since(t_step);

    const auto l = static_cast<std::size_t>(layer);
    const int vertex = sheet.layers[l].node_vertex[static_cast<std::size_t>(node)];
    const std::int64_t vertex_id = sheet.mesh.vertex_id[static_cast<std::size_t>(vertex)];
    const std::vector<TopologyOp> ops = crack_ops(best, layer, options);
    if (ops.empty()) {
      refuse(layer, vertex_id, RefusedNode::Reason::NearConstraint);
      continue;
    }
    const double start = front.start(layer, vertex_id, best, speed[l]);
    if (limited && !front.in_time(start, best, speed[l])) {
      refuse(layer, vertex_id, RefusedNode::Reason::OutrunsWaves);
      continue;
    }
    if (report.energy.empty()) report.energy.push_back(sheet_total_energy(sheet));
    // A cut whose path snapped onto cuts already there (its end within the snap distance of
    // a vertex the crack has passed) separates nothing: the node's wedge is not split. It is
    // not counted, and the node is skipped for the rest of the frame as a refused one.
    const int nodes_before = sheet.layers[l].num_nodes();
    // What the new crack faces cost, from the node's own fracture energy (before the change
    // renumbers the nodes).
    const double crack_cost = node_toughness(sheet.mesh, sheet.layers[l], *sheet.fans,
                                             sheet.fracture_fields[l].fracture_energy, node) *
                              sheet.model.materials[l].elastic.thickness * best.path.length();
    t_step = Clock::now();
    const std::vector<std::int64_t> ids = change_topology(sheet, scene, ops);
    report.changed = true;
    carry_ratios_over(sheet, kept);
    if (options.criterion == FractureOptions::Criterion::Energy) mark_all_stale(kept);
    report.topology_ms += ms_since(t_step);
    if (sheet.layers[l].num_nodes() == nodes_before) {
      refuse(layer, vertex_id, RefusedNode::Reason::SeparatesNothing);
      continue;
    }
    if (limited)
      front.record(sheet.mesh, layer, best, start, speed[l],
                   CrackFront::reach_of(best) + options.min_vertex_distance, ids);
    report.cuts.push_back({layer, best.path.origin, best.path.direction, best.ratio,
                           sheet.layers[l].num_nodes() - nodes_before, 0.0, crack_cost});
    if (options.relaxation) {
      t_step = Clock::now();
      report.cuts.back().released_energy = relax_cut(sheet, scene, layer, ids, kept, report);
      report.relax_ms += ms_since(t_step);
    }
    report.energy.push_back(sheet_total_energy(sheet));
  }
  if (limited) sheet.crack_arrivals = front.kept(material_diagonal(sheet.mesh), speed);
  return report;
}

}  // namespace lamina
