#include "lamina/physics/strain_limit.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "lamina/core/parallel.hpp"
#include "lamina/physics/coloring.hpp"

namespace lamina {
namespace {

/// Projection weight: inverse mass, zero for pinned nodes.
double inv_mass(const SheetModel& model, const std::vector<char>& pinned, int n) {
  return pinned[static_cast<std::size_t>(n)] ? 0.0 : 1.0 / model.mass[static_cast<std::size_t>(n)];
}

/// Over-relaxation of the stretch projection. A yank moves a handle centimetres per step, and
/// plain Gauss–Seidel spreads the correction a few triangles per sweep; moving 1.7× as far as
/// the projection asks cut the sweeps needed for an impulsive 20 m/s yank from ~300 to ~100
/// (measured on tests/sim KnownAnswers.StrainLimitHoldsWhenAHandleYanksTheSheet). Where the
/// bounds cannot all hold (handles pulling further than hi allows), over-relaxed sweeps
/// oscillate instead of converging and crumple the sheet: when the worst violation has not
/// shrunk over the last kStallWindow sweeps, the rest of the substep uses plain projections
/// (a single sweep may grow it while a large move travels along the sheet, as in a yank).
constexpr double kOmega = 1.7;
constexpr int kStallWindow = 3;
/// Sweeps, after the others, that enforce only the lower bound (see apply()).
constexpr int kAntiCollapseSweeps = 4;
/// A pinned corner's projection weight: it (practically) does not move.
constexpr double kPinnedWeight = 1e12;

/// Moves the triangle's corners to the nearest shape whose singular values lie in [lo, hi],
/// keeping the weighted centroid: weights are the nodes' masses, plus the body mass a
/// contact node carries along its normal (`added`, 3×3), and kPinnedWeight for pinned
/// nodes, which stay put. Returns the violation before the move, max(s₁/hi − 1, 1 − s₂/lo)
/// (0 when inside the bounds, then nothing moves). The momentum the move would have given a
/// pinned corner, which its handle absorbs instead, is added to `pinned_impulse` (× 1/Δt
/// by the caller; rows of pinned nodes only).
/// Whether singular values s lie within [lo, hi]; a relative slack of 1e-9 keeps sweeps from
/// chasing round-off forever.
bool within(const Vec2& s, double lo, double hi) {
  return s.x() <= hi * (1.0 + 1e-9) && s.y() >= lo * (1.0 - 1e-9);
}

double project_triangle(const SheetModel& model, const MembraneElement& el,
                        const std::vector<char>& pinned, const AddedMass* added, double lo,
                        double hi, double omega, Points3& x, Points3* pinned_impulse,
                        Vec2& singular_values) {
  const MembraneKinematics k =
      membrane_kinematics(x.row(el.nodes[0]), x.row(el.nodes[1]), x.row(el.nodes[2]), el.rest);
  const Vec2 s = k.singular_values;
  singular_values = s;
  if (within(s, lo, hi)) return 0.0;
  const double violation = std::max(s.x() / hi - 1.0, 1.0 - s.y() / lo);
  const Vec2 sc(std::clamp(s.x(), lo, hi), std::clamp(s.y(), lo, hi));
  const Mat32 Ft = k.R * (k.V * sc.asDiagonal() * k.V.transpose());
  // Corner positions of the target shape relative to corner 0, in material coordinates.
  const Mat2 Dm = el.rest.Dm_inv.inverse();
  const Vec3 y[3] = {Vec3::Zero(), Ft * Dm.col(0), Ft * Dm.col(1)};
  Mat3 W[3], wsum = Mat3::Zero();
  int pinned_corners = 0;
  for (int i = 0; i < 3; ++i) {
    const int n = el.nodes[static_cast<std::size_t>(i)];
    if (pinned[static_cast<std::size_t>(n)]) {
      W[i] = kPinnedWeight * Mat3::Identity();
      ++pinned_corners;
    } else {
      W[i] = model.mass[static_cast<std::size_t>(n)] * Mat3::Identity();
      if (added)
        if (const Mat3* a = added->at(n)) W[i] += *a;
    }
    wsum += W[i];
  }
  Vec3 c = Vec3::Zero();
  for (int i = 0; i < 3; ++i)
    c += W[i] * (Vec3(x.row(el.nodes[static_cast<std::size_t>(i)])) - y[i]);
  c = wsum.ldlt().solve(c);
  Vec3 free_momentum = Vec3::Zero();
  for (int i = 0; i < 3; ++i) {
    const int n = el.nodes[static_cast<std::size_t>(i)];
    if (pinned[static_cast<std::size_t>(n)]) continue;
    const Vec3 dx = omega * (c + y[i] - Vec3(x.row(n)));
    x.row(n) += dx.transpose();
    free_momentum += W[i] * dx;
  }
  // The free corners' momentum change is balanced by the pinned ones (Σ W Δx = 0).
  if (pinned_impulse && pinned_corners > 0)
    for (int i = 0; i < 3; ++i) {
      const int n = el.nodes[static_cast<std::size_t>(i)];
      if (pinned[static_cast<std::size_t>(n)])
        pinned_impulse->row(n) -= (free_momentum / pinned_corners).transpose();
    }
  return violation;
}

/// Unfolds a hinge folded past max_fold by rotating its two wing nodes about the hinge edge.
bool project_hinge(const SheetModel& model, const Hinge& h, const std::vector<char>& pinned,
                   double max_fold, Points3& x) {
  const double theta = hinge_fold_angle(h, x);
  if (theta <= max_fold) return false;
  const Vec3 x0 = x.row(h.nodes[0]), x1 = x.row(h.nodes[1]);
  const Vec3 axis = (x1 - x0).normalized();
  if (!axis.allFinite()) return false;
  const double w2 = inv_mass(model, pinned, h.nodes[2]), w3 = inv_mass(model, pinned, h.nodes[3]);
  if (w2 + w3 == 0.0) return false;
  const double excess = theta - max_fold;
  for (int wing = 2; wing <= 3; ++wing) {
    const double w = wing == 2 ? w2 : w3;
    if (w == 0.0) continue;
    const double phi = excess * w / (w2 + w3);
    const int n = h.nodes[static_cast<std::size_t>(wing)];
    const Vec3 p = Vec3(x.row(n)) - x0;
    // Try one sense of rotation; keep the one that opens the fold.
    const Vec3 plus = Eigen::AngleAxisd(phi, axis) * p, minus = Eigen::AngleAxisd(-phi, axis) * p;
    x.row(n) = (x0 + plus).transpose();
    const double with_plus = hinge_fold_angle(h, x);
    x.row(n) = (x0 + minus).transpose();
    if (with_plus < hinge_fold_angle(h, x)) x.row(n) = (x0 + plus).transpose();
  }
  return true;
}

bool project_spring(const SheetModel& model, const Spring& sp, const std::vector<char>& pinned,
                    double lo, double hi, Points3& x) {
  if (!sp.alive) return false;
  const Vec3 d = x.row(sp.a) - x.row(sp.b);
  const double len = d.norm();
  const double want = std::clamp(len, lo * sp.rest_length, hi * sp.rest_length);
  if (want == len || len < 1e-300) return false;
  const double wa = inv_mass(model, pinned, sp.a), wb = inv_mass(model, pinned, sp.b);
  if (wa + wb == 0.0) return false;
  const Vec3 corr = (len - want) * (d / len);
  x.row(sp.a) -= (wa / (wa + wb) * corr).transpose();
  x.row(sp.b) += (wb / (wa + wb) * corr).transpose();
  return true;
}

/// Change tracking of one StrainLimiter::apply, so that sweeps skip what cannot have changed:
/// every colour pass has a stamp; a node records the pass that last moved it, a triangle or
/// hinge the pass that last evaluated it and whether it was within bounds then. One that was
/// within bounds and whose nodes have not moved since is within bounds still, and skipping it
/// is exact.
struct ChangeTracker {
  int stamp = 0;
  std::vector<int> moved;       ///< |N|
  std::vector<int> tri_seen;    ///< |E|
  std::vector<Vec2> tri_sv;     ///< |E| singular values when last evaluated
  std::vector<int> hinge_seen;  ///< |H|
  std::vector<char> hinge_ok;   ///< |H|

  ChangeTracker(const SheetModel& model, const Points3& x)
      : moved(static_cast<std::size_t>(x.rows()), 0),
        tri_seen(model.elements.size(), 0),
        tri_sv(model.elements.size(), Vec2::Ones()),
        hinge_seen(model.hinges.size(), 0),
        hinge_ok(model.hinges.size(), 0) {}

  /// Whether none of `nodes` moved since pass `seen` (and there was one).
  template <class Nodes>
  bool unmoved_since(const Nodes& nodes, int seen) const {
    for (int n : nodes)
      if (moved[static_cast<std::size_t>(n)] >= seen) return false;
    return seen > 0;
  }

  /// Marks those of `nodes` whose row of x differs from its row of `before` as moved in pass k.
  template <class Nodes, class Before>
  void mark_moved(const Nodes& nodes, const Before& before, const Points3& x, int k) {
    for (std::size_t c = 0; c < nodes.size(); ++c)
      if (x.row(nodes[c]) != before.row(static_cast<Eigen::Index>(c)))
        moved[static_cast<std::size_t>(nodes[c])] = k;
  }

  /// One colour at a time, its members in parallel (no two share a node); returns the
  /// largest value `project` returned.
  template <class Project>
  double run(const std::vector<std::vector<int>>& colors, Project&& project) {
    double worst = 0.0;
    for (const auto& color : colors) {
      ++stamp;
      const double w = parallel_max(
          static_cast<std::ptrdiff_t>(color.size()), 0.0,
          [&](std::ptrdiff_t c) { return project(color[static_cast<std::size_t>(c)]); });
      worst = std::max(worst, w);
    }
    return worst;
  }
};

/// One sweep of triangle projections to singular values in [lower, upper] with over-relaxation
/// omega; returns the worst violation.
double triangle_sweep(const SheetModel& model, const std::vector<std::vector<int>>& colors,
                      const std::vector<char>& pinned, const AddedMass* added, double lower,
                      double upper, double omega, Points3& x, Points3* pinned_impulse,
                      ChangeTracker& tracker) {
  return tracker.run(colors, [&](int e) {
    const MembraneElement& el = model.elements[static_cast<std::size_t>(e)];
    const std::size_t ue = static_cast<std::size_t>(e);
    if (tracker.unmoved_since(el.nodes, tracker.tri_seen[ue]) &&
        within(tracker.tri_sv[ue], lower, upper))
      return 0.0;
    Eigen::Matrix<double, 3, 3, Eigen::RowMajor> before;
    for (int c = 0; c < 3; ++c) before.row(c) = x.row(el.nodes[static_cast<std::size_t>(c)]);
    const double v = project_triangle(model, el, pinned, added, lower, upper, omega, x,
                                      pinned_impulse, tracker.tri_sv[ue]);
    tracker.tri_seen[ue] = tracker.stamp;
    if (v > 0.0) tracker.mark_moved(el.nodes, before, x, tracker.stamp);
    return v;
  });
}

/// One sweep of hinge projections; returns 1 if any hinge was unfolded, else 0.
double hinge_sweep(const SheetModel& model, const std::vector<std::vector<int>>& colors,
                   const std::vector<char>& pinned, double max_fold, Points3& x,
                   ChangeTracker& tracker) {
  return tracker.run(colors, [&](int h) {
    const Hinge& hg = model.hinges[static_cast<std::size_t>(h)];
    const std::size_t uh = static_cast<std::size_t>(h);
    if (tracker.hinge_ok[uh] && tracker.unmoved_since(hg.nodes, tracker.hinge_seen[uh])) return 0.0;
    Eigen::Matrix<double, 4, 3, Eigen::RowMajor> before;
    for (int c = 0; c < 4; ++c) before.row(c) = x.row(hg.nodes[static_cast<std::size_t>(c)]);
    const bool hit = project_hinge(model, hg, pinned, max_fold, x);
    tracker.hinge_seen[uh] = tracker.stamp;
    tracker.hinge_ok[uh] = hit ? 0 : 1;
    if (hit) tracker.mark_moved(hg.nodes, before, x, tracker.stamp);
    return hit ? 1.0 : 0.0;
  });
}

/// One sweep of spring projections to lengths in [lo, hi]·rest; returns 1 if any spring
/// moved, else 0.
double spring_sweep(const SheetModel& model, const std::vector<std::vector<int>>& colors,
                    const std::vector<char>& pinned, double lo, double hi, Points3& x,
                    ChangeTracker& tracker) {
  return tracker.run(colors, [&](int k) {
    const Spring& sp = model.springs[static_cast<std::size_t>(k)];
    const Vec3 xa = x.row(sp.a), xb = x.row(sp.b);
    const bool hit = project_spring(model, sp, pinned, lo, hi, x);
    if (hit) {
      if (x.row(sp.a) != xa.transpose())
        tracker.moved[static_cast<std::size_t>(sp.a)] = tracker.stamp;
      if (x.row(sp.b) != xb.transpose())
        tracker.moved[static_cast<std::size_t>(sp.b)] = tracker.stamp;
    }
    return hit ? 1.0 : 0.0;
  });
}

/// The largest and smallest singular value over all triangles at x (both 1 without
/// triangles), reusing the tracker's where no node moved since they were computed.
void final_stretch_range(const SheetModel& model, const Points3& x, const ChangeTracker& tracker,
                         StrainLimitReport& rep) {
  // Final stretch range: singular values cached where no node moved since they were computed.
  const auto ne = static_cast<std::ptrdiff_t>(model.elements.size());
  std::vector<Vec2> sv(model.elements.size());
  parallel_for(ne, [&](std::ptrdiff_t e) {
    const MembraneElement& el = model.elements[static_cast<std::size_t>(e)];
    sv[static_cast<std::size_t>(e)] =
        tracker.unmoved_since(el.nodes, tracker.tri_seen[static_cast<std::size_t>(e)])
            ? tracker.tri_sv[static_cast<std::size_t>(e)]
            : membrane_kinematics(x.row(el.nodes[0]), x.row(el.nodes[1]), x.row(el.nodes[2]),
                                  el.rest)
                  .singular_values;
  });
  rep.max_stretch = 1.0;
  rep.min_stretch = 1.0;
  if (ne > 0) {
    rep.max_stretch = 0.0;
    rep.min_stretch = 1e300;
    for (const Vec2& s : sv) {
      rep.max_stretch = std::max(rep.max_stretch, s.x());
      rep.min_stretch = std::min(rep.min_stretch, s.y());
    }
  }
}

}  // namespace

StrainLimiter::StrainLimiter(const SheetModel& model, const Integrator& integrator)
    : elem_colors_(integrator.element_colors()), spring_colors_(integrator.spring_colors()) {
  std::vector<std::array<int, 4>> hinge_nodes;
  hinge_nodes.reserve(model.hinges.size());
  for (const auto& h : model.hinges) hinge_nodes.push_back(h.nodes);
  hinge_colors_ = color_elements(hinge_nodes, model.num_nodes());
}

Vec2 StrainLimiter::stretch_range(const SheetModel& model, const Points3& x) {
  const auto n = static_cast<std::ptrdiff_t>(model.elements.size());
  auto sv = [&](std::ptrdiff_t e) {
    const MembraneElement& el = model.elements[static_cast<std::size_t>(e)];
    return membrane_kinematics(x.row(el.nodes[0]), x.row(el.nodes[1]), x.row(el.nodes[2]), el.rest)
        .singular_values;
  };
  const double hi = parallel_max(n, 0.0, [&](std::ptrdiff_t e) { return sv(e).x(); });
  const double lo = -parallel_max(n, -1e300, [&](std::ptrdiff_t e) { return -sv(e).y(); });
  return Vec2(n > 0 ? lo : 1.0, n > 0 ? hi : 1.0);
}

StrainLimitReport StrainLimiter::apply(const SheetModel& model, Points3& x, Points3& v,
                                       const std::vector<char>& pinned,
                                       const StrainLimitOptions& opt, double dt,
                                       const AddedMass* added, Points3* pinned_impulse) const {
  const Points3 x_before = x;
  if (pinned_impulse) *pinned_impulse = Points3::Zero(x.rows(), 3);
  StrainLimitReport rep;
  const double lo = opt.stretch_lo, hi = opt.stretch_hi;
  ChangeTracker tracker(model, x);
  double omega = kOmega;
  std::vector<double> history;  // worst violation of each sweep
  for (int sweep = 0; sweep < opt.max_iterations; ++sweep) {
    const double violation = triangle_sweep(model, elem_colors_, pinned, added, lo, hi, omega, x,
                                            pinned_impulse, tracker);
    history.push_back(violation);
    if (sweep >= kStallWindow && violation >= history[history.size() - 1 - kStallWindow])
      omega = 1.0;
    const double folds = hinge_sweep(model, hinge_colors_, pinned, opt.max_fold_rad, x, tracker);
    const double springs =
        spring_sweep(model, spring_colors_, pinned, opt.spring_lo, opt.spring_hi, x, tracker);
    rep.sweeps = sweep + 1;
    if (violation == 0.0 && folds == 0.0 && springs == 0.0) break;
  }
  // Where the bounds cannot all hold, the sweeps above end in a compromise that may squeeze
  // a triangle far below lo (a notch tip opened by handles pulling past the bound). A few
  // last sweeps enforce the lower bound alone, so over-constraint shows as stretch past hi,
  // never as a collapsed triangle.
  if (opt.max_iterations > 0)
    for (int sweep = 0; sweep < kAntiCollapseSweeps; ++sweep)
      if (triangle_sweep(model, elem_colors_, pinned, added, lo,
                         std::numeric_limits<double>::infinity(), 1.0, x, pinned_impulse,
                         tracker) == 0.0)
        break;
  if (dt > 0.0) {
    parallel_for(x.rows(),
                 [&](std::ptrdiff_t i) { v.row(i) += (x.row(i) - x_before.row(i)) / dt; });
    if (pinned_impulse) *pinned_impulse /= dt;
  }
  final_stretch_range(model, x, tracker, rep);
  return rep;
}

}  // namespace lamina
