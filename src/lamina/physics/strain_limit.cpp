#include "lamina/physics/strain_limit.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "lamina/core/parallel.hpp"
#include "lamina/physics/coloring.hpp"

namespace lamina {
namespace {

/// Projection weight: inverse mass, zero for pinned nodes.
double inv_mass(const SheetModel& model, const std::vector<char>& pinned, int n) {
  return pinned[static_cast<std::size_t>(n)] ? 0.0 : 1.0 / model.mass[static_cast<std::size_t>(n)];
}

/// Moves the triangle's corners to the nearest shape whose singular values lie in [lo, hi],
/// keeping the inverse-mass-weighted centroid. Returns whether it moved anything.
/// Over-relaxation of the stretch projection. A yank moves a handle centimetres per step, and
/// plain Gauss–Seidel spreads the correction a few triangles per sweep; moving 1.7× as far as
/// the projection asks cut the sweeps needed for an impulsive 20 m/s yank from ~300 to ~100
/// (measured on tests/sim KnownAnswers.StrainLimitHoldsWhenAHandleYanksTheSheet).
constexpr double kOmega = 1.7;

bool project_triangle(const SheetModel& model, const MembraneElement& el,
                      const std::vector<char>& pinned, double lo, double hi, Points3& x) {
  const MembraneKinematics k =
      membrane_kinematics(x.row(el.nodes[0]), x.row(el.nodes[1]), x.row(el.nodes[2]), el.rest);
  const Vec2 s = k.singular_values;
  // A relative slack of 1e-9 keeps sweeps from chasing round-off forever.
  if (s.x() <= hi * (1.0 + 1e-9) && s.y() >= lo * (1.0 - 1e-9)) return false;
  const Vec2 sc(std::clamp(s.x(), lo, hi), std::clamp(s.y(), lo, hi));
  const Mat32 Ft = k.R * (k.V * sc.asDiagonal() * k.V.transpose());
  // Corner positions of the target shape relative to corner 0, in material coordinates.
  const Mat2 Dm = el.rest.Dm_inv.inverse();
  const Vec3 y[3] = {Vec3::Zero(), Ft * Dm.col(0), Ft * Dm.col(1)};
  double w[3], wsum = 0.0;
  for (int i = 0; i < 3; ++i) {
    // A pinned corner gets (nearly) all the weight, so the others move around it.
    w[i] = pinned[static_cast<std::size_t>(el.nodes[static_cast<std::size_t>(i)])]
               ? 1e12
               : model.mass[static_cast<std::size_t>(el.nodes[static_cast<std::size_t>(i)])];
    wsum += w[i];
  }
  Vec3 c = Vec3::Zero();
  for (int i = 0; i < 3; ++i)
    c += w[i] * (Vec3(x.row(el.nodes[static_cast<std::size_t>(i)])) - y[i]);
  c /= wsum;
  for (int i = 0; i < 3; ++i) {
    const int n = el.nodes[static_cast<std::size_t>(i)];
    if (!pinned[static_cast<std::size_t>(n)])
      x.row(n) += kOmega * ((c + y[i]).transpose() - x.row(n));
  }
  return true;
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
                                       const StrainLimitOptions& opt, double dt) const {
  const Points3 x_before = x;
  StrainLimitReport rep;
  const double lo = opt.stretch_lo, hi = opt.stretch_hi;
  for (int sweep = 0; sweep < opt.max_iterations; ++sweep) {
    bool moved_any = false;
    auto run = [&](const std::vector<std::vector<int>>& colors, auto&& project) {
      for (const auto& color : colors) {
        std::vector<char> moved(color.size(), 0);
        parallel_for(static_cast<std::ptrdiff_t>(color.size()), [&](std::ptrdiff_t c) {
          moved[static_cast<std::size_t>(c)] = project(color[static_cast<std::size_t>(c)]) ? 1 : 0;
        });
        if (std::find(moved.begin(), moved.end(), 1) != moved.end()) moved_any = true;
      }
    };
    run(elem_colors_, [&](int e) {
      return project_triangle(model, model.elements[static_cast<std::size_t>(e)], pinned, lo, hi,
                              x);
    });
    run(hinge_colors_, [&](int h) {
      return project_hinge(model, model.hinges[static_cast<std::size_t>(h)], pinned,
                           opt.max_fold_rad, x);
    });
    run(spring_colors_, [&](int s) {
      return project_spring(model, model.springs[static_cast<std::size_t>(s)], pinned,
                            opt.spring_lo, opt.spring_hi, x);
    });
    rep.sweeps = sweep + 1;
    if (!moved_any) break;
  }
  if (dt > 0.0) {
    parallel_for(x.rows(),
                 [&](std::ptrdiff_t i) { v.row(i) += (x.row(i) - x_before.row(i)) / dt; });
  }
  const Vec2 range = stretch_range(model, x);
  rep.min_stretch = range.x();
  rep.max_stretch = range.y();
  return rep;
}

}  // namespace lamina
