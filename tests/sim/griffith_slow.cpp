// Griffith's answer under fracture.criterion "energy": a plate with a central crack, pulled
// slowly across it, starts to grow the crack at σ_c = √(E·G_c / (π·a·sec(π·a/W))), whatever
// the size of the elements at its tips (docs/fracture.md has the whole table and
// scripts/griffith-table makes it); and a strip with no crack cracks at its strength.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <string>

#include "sim/sim_fixture.hpp"

namespace lamina {
namespace {

constexpr double kWidth = 0.4, kHeight = 0.6;
constexpr double kYoung = 1.75e6, kFractureEnergy = 60.0, kThickness = 0.25e-3;

/// Griffith's critical remote stress for a centre crack of half-length a, Pa.
double griffith_stress(double a) {
  return std::sqrt(kYoung * kFractureEnergy / (M_PI * a / std::cos(M_PI * a / kWidth)));
}

/// The plate with a crack of half-length `a` across its middle, its tips meshed at `h`, grips
/// on the bottom and top edges pulled apart over 2 s until the far field is 1.4 σ_c.
std::string griffith_plate(double a, double h) {
  const double pull = 1.4 * griffith_stress(a) * kHeight / (2.0 * kYoung);
  const std::string y = std::to_string(kHeight / 2);
  auto grip = [&](double y0, double y1, double dy) {
    return R"({"region": {"box": [[-0.01, )" + std::to_string(y0) + "], [" +
           std::to_string(kWidth + 0.01) + ", " + std::to_string(y1) + R"(]]},
               "keyframes": [{"t": 0, "translate": [0, 0, 0]},
                             {"t": 2, "translate": [0, )" +
           std::to_string(dy) + ", 0]}]}";
  };
  return R"({"version": 1, "seed": 1, "gravity": [0, 0, 0],
    "time": {"fps": 30, "substeps": 10, "frames": 60},
    "materials": {"paper": {"fracture_energy": )" +
         std::to_string(kFractureEnergy) + R"(}},
    "sheet": {"size": [)" +
         std::to_string(kWidth) + ", " + std::to_string(kHeight) + R"(], "notches": [[[)" +
         std::to_string(kWidth / 2 - a) + ", " + y + "], [" + std::to_string(kWidth / 2 + a) +
         ", " + y + R"(]]],
              "layers": [{"material": "paper"}]},
    "mesh": {"max_edge": 0.025, "min_edge": )" +
         std::to_string(h) + R"(},
    "fracture": {"criterion": "energy"},
    "handles": [)" +
         grip(-0.01, 0.01, -pull) + ", " + grip(kHeight - 0.01, kHeight + 0.01, pull) + "]}";
}

struct FirstCrack {
  double stress = 0.0;  ///< remote stress when it grew, Pa
  Vec2 point = Vec2::Zero();
};

/// Runs the plate until its crack first grows; the remote stress is the top grip's pull over
/// the plate's cross-section, averaged over that frame and the one before.
FirstCrack first_crack(double a, double h) {
  Simulation sim(test::scene_from(griffith_plate(a, h)));
  double before = 0.0;
  while (sim.frame() < sim.scene().time.frames) {
    const FrameStats st = sim.advance_frame();
    const double force = st.handle_forces.at(1).y();
    if (st.new_cuts > 0)
      return {0.5 * (before + force) / (kWidth * kThickness), st.cut_log.front().point};
    before = force;
  }
  ADD_FAILURE() << "the crack did not grow";
  return {};
}

TEST(Griffith, CentreCrackGrowsAtGriffithsStressOnCoarseAndFineTips) {
  const tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
  // a = 4 cm on 4 mm tips and a = 8 cm on 2 mm tips: 10 and 40 tip elements per half-length.
  for (const auto& [a, h] : {std::pair{0.04, 0.004}, std::pair{0.08, 0.002}}) {
    const FirstCrack crack = first_crack(a, h);
    const double expected = griffith_stress(a);
    EXPECT_NEAR(crack.stress / expected, 1.0, 0.1)
        << "a = " << a << ", h = " << h << ": " << crack.stress << " Pa against " << expected;
    // It grows from one of its tips, not from a node beside them.
    const double off_tip = std::min((crack.point - Vec2(kWidth / 2 - a, kHeight / 2)).norm(),
                                    (crack.point - Vec2(kWidth / 2 + a, kHeight / 2)).norm());
    EXPECT_LT(off_tip, 1e-9) << "a = " << a << ", h = " << h;
  }
}

/// A strip 0.1 × 0.4 m of Table 1 paper (strength 15 N/m / 0.25 mm = 60 kPa) with no notch,
/// on a uniform mesh of `h`, gripped over its end centimetres and pulled apart over 2 s to
/// 1.4 times the strain at its strength, under "energy".
std::string uniform_strip(double h) {
  const double pull = 1.4 * 60e3 / kYoung * 0.38;
  return R"({"version": 1, "gravity": [0, 0, 0], "time": {"frames": 60},
    "materials": {"paper": {}}, "sheet": {"size": [0.1, 0.4]},
    "mesh": {"max_edge": )" +
         std::to_string(h) + R"(, "min_edge": )" + std::to_string(h) +
         R"(, "adaptive": false},
    "fracture": {"criterion": "energy"},
    "handles": [{"region": {"box": [[0, 0], [0.1, 0.01]]}},
                {"region": {"box": [[0, 0.39], [0.1, 0.4]]},
                 "keyframes": [{"t": 0, "translate": [0, 0, 0]},
                               {"t": 2, "translate": [0, )" +
         std::to_string(pull) + R"(, 0]}]}]})";
}

TEST(UniformStrip, CracksAtItsStrengthOnCoarseAndFineMeshes) {
  // Where a grip meets a free edge the stress concentrates, more on finer meshes: a node's
  // own test there cracked at 0.94, 0.90 and 0.76 of the strength on 2 cm, 1 cm and 5 mm
  // meshes. The averaged strength (docs/fracture.md) takes it over ½·ℓ_ch = 2 cm of material:
  // measured 0.962, 0.972 and 0.982.
  const tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
  for (double h : {0.02, 0.005}) {
    Simulation sim(test::scene_from(uniform_strip(h)));
    double before = 0.0, stress = 0.0;
    while (sim.frame() < sim.scene().time.frames && stress == 0.0) {
      const FrameStats st = sim.advance_frame();
      const double force = st.handle_forces.at(1).y();
      if (st.new_cuts > 0) stress = 0.5 * (before + force) / (0.1 * kThickness);
      before = force;
    }
    ASSERT_GT(stress, 0.0) << "h = " << h << ": the strip did not crack";
    EXPECT_NEAR(stress / 60e3, 1.0, 0.05) << "h = " << h << ": " << stress << " Pa";
  }
}

}  // namespace
}  // namespace lamina
