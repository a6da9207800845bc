#include "lamina/physics/self_contact.hpp"

#include <Eigen/Cholesky>
#include <Eigen/SVD>
#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>

#include <tbb/parallel_for.h>

#include "lamina/core/parallel.hpp"
#include "lamina/physics/ccd.hpp"
#include "lamina/physics/closest_point_triangle.hpp"
#include "lamina/physics/edge_edge_distance.hpp"

namespace lamina {
namespace {

/// A vertex–face pair (node, face's three nodes) or an edge–edge pair (two and two).
struct Pair {
  std::array<int, 4> nodes{};
  bool edges = false;
};

/// Where a pair stands: relative position r = Σ w_k x_k and its weights.
struct Closest {
  std::array<double, 4> weights{};
  Vec3 r = Vec3::Zero();
};

/// A stopped pair's target separation, in gaps: far enough that the next substep's
/// proximity pass sees it, near enough not to bounce.
constexpr double kCcdSeparation = 0.5;
/// Within this fraction of their gap two primitives count as meeting.
constexpr double kCcdTolerance = 0.1;
/// With some of a pair's nodes held, no other node moves more than this many times the push.
constexpr double kMaxLeverage = 2.0;

Vec3 row(const Points3& x, int n) { return x.row(n).transpose(); }

std::array<Vec3, 4> corners(const Points3& x, const Pair& p) {
  return {row(x, p.nodes[0]), row(x, p.nodes[1]), row(x, p.nodes[2]), row(x, p.nodes[3])};
}

Closest closest(const Pair& p, const Points3& x) {
  const std::array<Vec3, 4> c = corners(x, p);
  Closest out;
  if (p.edges) {
    double s = 0.0, u = 0.0;
    edge_edge_distance_squared(c[0], c[1], c[2], c[3], &s, &u);
    out.weights = {1.0 - s, s, -(1.0 - u), -u};
  } else {
    const Vec3 q = closest_point_triangle(c[0], c[1], c[2], c[3], nullptr);
    const Vec3 e1 = c[2] - c[1], e2 = c[3] - c[1], nrm = e1.cross(e2);
    const double area2 = nrm.squaredNorm();
    double bb = 1.0 / 3.0, bc = 1.0 / 3.0;
    if (area2 > 0.0) {
      bb = (q - c[1]).cross(e2).dot(nrm) / area2;
      bc = e1.cross(q - c[1]).dot(nrm) / area2;
    }
    out.weights = {1.0, -(1.0 - bb - bc), -bb, -bc};
  }
  for (int k = 0; k < 4; ++k)
    out.r += out.weights[static_cast<std::size_t>(k)] * c[static_cast<std::size_t>(k)];
  return out;
}

Vec3 relative(const Points3& x, const Pair& p, const std::array<double, 4>& w) {
  Vec3 r = Vec3::Zero();
  for (int k = 0; k < 4; ++k)
    r += w[static_cast<std::size_t>(k)] * row(x, p.nodes[static_cast<std::size_t>(k)]);
  return r;
}

/// The sheet as the contact moves it: positions, velocities, inverse masses, the step. Nodes
/// a body placed have inverse mass 0 in `inv_mass` and their own in `inv_mass_free`: a pair
/// moves them only when nothing else of it can move.
struct Motion {
  const Points3& x0;
  Points3& x;
  Points3& v;
  std::vector<double> inv_mass;
  std::vector<double> inv_mass_free;
  double dt;
  double friction;
};

/// Σ w_k² / m_k over `inv`: the pair's inverse mass along its normal.
double pair_inverse_mass(const std::vector<double>& inv, const Pair& p,
                         const std::array<double, 4>& w) {
  double W = 0.0;
  for (int k = 0; k < 4; ++k)
    W += w[static_cast<std::size_t>(k)] * w[static_cast<std::size_t>(k)] *
         inv[static_cast<std::size_t>(p.nodes[static_cast<std::size_t>(k)])];
  return W;
}

/// The inverse masses pair p moves by: with bodies' nodes held, unless that holds all of it
/// or leaves it only nodes with so little of its weight that one would move more than
/// kMaxLeverage times the push (a face's corner with λ = 0.01 would move 100 times it).
const std::vector<double>& moving_masses(const Motion& m, const Pair& p,
                                         const std::array<double, 4>& w) {
  const double W = pair_inverse_mass(m.inv_mass, p, w);
  if (!(W > 0.0)) return m.inv_mass_free;
  for (std::size_t k = 0; k < 4; ++k)
    if (m.inv_mass[static_cast<std::size_t>(p.nodes[k])] * std::abs(w[k]) > kMaxLeverage * W)
      return m.inv_mass_free;
  return m.inv_mass;
}

/// The pair's inverse mass along its normal; 0 when nothing can move.
double pair_inverse_mass(const Motion& m, const Pair& p, const std::array<double, 4>& w) {
  return pair_inverse_mass(moving_masses(m, p, w), p, w);
}

/// Moves the pair's separation along n by `push` (positions, and velocities by push/Δt if
/// `as_velocity`), shared by inverse mass; then removes its approaching normal velocity and
/// applies Coulomb friction for the impulse that took.
void separate(Motion& m, const Pair& p, const std::array<double, 4>& w, const Vec3& n, double push,
              bool as_velocity) {
  const std::vector<double>& inv = moving_masses(m, p, w);
  const double W = pair_inverse_mass(inv, p, w);
  if (!(W > 0.0)) return;
  for (int k = 0; k < 4; ++k) {
    const int node = p.nodes[static_cast<std::size_t>(k)];
    const double share = inv[static_cast<std::size_t>(node)] * w[static_cast<std::size_t>(k)] / W;
    if (share == 0.0) continue;
    m.x.row(node) += (share * push) * n.transpose();
    if (as_velocity) m.v.row(node) += (share * push / m.dt) * n.transpose();
  }
  // Inelastic normal, then friction up to μ times the normal impulse (per unit W).
  const Vec3 vr = relative(m.v, p, w);
  const double vn = vr.dot(n);
  if (!(vn < 0.0)) return;
  const Vec3 vt = vr - vn * n;
  const double vt_norm = vt.norm();
  const double normal_change = -vn;
  const double tangent_change = std::min(vt_norm, m.friction * normal_change);
  Vec3 dv = normal_change * n;
  if (vt_norm > 0.0) dv -= (tangent_change / vt_norm) * vt;
  for (int k = 0; k < 4; ++k) {
    const int node = p.nodes[static_cast<std::size_t>(k)];
    const double share = inv[static_cast<std::size_t>(node)] * w[static_cast<std::size_t>(k)] / W;
    if (share != 0.0) m.v.row(node) += share * dv.transpose();
  }
}

/// The broad phase: every vertex–face and edge–edge pair whose boxes, swept from x0 to x and
/// padded by `pad`, overlap and which can be in contact at all, in one fixed order. The
/// pairs come from the faces whose boxes overlap (the face tree against itself) and share
/// no node.
std::vector<Pair> candidate_pairs(const ContactSurface& s, SelfContactTrees& trees,
                                  const Points3& x0, const Points3& x, double pad) {
  const int nn = s.num_nodes();
  const int nf = static_cast<int>(s.faces.size()), ne = static_cast<int>(s.edges.size());
  auto swept = [&](int n, Eigen::AlignedBox3d& box) {
    box.extend(row(x0, n));
    box.extend(row(x, n));
  };
  auto padded = [pad](Eigen::AlignedBox3d box) {
    box.min().array() -= pad;
    box.max().array() += pad;
    return box;
  };
  std::vector<Eigen::AlignedBox3d> node_boxes(static_cast<std::size_t>(nn));
  std::vector<Eigen::AlignedBox3d> face_boxes(static_cast<std::size_t>(nf));
  std::vector<Eigen::AlignedBox3d> edge_boxes(static_cast<std::size_t>(ne));
  parallel_for(nn, [&](std::ptrdiff_t n) {
    swept(static_cast<int>(n), node_boxes[static_cast<std::size_t>(n)]);
  });
  parallel_for(nf, [&](std::ptrdiff_t f) {
    Eigen::AlignedBox3d box;
    for (int n : s.faces[static_cast<std::size_t>(f)]) swept(n, box);
    face_boxes[static_cast<std::size_t>(f)] = padded(box);
  });
  parallel_for(ne, [&](std::ptrdiff_t e) {
    Eigen::AlignedBox3d box;
    for (int n : s.edges[static_cast<std::size_t>(e)]) swept(n, box);
    edge_boxes[static_cast<std::size_t>(e)] = padded(box);
  });
  if (!trees.built || trees.faces.size() != nf) {
    trees.faces.build(face_boxes);
    trees.built = true;
  } else {
    trees.faces.refit(face_boxes);
  }
  auto shares_node = [&](int f, int g) {
    for (int a : s.faces[static_cast<std::size_t>(f)])
      for (int b : s.faces[static_cast<std::size_t>(g)])
        if (a == b) return true;
    return false;
  };
  const std::vector<std::pair<int, int>> faces = trees.faces.overlapping_pairs(
      [&](int f, int g) { return !shares_node(f, g) && faces_may_touch(s, f, g); });
  // Each face pair's vertex–face and edge–edge pairs, found in fixed chunks; the same pair
  // comes from several face pairs, so the lists are sorted and made unique after.
  const std::ptrdiff_t chunks = (static_cast<std::ptrdiff_t>(faces.size()) + kChunk - 1) / kChunk;
  std::vector<std::vector<std::pair<int, int>>> vf(static_cast<std::size_t>(chunks)),
      ee(static_cast<std::size_t>(chunks));
  tbb::parallel_for(std::ptrdiff_t(0), chunks, [&](std::ptrdiff_t c) {
    const std::size_t lo = static_cast<std::size_t>(c * kChunk);
    const std::size_t hi = std::min(faces.size(), lo + static_cast<std::size_t>(kChunk));
    for (std::size_t i = lo; i < hi; ++i) {
      const auto [f, g] = faces[i];
      for (const auto& [a, b] : {std::pair<int, int>(f, g), std::pair<int, int>(g, f)})
        for (int n : s.faces[static_cast<std::size_t>(a)])
          if (node_boxes[static_cast<std::size_t>(n)].intersects(
                  face_boxes[static_cast<std::size_t>(b)]) &&
              vertex_face_pair(s, n, b))
            vf[static_cast<std::size_t>(c)].emplace_back(n, b);
      for (int e : s.face_edges[static_cast<std::size_t>(f)])
        for (int h : s.face_edges[static_cast<std::size_t>(g)]) {
          const int lo_e = std::min(e, h), hi_e = std::max(e, h);
          if (edge_boxes[static_cast<std::size_t>(lo_e)].intersects(
                  edge_boxes[static_cast<std::size_t>(hi_e)]) &&
              edge_edge_pair(s, lo_e, hi_e))
            ee[static_cast<std::size_t>(c)].emplace_back(lo_e, hi_e);
        }
    }
  });
  auto merged = [](std::vector<std::vector<std::pair<int, int>>>& parts) {
    std::vector<std::pair<int, int>> all;
    for (const auto& p : parts) all.insert(all.end(), p.begin(), p.end());
    std::sort(all.begin(), all.end());
    all.erase(std::unique(all.begin(), all.end()), all.end());
    return all;
  };
  std::vector<Pair> pairs;
  for (const auto& [n, f] : merged(vf)) {
    const std::array<int, 3>& face = s.faces[static_cast<std::size_t>(f)];
    pairs.push_back({{n, face[0], face[1], face[2]}, false});
  }
  for (const auto& [e, h] : merged(ee)) {
    const std::array<int, 2>& a = s.edges[static_cast<std::size_t>(e)];
    const std::array<int, 2>& b = s.edges[static_cast<std::size_t>(h)];
    pairs.push_back({{a[0], a[1], b[0], b[1]}, true});
  }
  return pairs;
}

double pair_gap(const ContactSurface& s, const Pair& p) { return s.gap(p.nodes[0], p.nodes[2]); }

/// Step 1: pairs closer than their gap at x are pushed apart to it. Pairs that ended on the
/// other side of each other than they started are left to the collision passes.
int proximity_pass(const ContactSurface& s, const std::vector<Pair>& pairs, Motion& m) {
  std::vector<char> close(pairs.size(), 0);
  parallel_for(static_cast<std::ptrdiff_t>(pairs.size()), [&](std::ptrdiff_t i) {
    const Pair& p = pairs[static_cast<std::size_t>(i)];
    const double gap = pair_gap(s, p);
    close[static_cast<std::size_t>(i)] = closest(p, m.x).r.squaredNorm() < gap * gap;
  });
  int contacts = 0;
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    if (!close[i]) continue;
    // Again, with what the pairs before it moved.
    const Pair& p = pairs[i];
    const double gap = pair_gap(s, p);
    const Closest c = closest(p, m.x);
    const double d = c.r.norm();
    if (!(d < gap)) continue;
    const Vec3 r0 = relative(m.x0, p, c.weights);
    if (c.r.dot(r0) < 0.0) continue;
    const Vec3 n = d > 1e-12 * gap ? Vec3(c.r / d) : r0.normalized();
    if (!n.allFinite()) continue;
    separate(m, p, c.weights, n, gap - d, false);
    ++contacts;
  }
  return contacts;
}

/// Whether pair p meets on its way from x0 to x and ends closer than `stop` gaps along the
/// normal they met with: a pair that met and ends well on its own side again has not crossed.
bool impact_of(const ContactSurface& s, const Pair& p, const Motion& m, double stop,
               Impact* impact) {
  const double gap = pair_gap(s, p);
  const std::array<Vec3, 4> a = corners(m.x0, p), b = corners(m.x, p);
  const double tol = kCcdTolerance * gap;
  // The distance between the primitives changes by at most the largest move of a point of
  // each over the step: a pair that ends farther apart than that (and the tolerance) never
  // met, and no cubic is solved for it, which is most pairs of a sheet that is not folding.
  const int split = p.edges ? 2 : 1;
  double move_first = 0.0, move_second = 0.0;
  for (int k = 0; k < 4; ++k)
    (k < split ? move_first : move_second) =
        std::max(k < split ? move_first : move_second,
                 (b[static_cast<std::size_t>(k)] - a[static_cast<std::size_t>(k)]).norm());
  if (closest(p, m.x).r.norm() > move_first + move_second + tol) return false;
  const bool met =
      p.edges ? edge_edge_impact(a, b, tol, impact) : vertex_face_impact(a, b, tol, impact);
  return met && relative(m.x, p, impact->weights).dot(impact->normal) < stop * gap;
}

/// Step 2: one pass of continuous collision detection over `active` pairs; each pair that
/// meets on its way and ends closer than half its gap along the impact's normal is stopped
/// there. Marks the nodes it moved; returns how many pairs it stopped.
int collision_pass(const ContactSurface& s, const std::vector<Pair>& pairs,
                   const std::vector<int>& active, Motion& m, std::vector<char>& moved) {
  std::vector<char> hit(active.size(), 0);
  parallel_for(static_cast<std::ptrdiff_t>(active.size()), [&](std::ptrdiff_t i) {
    Impact impact;
    hit[static_cast<std::size_t>(i)] =
        impact_of(s, pairs[static_cast<std::size_t>(active[static_cast<std::size_t>(i)])], m,
                  kCcdSeparation, &impact);
  });
  int stopped = 0;
  for (std::size_t i = 0; i < active.size(); ++i) {
    if (!hit[i]) continue;
    const Pair& p = pairs[static_cast<std::size_t>(active[i])];
    Impact impact;
    if (!impact_of(s, p, m, kCcdSeparation, &impact)) continue;
    const double target = kCcdSeparation * pair_gap(s, p);
    const double end = relative(m.x, p, impact.weights).dot(impact.normal);
    if (!(pair_inverse_mass(m, p, impact.weights) > 0.0)) continue;
    separate(m, p, impact.weights, impact.normal, target - end, true);
    for (int n : p.nodes) moved[static_cast<std::size_t>(n)] = 1;
    ++stopped;
  }
  return stopped;
}

/// Union–find over nodes, for the impact zones.
int find(std::vector<int>& parent, int n) {
  while (parent[static_cast<std::size_t>(n)] != n) {
    parent[static_cast<std::size_t>(n)] =
        parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(n)])];
    n = parent[static_cast<std::size_t>(n)];
  }
  return n;
}

/// Moves the zone's nodes rigidly from x0: with their mass-weighted mean displacement and
/// the rotation their angular momentum about the centre of mass gives. A zone holding pinned
/// nodes moves with them instead: the rigid motion that best carries their start to their end
/// (least squares, Kabsch), or their mean shift while they are fewer than three. Nodes a body
/// placed count as pinned, unless the zone holds nothing else.
void move_zone_rigidly(const std::vector<int>& zone, const std::vector<double>& mass,
                       const std::vector<char>& pinned, const std::vector<char>& on_bodies,
                       Motion& m) {
  auto placed = [&](int n) {
    return pinned[static_cast<std::size_t>(n)] ||
           (!on_bodies.empty() && on_bodies[static_cast<std::size_t>(n)]);
  };
  const bool all_placed = std::all_of(zone.begin(), zone.end(), placed);
  std::vector<char> pin(zone.size(), 0);
  std::vector<int> pins;
  for (std::size_t k = 0; k < zone.size(); ++k) {
    const int n = zone[k];
    pin[k] = all_placed ? pinned[static_cast<std::size_t>(n)] : placed(n);
    if (pin[k]) pins.push_back(n);
  }
  if (!pins.empty()) {
    Vec3 from = Vec3::Zero(), to = Vec3::Zero();
    for (int n : pins) from += row(m.x0, n), to += row(m.x, n);
    from /= static_cast<double>(pins.size());
    to /= static_cast<double>(pins.size());
    Mat3 R = Mat3::Identity();
    if (pins.size() >= 3) {
      Mat3 cov = Mat3::Zero();
      for (int n : pins) cov += (row(m.x, n) - to) * (row(m.x0, n) - from).transpose();
      const Eigen::JacobiSVD<Mat3> svd(cov, Eigen::ComputeFullU | Eigen::ComputeFullV);
      const double sign =
          (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
      // Pins along a line fix no rotation about it; the smallest singular value then is 0.
      if (svd.singularValues()(1) > 1e-12 * svd.singularValues()(0))
        R = svd.matrixU() * Eigen::Vector3d(1.0, 1.0, sign).asDiagonal() *
            svd.matrixV().transpose();
    }
    for (std::size_t k = 0; k < zone.size(); ++k) {
      if (pin[k]) continue;
      const int n = zone[k];
      const Vec3 end = to + R * (row(m.x0, n) - from);
      m.v.row(n) = ((end - row(m.x0, n)) / m.dt).transpose();
      m.x.row(n) = end.transpose();
    }
    return;
  }
  double total = 0.0;
  Vec3 centre = Vec3::Zero(), shift = Vec3::Zero();
  for (int n : zone) {
    const double w = mass[static_cast<std::size_t>(n)];
    total += w;
    centre += w * row(m.x0, n);
    shift += w * (row(m.x, n) - row(m.x0, n));
  }
  if (!(total > 0.0)) return;
  centre /= total;
  shift /= total;
  Vec3 spin = Vec3::Zero();
  Mat3 inertia = Mat3::Zero();
  for (int n : zone) {
    const double w = mass[static_cast<std::size_t>(n)];
    const Vec3 r = row(m.x0, n) - centre, d = row(m.x, n) - row(m.x0, n) - shift;
    spin += w * r.cross(d);
    inertia += w * (r.squaredNorm() * Mat3::Identity() - r * r.transpose());
  }
  // The rotation over the step (ω·Δt as a vector); a collinear zone has no inertia about its
  // line, and a least-squares solve leaves that component out.
  const Vec3 turn = inertia.completeOrthogonalDecomposition().solve(spin);
  const double angle = turn.allFinite() ? turn.norm() : 0.0;
  const Mat3 R =
      angle > 0.0 ? Eigen::AngleAxisd(angle, turn / angle).toRotationMatrix() : Mat3::Identity();
  for (int n : zone) {
    const Vec3 to = centre + shift + R * (row(m.x0, n) - centre);
    m.v.row(n) = ((to - row(m.x0, n)) / m.dt).transpose();
    m.x.row(n) = to.transpose();
  }
}

}  // namespace

SelfContactReport& SelfContactReport::operator+=(const SelfContactReport& o) {
  candidates += o.candidates;
  contacts += o.contacts;
  ccd_hits += o.ccd_hits;
  zones += o.zones;
  unresolved += o.unresolved;
  return *this;
}

SelfContactReport resolve_self_contact(const ContactSurface& surface, SelfContactTrees& trees,
                                       const Points3& x0, Points3& x, Points3& v,
                                       const std::vector<double>& mass,
                                       const std::vector<char>& pinned,
                                       const std::vector<char>& on_bodies, double dt,
                                       const SelfContactOptions& options) {
  SelfContactReport report;
  const int nn = surface.num_nodes();
  if (nn == 0 || surface.faces.empty()) return report;
  Motion m{x0,
           x,
           v,
           std::vector<double>(static_cast<std::size_t>(nn), 0.0),
           std::vector<double>(static_cast<std::size_t>(nn), 0.0),
           dt,
           options.friction};
  double max_gap = 0.0;
  for (int n = 0; n < nn; ++n) {
    const double w = mass[static_cast<std::size_t>(n)];
    const double inv = pinned[static_cast<std::size_t>(n)] || !(w > 0.0) ? 0.0 : 1.0 / w;
    m.inv_mass_free[static_cast<std::size_t>(n)] = inv;
    m.inv_mass[static_cast<std::size_t>(n)] =
        !on_bodies.empty() && on_bodies[static_cast<std::size_t>(n)] ? 0.0 : inv;
    max_gap = std::max(max_gap, 2.0 * surface.node_radius[static_cast<std::size_t>(n)]);
  }
  // Corrections move nodes by up to a gap or so beyond their swept boxes: twice the largest
  // gap of padding keeps the pairs they make in the list.
  const std::vector<Pair> pairs = candidate_pairs(surface, trees, x0, x, 2.0 * max_gap);
  report.candidates = static_cast<long>(pairs.size());
  if (pairs.empty()) return report;

  // 1. Proximity.
  report.contacts = proximity_pass(surface, pairs, m);

  // 2. Collisions along the way: all pairs once, then those touching a node the last pass moved.
  std::vector<int> active(pairs.size());
  std::iota(active.begin(), active.end(), 0);
  for (int pass = 0; pass < options.ccd_passes && !active.empty(); ++pass) {
    std::vector<char> moved(static_cast<std::size_t>(nn), 0);
    const int stopped = collision_pass(surface, pairs, active, m, moved);
    report.ccd_hits += stopped;
    if (stopped == 0) return report;
    active.clear();
    for (std::size_t i = 0; i < pairs.size(); ++i) {
      bool touched = false;
      for (int n : pairs[i].nodes) touched = touched || moved[static_cast<std::size_t>(n)];
      if (touched) active.push_back(static_cast<int>(i));
    }
  }

  // 3. The failsafe: impact zones, grown until no pair meets on its way.
  std::vector<int> parent(static_cast<std::size_t>(nn));
  std::iota(parent.begin(), parent.end(), 0);
  std::vector<char> zoned(static_cast<std::size_t>(nn), 0);
  for (int pass = 0; pass < options.zone_passes; ++pass) {
    // A pair crosses if it meets and does not end on its own side.
    const std::vector<Pair>& now = pairs;
    std::vector<char> hit(now.size(), 0);
    parallel_for(static_cast<std::ptrdiff_t>(now.size()), [&](std::ptrdiff_t i) {
      Impact impact;
      hit[static_cast<std::size_t>(i)] =
          impact_of(surface, now[static_cast<std::size_t>(i)], m, kCcdTolerance, &impact);
    });
    int hits = 0;
    for (std::size_t i = 0; i < now.size(); ++i) {
      if (!hit[i]) continue;
      ++hits;
      const std::array<int, 4>& q = now[i].nodes;
      for (int k = 1; k < 4; ++k) {
        const int a = find(parent, q[0]), b = find(parent, q[static_cast<std::size_t>(k)]);
        if (a != b) parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
      }
      for (int n : q) zoned[static_cast<std::size_t>(n)] = 1;
    }
    if (hits == 0 || pass + 1 == options.zone_passes) {
      report.unresolved = hits;
      for (int n = 0; n < nn; ++n)
        report.zones += zoned[static_cast<std::size_t>(n)] && find(parent, n) == n ? 1 : 0;
      return report;
    }
    // Each zone's nodes in ascending order, zones by their smallest node.
    std::vector<std::vector<int>> zones(static_cast<std::size_t>(nn));
    for (int n = 0; n < nn; ++n)
      if (zoned[static_cast<std::size_t>(n)])
        zones[static_cast<std::size_t>(find(parent, n))].push_back(n);
    for (const std::vector<int>& zone : zones) {
      if (zone.empty()) continue;
      move_zone_rigidly(zone, mass, pinned, on_bodies, m);
    }
  }
  return report;
}

}  // namespace lamina
