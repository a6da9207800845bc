// SizingLookup: the sizing field from a grid of its seeds gives the same bits as the spec's
// scan over all of them, wherever it is asked.
#include <gtest/gtest.h>

#include <random>

#include "lamina/geometry/sizing_field.hpp"

namespace lamina {
namespace {

// Seeds in the unit square: half spread out, half along a crack-like line with the short rays
// of points remeshing puts ahead of a tip.
std::vector<Vec2> seeds(std::size_t count, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Vec2> out;
  for (std::size_t k = 0; k < count; ++k) {
    if (k % 2 == 0) {
      out.emplace_back(u(rng), u(rng));
    } else {
      const double t = u(rng);
      out.emplace_back(t, 0.5 + 0.05 * std::sin(9.0 * t));
    }
  }
  return out;
}

// Points inside, on the seeds, on multiples of small cell sizes, and far outside.
std::vector<Vec2> queries(const std::vector<Vec2>& s, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-0.3, 1.3), far(-50.0, 50.0);
  std::vector<Vec2> out;
  for (int k = 0; k < 4000; ++k) out.emplace_back(u(rng), u(rng));
  for (int k = 0; k < 200; ++k) out.emplace_back(far(rng), far(rng));
  for (std::size_t k = 0; k < s.size() && k < 300; ++k) out.push_back(s[k]);
  for (int i = 0; i <= 40; ++i)
    for (int j = 0; j <= 40; j += 8) out.emplace_back(0.02 * i, 0.02 * j);
  return out;
}

void expect_same(const SizingSpec& spec, const std::vector<Vec2>& points) {
  const SizingLookup lookup(spec);
  int differ = 0;
  for (const Vec2& p : points) differ += lookup(p) == spec(p) ? 0 : 1;
  EXPECT_EQ(differ, 0) << spec.seeds.size() << " seeds, h " << spec.h_min << ".." << spec.h_max
                       << ", gradation " << spec.gradation;
}

TEST(SizingLookup, GivesTheSpecsBitsForEveryNumberOfSeeds) {
  std::mt19937_64 rng(8);
  for (const std::size_t count : {0u, 1u, 5u, 31u, 32u, 33u, 500u, 5000u}) {
    SizingSpec spec;
    spec.h_max = 0.05;
    spec.h_min = 0.01;
    spec.gradation = 0.5;
    spec.seeds = seeds(count, rng);
    expect_same(spec, queries(spec.seeds, rng));
  }
}

TEST(SizingLookup, GivesTheSpecsBitsForShortAndLongReaches) {
  std::mt19937_64 rng(9);
  const std::vector<Vec2> s = seeds(2000, rng);
  const std::vector<Vec2> q = queries(s, rng);
  // (h_min, h_max, gradation): reaches of 1e-6 m (a grid the seeds' spread makes coarser),
  // 8 cm, 4 m (one cell), and the cases that fall back to a scan: no gradation, h_min = h_max.
  const double cases[][3] = {{0.01, 0.0100005, 0.5}, {0.01, 0.05, 0.5}, {0.005, 0.4, 0.1},
                             {0.01, 0.05, 0.0},      {0.02, 0.02, 0.5}, {0.01, 0.05, 1e-300}};
  for (const auto& c : cases) {
    SizingSpec spec;
    spec.h_min = c[0];
    spec.h_max = c[1];
    spec.gradation = c[2];
    spec.seeds = s;
    expect_same(spec, q);
  }
}

TEST(SizingLookup, SeedsOnOnePointOrOneLine) {
  std::mt19937_64 rng(10);
  SizingSpec spec;
  spec.seeds.assign(100, Vec2(0.25, 0.75));
  expect_same(spec, queries(spec.seeds, rng));
  spec.seeds.clear();
  for (int k = 0; k < 100; ++k) spec.seeds.emplace_back(0.01 * k, 0.3);
  expect_same(spec, queries(spec.seeds, rng));
}

}  // namespace
}  // namespace lamina
