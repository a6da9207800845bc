#include "lamina/physics/coarse_level_schedule.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace lamina {
namespace {

// The run substeps (frame · substeps + substep) on which the coarse levels are built afresh.
std::vector<long long> builds(int substeps_per_frame, int frames) {
  std::vector<long long> out;
  for (int f = 0; f < frames; ++f)
    for (int k = 0; k < substeps_per_frame; ++k)
      if (!may_reuse_coarse_levels(f, substeps_per_frame, k))
        out.push_back(static_cast<long long>(f) * substeps_per_frame + k);
  return out;
}

TEST(CoarseLevelSchedule, BuildsEveryFifthSubstepOfTheRunAndOnEveryFramesFirst) {
  // 10 and 5 substeps a frame build on the same substeps of the run, so the frame rate of
  // runs at one Δt changes nothing.
  const std::vector<long long> every5 = {0, 5, 10, 15, 20, 25, 30, 35};
  EXPECT_EQ(builds(10, 4), every5);
  EXPECT_EQ(builds(5, 8), every5);
  // 4 substeps a frame: the frames' starts as well (where a checkpoint may fall).
  EXPECT_EQ(builds(4, 5), (std::vector<long long>{0, 4, 5, 8, 10, 12, 15, 16}));
  // One substep a frame: every substep is a frame's first.
  EXPECT_EQ(builds(1, 4), (std::vector<long long>{0, 1, 2, 3}));
}

}  // namespace
}  // namespace lamina
