// The energy ledger: every flow from its own mechanism, and a balance that closes.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "lamina/core/rng.hpp"
#include "lamina/physics/energy_ledger.hpp"
#include "sim/sim_fixture.hpp"

namespace lamina {
namespace {

/// Flows and balance summed over frames.
struct Totals {
  EnergyFlows flows;
  double balance = 0.0, change = 0.0;
  int cuts = 0;
  void add(const FrameStats& s) {
    flows += s.energy_flows;
    balance += s.energy_balance();
    change += s.energy_end.total() - s.energy_start.total();
    cuts += s.new_cuts;
  }
  /// Σ|term| over every flow: the scale the balance is measured against.
  double magnitude() const {
    const EnergyFlows& f = flows;
    return std::abs(f.handles) + std::abs(f.bodies) + std::abs(f.contact) + std::abs(f.fracture) +
           std::abs(f.damping) + std::abs(f.drag) + std::abs(f.integrator) +
           std::abs(f.linearisation) + std::abs(f.strain_limit) + std::abs(f.layer_order) +
           std::abs(f.self_contact) + std::abs(f.springs_broken) + std::abs(f.remesh);
  }
};

Totals run(Simulation& sim, int frames) {
  Totals t;
  for (int f = 0; f < frames; ++f) t.add(sim.advance_frame());
  return t;
}

/// A 10 × 10 cm sheet of default paper falling freely for 0.3 s from rest, with the given
/// damping and drag, no fracture.
Scene falling_sheet(double alpha, double beta, double drag) {
  return test::scene_from(R"({"version": 1, "time": {"fps": 30, "substeps": 10},
    "materials": {"paper": {"rayleigh_alpha": )" +
                          std::to_string(alpha) + R"(, "rayleigh_beta": )" + std::to_string(beta) +
                          R"(, "air_drag": )" + std::to_string(drag) +
                          R"(}},
    "sheet": {"size": [0.1, 0.1]}, "mesh": {"max_edge": 0.02, "min_edge": 0.02},
    "fracture": {"enabled": false}})");
}

TEST(EnergyLedger, AFreelyFallingSheetLosesWhatBackwardEulerSays) {
  // A rigid free fall under backward Euler: each step v⁺ = v + gΔt, x⁺ = x + Δt v⁺, so the
  // sheet's energy drops by exactly ½M g²Δt² a step, and the ledger books that as the
  // integrator's: ½M g² Δt T over T seconds.
  Simulation sim(falling_sheet(0.0, 0.0, 1.0));
  const int frames = 9;
  const Totals t = run(sim, frames);
  double mass = 0.0;
  for (double m : sim.model().mass) mass += m;
  const double dt = sim.scene().time.dt(), T = frames / sim.scene().time.fps;
  const double g2 = sim.scene().gravity.squaredNorm();
  EXPECT_NEAR(t.flows.integrator / (0.5 * mass * g2 * dt * T), 1.0, 1e-6);
  EXPECT_NEAR(t.change / (-0.5 * mass * g2 * dt * T), 1.0, 1e-6);
  EXPECT_EQ(t.flows.damping, 0.0);
  EXPECT_EQ(t.flows.drag, 0.0);
  EXPECT_EQ(t.flows.work(), 0.0);
  EXPECT_LT(std::abs(t.balance), 1e-6 * t.magnitude());
}

TEST(EnergyLedger, DampingAndDragAreBookedWhereTheyAct) {
  // With Rayleigh damping and drag the fall is slower; the ledger books each from its own
  // formula, and the books still close to rounding.
  Simulation sim(falling_sheet(0.45, 0.002, 0.999));
  const Totals t = run(sim, 9);
  EXPECT_GT(t.flows.damping, 0.0);
  EXPECT_GT(t.flows.drag, 0.0);
  EXPECT_GT(t.flows.integrator, 0.0);
  EXPECT_LT(std::abs(t.balance), 1e-6 * t.magnitude());
}

/// A 10 × 15 cm sheet of default paper with a 2 cm notch from its left edge, its top and
/// bottom pulled 1 cm apart each over `seconds`, no gravity, shipped defaults otherwise.
Scene notched_plate_pull(double seconds, const std::string& layers = R"([{"material": "paper"}])",
                         const std::string& extra = "") {
  const std::string T = std::to_string(seconds);
  return test::scene_from(R"({"version": 1, "gravity": [0, 0, 0], )" + extra + R"(
    "materials": {"paper": {}},
    "sheet": {"size": [0.1, 0.15], "notches": [[[0.0, 0.075], [0.02, 0.075]]], "layers": )" +
                          layers + R"(},
    "handles": [
      {"region": {"box": [[0.0, 0.0], [0.1, 0.01]]},
       "keyframes": [{"t": 0, "translate": [0, 0, 0]}, {"t": )" +
                          T + R"(, "translate": [0, -0.01, 0]}]},
      {"region": {"box": [[0.0, 0.14], [0.1, 0.15]]},
       "keyframes": [{"t": 0, "translate": [0, 0, 0]}, {"t": )" +
                          T + R"(, "translate": [0, 0.01, 0]}]}]})");
}

TEST(EnergyLedger, ASlowNotchedPlatePullClosesWithinTwoPercentOfTheWork) {
  // Pulled over 1.5 s the plate tears from its notch. The ledger's closed-form terms alone
  // (everything but the linearisation, which is measured from each element's own energy)
  // explain the sheet's energy to within 2 % of the work the handles did, and with it the
  // books close to rounding.
  Simulation sim(notched_plate_pull(1.5));
  const Totals t = run(sim, 40);
  ASSERT_GE(t.cuts, 3);  // it tore
  EXPECT_GT(t.flows.handles, 0.0);
  EXPECT_GT(t.flows.fracture, 0.0);
  EXPECT_GT(t.flows.damping, 0.0);
  EXPECT_LT(std::abs(t.flows.linearisation), 0.02 * t.flows.handles);
  EXPECT_LT(std::abs(t.balance), 1e-6 * t.flows.handles);
  std::printf(
      "work %.4e J, fracture %.4e, damping %.4e, integrator %.4e, linearisation %.4e, "
      "balance %.3e\n",
      t.flows.handles, t.flows.fracture, t.flows.damping, t.flows.integrator, t.flows.linearisation,
      t.balance);
}

TEST(EnergyLedger, SpringsThatBreakArePaidFor) {
  // A top layer peeled off a held bottom one: the springs between them break one row after
  // another, each booked with the energy it held, and the books close to rounding. (Peeled
  // at 10 cm/s, the solve's linearisation puts more energy into the sheet than the handle
  // does, and the strain limiter takes most of it out again: the ledger shows it, it does not
  // hide it.)
  Simulation sim(test::scene_from(R"({"version": 1, "gravity": [0, 0, 0],
    "materials": {"paper": {}}, "fracture": {"enabled": false},
    "sheet": {"size": [0.1, 0.05], "layers": [{"material": "paper"}, {"material": "paper"}]},
    "mesh": {"max_edge": 0.01, "min_edge": 0.01},
    "handles": [
      {"region": {"box": [[0.0, 0.0], [0.1, 0.05]]}, "layers": [1]},
      {"region": {"box": [[0.09, 0.0], [0.1, 0.05]]}, "layers": [0],
       "keyframes": [{"t": 0, "translate": [0, 0, 0]}, {"t": 0.3, "translate": [0, 0, 0.03]}]}]})"));
  const int springs = static_cast<int>(sim.model().springs.size());
  const Totals t = run(sim, 9);
  int alive = 0;
  for (const Spring& s : sim.model().springs) alive += s.alive ? 1 : 0;
  ASSERT_LT(alive, springs);  // it peeled
  EXPECT_GT(t.flows.springs_broken, 0.0);
  EXPECT_LT(std::abs(t.balance), 1e-6 * t.magnitude());
  std::printf("%d of %d springs broke: %.4e J of %.4e J of work; balance %.3e J\n", springs - alive,
              springs, t.flows.springs_broken, t.flows.handles, t.balance);
}

TEST(EnergyLedger, ContactIsBookedByWhatItChanges) {
  // A sheet dropped 2 cm onto a floor: the floor stops it, and what its projections did to
  // the sheet is booked under contact.
  Simulation sim(test::scene_from(R"({"version": 1, "time": {"fps": 30, "substeps": 10},
    "materials": {"paper": {}},
    "sheet": {"size": [0.1, 0.1], "placement": {"origin": [0, 0, 0.02]}},
    "mesh": {"max_edge": 0.02, "min_edge": 0.02}, "fracture": {"enabled": false},
    "obstacles": [{"type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1]}]})"));
  const Totals t = run(sim, 9);
  EXPECT_NE(t.flows.contact, 0.0);
  EXPECT_LT(std::abs(t.balance), 1e-6 * t.magnitude());
}

TEST(EnergyLedger, ALocalChangeIsTheWholeChange) {
  // Moving a few nodes of a two-layer sheet changes its energy by what local_energy_change
  // sums over the elements, hinges and springs around them.
  Simulation sim(notched_plate_pull(1.0, R"([{"material": "paper"}, {"material": "paper"}])"));
  sim.advance_frame();
  const SheetModel& model = sim.model();
  const Points3 x0 = sim.state().x, v0 = sim.state().v;
  Points3 x1 = x0, v1 = v0;
  Rng rng(5);
  for (int k = 0; k < 12; ++k) {
    const int n = static_cast<int>(rng.uniform(0, model.num_nodes() - 1));
    for (int c = 0; c < 3; ++c) {
      x1(n, c) += rng.uniform(-1e-3, 1e-3);
      v1(n, c) += rng.uniform(-0.1, 0.1);
    }
  }
  const Vec3 g(0.0, 0.0, -9.81);
  const double whole =
      energy_state(model, x1, v1, g).total() - energy_state(model, x0, v0, g).total();
  const double local = local_energy_change(model, x0, v0, x1, v1, g);
  ASSERT_GT(std::abs(whole), 0.0);
  EXPECT_NEAR(local / whole, 1.0, 1e-9);
}

}  // namespace
}  // namespace lamina
