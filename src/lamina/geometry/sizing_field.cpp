#include "lamina/geometry/sizing_field.hpp"

#include <cmath>

namespace lamina {

namespace {

constexpr std::size_t kScanBelow = 32;  // seeds; fewer are scanned
constexpr int kCellsPerReach = 4;
constexpr int kMaxCells = 1 << 20;

}  // namespace

SizingLookup::SizingLookup(const SizingSpec& spec)
    : h_max_(spec.h_max), h_min_(spec.h_min), gradation_(spec.gradation), all_(spec.seeds) {
  const double span = h_max_ - h_min_;
  // With no slack between h_min and h_max, or no growth, a reach cannot be told apart from
  // rounding: scan.
  if (all_.size() < kScanBelow || !(gradation_ > 0.0) || !(span > 1e-9 * std::abs(h_max_)) ||
      !std::isfinite(span / gradation_))
    return;
  // A seed farther than this from p has h_min + gradation·d > h_max even after rounding.
  reach_ = span / gradation_ * (1.0 + 1e-6);
  Vec2 lo = all_.front(), hi = all_.front();
  for (const Vec2& s : all_) {
    lo = lo.cwiseMin(s);
    hi = hi.cwiseMax(s);
  }
  cell_ = reach_ / kCellsPerReach;
  const Vec2 extent = hi - lo;
  // A grid too fine for the seeds' spread (a tiny reach over a large sheet) gets coarser
  // cells; the search stays exact, only slower.
  while ((extent.x() / cell_ + 1.0) * (extent.y() / cell_ + 1.0) > kMaxCells) cell_ *= 2.0;
  origin_ = lo;
  nx_ = static_cast<int>(extent.x() / cell_) + 1;
  ny_ = static_cast<int>(extent.y() / cell_) + 1;
  auto cell_of = [&](const Vec2& s) {
    const int i = std::min(nx_ - 1, static_cast<int>((s.x() - origin_.x()) / cell_));
    const int j = std::min(ny_ - 1, static_cast<int>((s.y() - origin_.y()) / cell_));
    return j * nx_ + i;
  };
  start_.assign(static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_) + 1, 0);
  for (const Vec2& s : all_) ++start_[static_cast<std::size_t>(cell_of(s)) + 1];
  for (std::size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
  by_cell_.resize(all_.size());
  std::vector<int> fill(start_.begin(), start_.end() - 1);
  for (const Vec2& s : all_) by_cell_[static_cast<std::size_t>(fill[cell_of(s)]++)] = s;
  scan_ = false;
}

double SizingLookup::operator()(const Vec2& p) const {
  double d = std::numeric_limits<double>::infinity();
  if (scan_ || !p.allFinite()) {
    for (const Vec2& s : all_) d = std::min(d, (p - s).norm());
    return all_.empty() ? h_max_ : std::min(h_max_, h_min_ + gradation_ * d);
  }
  // p's cell, which may lie outside the grid; rings around it, clipped to the grid. Every
  // seed outside rings 0..k lies more than k·cell from p, so the search may stop once the
  // nearest seen is no farther than that, or once k·cell passes the reach.
  const double fx = std::floor((p.x() - origin_.x()) / cell_);
  const double fy = std::floor((p.y() - origin_.y()) / cell_);
  // Rings that cannot meet the grid are skipped by starting from the nearest grid cell.
  const double gap_x = std::max({0.0, -fx, fx - (nx_ - 1)});
  const double gap_y = std::max({0.0, -fy, fy - (ny_ - 1)});
  const double gap = std::max(gap_x, gap_y);
  if ((gap - 1.0) * cell_ > reach_) return h_max_;
  const auto ci = static_cast<long long>(fx), cj = static_cast<long long>(fy);
  auto visit = [&](long long i, long long j) {
    if (i < 0 || j < 0 || i >= nx_ || j >= ny_) return;
    const std::size_t c =
        static_cast<std::size_t>(j) * static_cast<std::size_t>(nx_) + static_cast<std::size_t>(i);
    for (int k = start_[c]; k < start_[c + 1]; ++k)
      d = std::min(d, (p - by_cell_[static_cast<std::size_t>(k)]).norm());
  };
  for (long long k = static_cast<long long>(gap);; ++k) {
    if (k == 0) {
      visit(ci, cj);
    } else {
      for (long long i = ci - k; i <= ci + k; ++i) {
        visit(i, cj - k);
        visit(i, cj + k);
      }
      for (long long j = cj - k + 1; j <= cj + k - 1; ++j) {
        visit(ci - k, j);
        visit(ci + k, j);
      }
    }
    // Unseen seeds are at least this far (less a margin for the rounding of cell indices).
    const double cleared = (static_cast<double>(k) - 1e-6) * cell_;
    if (d <= cleared || cleared > reach_) break;
  }
  return std::min(h_max_, h_min_ + gradation_ * d);
}

}  // namespace lamina
