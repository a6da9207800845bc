// Griffith's answer under fracture.criterion "energy": a plate with a central crack, pulled
// slowly across it, starts to grow the crack at σ_c = √(E·G_c / (π·a·sec(π·a/W))), whatever
// the size of the elements at its tips (docs/fracture.md has the whole table and
// scripts/griffith-table makes it); and a strip with no crack cracks at its strength.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <string>

#include "lamina/fracture/energy_release.hpp"
#include "sim/sim_fixture.hpp"

namespace lamina {
namespace {

constexpr double kWidth = 0.4, kHeight = 0.6;
constexpr double kYoung = 1.75e6, kFractureEnergy = 60.0, kThickness = 0.25e-3;

/// Griffith's critical remote stress for a centre crack of half-length a, Pa.
double griffith_stress(double a) {
  return std::sqrt(kYoung * kFractureEnergy / (M_PI * a / std::cos(M_PI * a / kWidth)));
}

/// Griffith's critical remote stress for an edge crack of depth a (Tada's shape factor), Pa.
double edge_griffith_stress(double a) {
  const double x = a / kWidth;
  const double shape = 1.12 - 0.231 * x + 10.55 * x * x - 21.72 * x * x * x + 30.39 * x * x * x * x;
  return std::sqrt(kYoung * kFractureEnergy / (M_PI * a)) / shape;
}

enum class Crack { Centre, Edge };

/// The plate with a crack of half-length `a` across its middle (or of depth `a` from its left
/// edge), its tips meshed at `h`, `height` tall, grips on the bottom and top edges pulled
/// apart over 2 s until the far field is 1.4 σ_c. `enabled` false keeps the crack from growing.
std::string griffith_plate(double a, double h, Crack crack = Crack::Centre, double height = kHeight,
                           bool enabled = true) {
  const double critical = crack == Crack::Centre ? griffith_stress(a) : edge_griffith_stress(a);
  const double pull = 1.4 * critical * height / (2.0 * kYoung);
  const std::string y = std::to_string(height / 2);
  const double x0 = crack == Crack::Centre ? kWidth / 2 - a : 0.0;
  const double x1 = crack == Crack::Centre ? kWidth / 2 + a : a;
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
         std::to_string(kWidth) + ", " + std::to_string(height) + R"(], "notches": [[[)" +
         std::to_string(x0) + ", " + y + "], [" + std::to_string(x1) + ", " + y + R"(]]],
              "layers": [{"material": "paper"}]},
    "mesh": {"max_edge": 0.025, "min_edge": )" +
         std::to_string(h) + R"(},
    "fracture": {"criterion": "energy", "enabled": )" +
         std::string(enabled ? "true" : "false") + R"(},
    "handles": [)" +
         grip(-0.01, 0.01, -pull) + ", " + grip(height - 0.01, height + 0.01, pull) + "]}";
}

struct FirstCrack {
  double stress = 0.0;  ///< remote stress when it grew, Pa
  Vec2 point = Vec2::Zero();
};

/// Runs `scene` until its crack first grows; the remote stress is the top grip's pull over
/// the plate's cross-section, averaged over that frame and the one before.
FirstCrack first_crack(const std::string& scene) {
  Simulation sim(test::scene_from(scene));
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
    const FirstCrack crack = first_crack(griffith_plate(a, h));
    const double expected = griffith_stress(a);
    EXPECT_NEAR(crack.stress / expected, 1.0, 0.1)
        << "a = " << a << ", h = " << h << ": " << crack.stress << " Pa against " << expected;
    // It grows from one of its tips, not from a node beside them.
    const double off_tip = std::min((crack.point - Vec2(kWidth / 2 - a, kHeight / 2)).norm(),
                                    (crack.point - Vec2(kWidth / 2 + a, kHeight / 2)).norm());
    EXPECT_LT(off_tip, 1e-9) << "a = " << a << ", h = " << h;
  }
}

TEST(Griffith, EdgeCrackGrowsAtGriffithsStressOnCoarseAndFineTips) {
  const tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
  // An edge crack 4 cm deep on 4 and 2 mm tips, the plate 1.6 m tall: its grips clamp the
  // ends, and the moment they hold against the crack's opening falls as the plate lengthens
  // (0.6 m tall: 1.13 of σ_c on 4 mm tips).
  for (double h : {0.004, 0.002}) {
    const FirstCrack crack = first_crack(griffith_plate(0.04, h, Crack::Edge, 1.6));
    const double expected = edge_griffith_stress(0.04);
    EXPECT_NEAR(crack.stress / expected, 1.0, 0.1)
        << "h = " << h << ": " << crack.stress << " Pa against " << expected;
    EXPECT_LT((crack.point - Vec2(0.04, 0.8)).norm(), 1e-9) << "h = " << h;
  }
}

/// The release rate the domain integral reads at the right tip of the centre crack of
/// half-length a, on tips of h with a domain of `elements` tip edges, when the plate is held
/// at `load` times σ_c; and the remote stress then, Pa.
struct TipReading {
  double energy_release = 0.0, stress = 0.0;
};
TipReading tip_reading(double a, double h, double load, const std::vector<double>& elements,
                       std::vector<double>* releases) {
  Simulation sim(test::scene_from(griffith_plate(a, h, Crack::Centre, kHeight, false)));
  const int frames = static_cast<int>(std::lround(load / 1.4 * 60.0));
  double force = 0.0;
  for (int f = 0; f < frames; ++f) force = sim.advance_frame().handle_forces.at(1).y();
  const SheetData& sheet = sim.sheet();
  const Vec2 right(kWidth / 2 + a, kHeight / 2);
  CrackTip tip;
  for (const CrackTip& t : layer_crack_tips(sheet.mesh, 0))
    if ((Vec2(sheet.mesh.X.row(t.vertex)) - right).norm() < 1e-9) tip = t;
  EXPECT_GE(tip.vertex, 0) << "no crack tip at the notch's right end";
  CrackPath path;
  path.origin = right;
  path.direction = Vec2::UnitX();
  path.ray[0].used = true;
  path.ray[0].reach = h;
  path.ray[0].end = right + Vec2(h, 0.0);
  for (double e : elements)
    releases->push_back(
        tip_energy_release(sheet.mesh, *sheet.fans, sheet.model, sheet.state.x, 0, tip, path, e)
            .energy_release);
  return {releases->front(), force / (kWidth * kThickness)};
}

TEST(Griffith, TheDomainIntegralReadsFeddersensReleaseRateOnAnyTipAndDomain) {
  const tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
  // The plate with a 4 cm half-crack held at 0.7 σ_c (the crack not allowed to grow): the
  // release rate at its tip is G = π·a·sec(π·a/W)·σ²/E for the remote stress σ, whatever the
  // tip's elements and however many rings of them the domain spans. Measured: 0.919, 0.969 and
  // 1.001 of it on 8, 4 and 2 mm tips (the coarse mesh is stiffer), the three domains within
  // 2 % of each other.
  constexpr double a = 0.04;
  for (const auto& [h, tolerance] :
       {std::pair{0.008, 0.1}, std::pair{0.004, 0.05}, std::pair{0.002, 0.02}}) {
    std::vector<double> releases;
    const TipReading r = tip_reading(a, h, 0.7, {4.0, 2.0, 8.0}, &releases);
    const double expected = M_PI * a / std::cos(M_PI * a / kWidth) * r.stress * r.stress / kYoung;
    EXPECT_NEAR(r.energy_release / expected, 1.0, tolerance)
        << "h = " << h << ": " << r.energy_release << " J/m² against " << expected;
    for (double g : releases) EXPECT_NEAR(g / r.energy_release, 1.0, 0.03) << "h = " << h;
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
    // A frame's handle force is its substeps' mean, about the force at mid-frame. The loop
    // runs after every substep, so the first cut comes within its frame: the force then is
    // the frame before's mean plus one frame's rise, give or take half of it (1.2 % of the
    // strength).
    double previous = 0.0, before = 0.0, stress = 0.0;
    while (sim.frame() < sim.scene().time.frames && stress == 0.0) {
      const FrameStats st = sim.advance_frame();
      if (st.new_cuts > 0) stress = (2.0 * before - previous) / (0.1 * kThickness);
      previous = before;
      before = st.handle_forces.at(1).y();
    }
    ASSERT_GT(stress, 0.0) << "h = " << h << ": the strip did not crack";
    EXPECT_NEAR(stress / 60e3, 1.0, 0.05) << "h = " << h << ": " << stress << " Pa";
  }
}

}  // namespace
}  // namespace lamina
