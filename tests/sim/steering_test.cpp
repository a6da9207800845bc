// A frame substep by substep, and handles steered between frames (sim/steering.hpp).
#include <gtest/gtest.h>

#include "lamina/core/error.hpp"
#include "lamina/physics/keyframes.hpp"
#include "lamina/sim/steering.hpp"
#include "sim_fixture.hpp"

namespace lamina {
namespace {

// tests/python/scenes/two_notches.json: a strip with two notches in its top edge and three
// grips along it that hold still.
Scene notched_strip() {
  return load_scene(test::source_dir() / "tests" / "python" / "scenes" / "two_notches.json");
}

Keyframe key(double t, const Vec3& translate, const Vec3& rotate = Vec3::Zero()) {
  Keyframe k;
  k.t = t;
  k.translate = translate;
  k.rotate_deg = rotate;
  return k;
}

TEST(Steering, TheKeyframeAtATimeGivesThePoseThere) {
  const Vec3 pivot(0.1, 0.2, 0.3);
  std::vector<Keyframe> keys = {key(0.0, Vec3(0, 0, 0)), key(0.5, Vec3(1, 0, 0), Vec3(0, 0, 40))};
  keys[1].pivot = Vec3(1, 1, 1);
  for (double t : {-1.0, 0.0, 0.1, 0.25, 0.5, 2.0}) {
    const Keyframe k = keyframe_at(keys, t, pivot);
    const RigidPose a = pose_at(keys, t, pivot), b = pose_at({k}, t, pivot);
    EXPECT_LT((a.rotation - b.rotation).norm(), 1e-15) << t;
    EXPECT_LT((a.translation - b.translation).norm(), 1e-15) << t;
  }
  // Between keyframes with one pivot given, the other is the default: halfway, their mean.
  EXPECT_LT((*keyframe_at(keys, 0.25, pivot).pivot - Vec3(0.55, 0.6, 0.65)).norm(), 1e-15);
  EXPECT_FALSE(keyframe_at({key(0, Vec3(0, 0, 1))}, 3.0, pivot).pivot.has_value());
  // No keyframes: the rest pose.
  EXPECT_EQ(keyframe_at({}, 1.0, pivot).translate, Vec3::Zero());
}

TEST(Steering, KeyframesBeforeNowStayAndTheTargetEndsThem) {
  const std::vector<Keyframe> keys = {key(0.0, Vec3(0, 0, 0)), key(1.0, Vec3(2, 0, 0)),
                                      key(2.0, Vec3(0, 0, 0))};
  const std::vector<Keyframe> out =
      steer_keyframes(keys, 0.5, key(0.75, Vec3(0, 3, 0)), Vec3::Zero());
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[0].t, 0.0);
  EXPECT_EQ(out[1].t, 0.5);
  EXPECT_EQ(out[1].translate, Vec3(1, 0, 0));  // where the old motion was at 0.5
  EXPECT_EQ(out[2].translate, Vec3(0, 3, 0));
  // A keyframe at now is kept, not doubled.
  EXPECT_EQ(steer_keyframes(keys, 1.0, key(1.5, Vec3(0, 0, 1)), Vec3::Zero()).size(), 3u);
  EXPECT_THROW(steer_keyframes(keys, 1.0, key(1.0, Vec3::Zero()), Vec3::Zero()), Error);
}

TEST(Steering, SubstepsAddUpToTheFrameBitForBit) {
  Simulation by_frame(notched_strip()), by_substep(notched_strip());
  for (Simulation* sim : {&by_frame, &by_substep})
    sim->set_handle_keyframes(0, {key(0, Vec3::Zero()), key(0.1, Vec3(-0.006, 0, 0))});
  for (int f = 0; f < 2; ++f) {
    const FrameStats a = by_frame.advance_frame();
    std::optional<FrameStats> b;
    int substeps = 0;
    while (!b) {
      b = by_substep.advance_substep();
      ++substeps;
      if (!b) {
        EXPECT_EQ(by_substep.substeps_into_frame(), substeps);
      }
    }
    EXPECT_EQ(substeps, 5);
    EXPECT_EQ(a.new_cuts, b->new_cuts);
    EXPECT_EQ(a.pcg_iterations, b->pcg_iterations);
  }
  EXPECT_EQ(by_frame.state().x, by_substep.state().x);
  EXPECT_EQ(by_frame.state().v, by_substep.state().v);
  EXPECT_GT(by_frame.measure().cuts[0], 4);  // it tore past the two notches' four edges
  by_substep.advance_substep();
  EXPECT_THROW(by_substep.checkpoint("hash"), Error);
}

TEST(Steering, BadIndicesAndKeyframesAreRefusedAndChangeNothing) {
  Simulation sim(notched_strip());
  auto kind = [](auto&& call) {
    try {
      call();
    } catch (const Error& e) {
      return e.kind();
    }
    return ErrorKind::Simulation;
  };
  EXPECT_EQ(kind([&] { sim.set_handle_keyframes(3, {}); }), ErrorKind::Usage);
  EXPECT_EQ(kind([&] { sim.set_handle_keyframes(-1, {}); }), ErrorKind::Usage);
  EXPECT_EQ(kind([&] { sim.set_obstacle_keyframes(0, {}); }), ErrorKind::Usage);
  EXPECT_EQ(kind([&] {
              sim.set_handle_keyframes(0, {key(0.2, Vec3::Zero()), key(0.1, Vec3::Zero())});
            }),
            ErrorKind::Usage);
  EXPECT_EQ(kind([&] { sim.set_handle_keyframes(0, {key(-1, Vec3::Zero())}); }), ErrorKind::Usage);
  Keyframe nan = key(0.1, Vec3(std::nan(""), 0, 0));
  EXPECT_EQ(kind([&] { sim.set_handle_keyframes(0, {nan}); }), ErrorKind::Usage);
  EXPECT_EQ(sim.scene_revision(), 0);
  EXPECT_TRUE(sim.scene().handles[0].keyframes.empty());
  sim.set_handle_keyframes(0, {key(0, Vec3::Zero())});
  EXPECT_EQ(sim.scene_revision(), 1);
}

}  // namespace
}  // namespace lamina
