// The forager: the chemical field, sensors, taste and eating, locomotion against barriers,
// the conditions' wiring, determinism, and validation. Every scenario here is built in the
// test (test_scenarios.hpp), never the calibrated paper scenario.
#include "invalid_message.hpp"
#include "unstuck/forager.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "condition_names.hpp"
#include "test_scenarios.hpp"
#include "unstuck/error.hpp"

namespace unstuck {
namespace {

using testing::open_scenario;
using testing::walled_scenario;

using unstuck::testing::invalid_message;

PatchState patch(Vec2 c, double size, double radius) { return {c, size, radius, false}; }

// ---- Field ---------------------------------------------------------------------------------

TEST(Forager, FieldFallsAsInverseSquareOfDistance) {
  const ForagerModel model(open_scenario());
  const std::vector<PatchState> one{patch({40, 60}, 2.5, 1.0)};
  for (const double d : {1.5, 3.0, 7.0, 20.0, 55.0}) {
    for (const double angle : {0.0, 1.0, 2.5, -2.0}) {
      const Vec2 at = Vec2{40, 60} + d * Vec2{std::cos(angle), std::sin(angle)};
      const Vec2 twice = Vec2{40, 60} + (2 * d) * Vec2{std::cos(angle), std::sin(angle)};
      const double c = model.concentration(one, at);
      EXPECT_NEAR(c, 2.5 / (d * d), 1e-12 * c) << "d " << d;
      EXPECT_NEAR(c / model.concentration(one, twice), 4.0, 1e-9) << "d " << d;
    }
  }
}

TEST(Forager, FieldSumsOverLivePatches) {
  const ForagerModel model(open_scenario());
  std::vector<PatchState> patches{patch({10, 10}, 1.0, 0.5), patch({70, 20}, 3.0, 0.5),
                                  patch({30, 90}, 0.5, 0.5)};
  const Vec2 at{40, 40};
  double expected = 0.0;
  for (const PatchState& p : patches) {
    const Vec2 d = at - p.center;
    expected += p.size / dot(d, d);
  }
  EXPECT_NEAR(model.concentration(patches, at), expected, 1e-15);
  // An eaten patch is no longer sensed.
  patches[1].eaten = true;
  const Vec2 d1 = at - patches[1].center;
  EXPECT_NEAR(model.concentration(patches, at), expected - 3.0 / dot(d1, d1), 1e-15);
  for (PatchState& p : patches) p.eaten = true;
  EXPECT_EQ(model.concentration(patches, at), 0.0);
}

TEST(Forager, FieldInsidePatchIsFiniteRimValue) {
  const ForagerModel model(open_scenario());
  const std::vector<PatchState> one{patch({50, 50}, 4.0, 2.0)};
  const double rim = 4.0 / (2.0 * 2.0);
  EXPECT_EQ(model.concentration(one, {50, 50}), rim);  // the centre: no singularity
  EXPECT_EQ(model.concentration(one, {51, 50}), rim);
  EXPECT_EQ(model.concentration(one, {50, 48.5}), rim);
  EXPECT_NEAR(model.concentration(one, {52, 50}), rim, 1e-15);  // on the rim
  EXPECT_LT(model.concentration(one, {52.01, 50}), rim);         // falls outside
  EXPECT_TRUE(std::isfinite(model.concentration(one, {50, 50})));
}

// ---- Sensors -------------------------------------------------------------------------------

TEST(Forager, SensorsAreLeftAndRightOfHeadingInYDownCoordinates) {
  const Scenario s = open_scenario();
  const ForagerModel model(s);
  for (const double heading : {0.0, 0.5, std::numbers::pi / 2, 2.0, -1.0, -std::numbers::pi / 2}) {
    ForagerState st = model.make_state({50, 30}, heading, 1);
    const Vec2 forward{std::cos(heading), std::sin(heading)};
    const Vec2 l = model.left_sensor(st) - st.position;
    const Vec2 r = model.right_sensor(st) - st.position;
    // On the rim.
    EXPECT_NEAR(norm(l), s.body.radius, 1e-12);
    EXPECT_NEAR(norm(r), s.body.radius, 1e-12);
    // Both ahead, at sensor_angle from the heading.
    EXPECT_NEAR(dot(l, forward), s.body.radius * std::cos(s.body.sensor_angle), 1e-12);
    EXPECT_NEAR(dot(r, forward), s.body.radius * std::cos(s.body.sensor_angle), 1e-12);
    // With y down, "left" of the heading is the side a counter-clockwise-on-screen turn faces:
    // cross(forward, left) < 0 and cross(forward, right) > 0.
    EXPECT_LT(cross(forward, l), 0.0) << "heading " << heading;
    EXPECT_GT(cross(forward, r), 0.0) << "heading " << heading;
  }
  // Concretely: facing +x (right on screen), the left sensor is above (smaller y).
  ForagerState st = model.make_state({50, 30}, 0.0, 1);
  EXPECT_LT(model.left_sensor(st).y, 30.0);
  EXPECT_GT(model.right_sensor(st).y, 30.0);
}

TEST(Forager, HeadingDirectionIsTheHeadingsPortableSineAndCosine) {
  // The step reads the heading's direction from the state (one sine-cosine pair per step, for
  // the new heading): make_state and every step must keep it portable_sin_cos(heading) exactly.
  const ForagerModel model(open_scenario());
  for (double heading = -3.1; heading <= 3.1; heading += 0.05) {
    ForagerState s = model.make_state({50, 30}, heading, 1);
    for (int k = 0; k < 50; ++k) {
      const SinCos sc = portable_sin_cos(s.heading);
      ASSERT_EQ(s.heading_dir.x, sc.cos) << heading << " step " << k;
      ASSERT_EQ(s.heading_dir.y, sc.sin) << heading << " step " << k;
      model.step(testing::condition("stasis+cyclic"), s);
    }
  }
}

// Cumulative turn of the first `steps` steps of a reactive agent at rest position p.
double turn_toward(Vec2 patch_center, double heading, int steps) {
  Scenario s = open_scenario();
  s.arena.patches = {{patch_center, 1.0}};
  s.body.k_v = 0.0;  // turning only, no travel
  const ForagerModel model(s);
  ForagerState st = model.make_state({50, 50}, heading, 1);
  double turn = 0.0;
  for (int k = 0; k < steps; ++k) {
    model.step(testing::condition("reactive"), st);
    turn += st.turn;
  }
  return turn;
}

TEST(Forager, ChemotaxisTurnsTowardTheStrongerSide) {
  // Facing +x, a patch below (+y) is on the right: a right turn is dtheta > 0.
  EXPECT_GT(turn_toward({50, 80}, 0.0, 20), 0.0);
  EXPECT_LT(turn_toward({50, 20}, 0.0, 20), 0.0);
  // Facing +y (down the screen), a patch at smaller x is on the right.
  EXPECT_GT(turn_toward({20, 50}, std::numbers::pi / 2, 20), 0.0);
  EXPECT_LT(turn_toward({80, 50}, std::numbers::pi / 2, 20), 0.0);
}

// ---- Taste and eating ----------------------------------------------------------------------

Scenario still_scenario() {
  Scenario s = open_scenario();
  s.body.k_v = 0.0;
  s.body.k_theta = 0.0;
  return s;
}

TEST(Forager, TasteIsOneOnlyInContact) {
  const Scenario s = still_scenario();
  const ForagerModel model(s);
  const Vec2 c = s.arena.patches[0].center;
  const double touch = s.body.radius + s.food.radius_per_sqrt_size * std::sqrt(1.0);
  for (const double gap : {5.0, 0.5, 1e-6}) {
    ForagerState st = model.make_state(c - Vec2{0, touch + gap}, 0.0, 1);
    model.step(testing::condition("reactive"), st);
    EXPECT_EQ(st.taste, 0.0) << "gap " << gap;
    EXPECT_EQ(st.patches[0].size, 1.0);
  }
  for (const double overlap : {1e-6, 0.5, touch}) {
    ForagerState st = model.make_state(c - Vec2{0, touch - overlap}, 0.0, 1);
    model.step(testing::condition("reactive"), st);
    EXPECT_EQ(st.taste, 1.0) << "overlap " << overlap;
    EXPECT_LT(st.patches[0].size, 1.0);
  }
}

TEST(Forager, ShrinkingPatchLosesContactWithAStillAgent) {
  const Scenario s = still_scenario();
  const ForagerModel model(s);
  const Vec2 c = s.arena.patches[0].center;
  const double touch = s.body.radius + s.food.radius_per_sqrt_size;
  ForagerState st = model.make_state(c - Vec2{touch - 1e-6, 0}, 0.0, 1);
  model.step(testing::condition("reactive"), st);
  EXPECT_EQ(st.taste, 1.0);
  model.step(testing::condition("reactive"), st);
  EXPECT_EQ(st.taste, 0.0);  // the rim receded: the agent must re-approach
}

TEST(Forager, EatingShrinksAtEatRateAndRemovesBelowFloor) {
  const Scenario s = still_scenario();
  const ForagerModel model(s);
  const Vec2 c = s.arena.patches[0].center;
  ForagerState st = model.make_state(c, 0.0, 1);  // at the centre: in contact to the end
  const double bite = s.food.eat_rate * s.dt;
  double previous = st.patches[0].size;
  long long consumed_at = -1;
  for (int k = 1; k <= 1000 && consumed_at < 0; ++k) {
    model.step(testing::condition("reactive"), st);
    ASSERT_EQ(st.taste, 1.0) << "step " << k;
    if (st.patches[0].eaten) {
      consumed_at = k;
      EXPECT_LT(previous - bite, s.food.consumed_below);
      break;
    }
    EXPECT_NEAR(previous - st.patches[0].size, bite, 1e-12) << "step " << k;
    EXPECT_GE(st.patches[0].size, s.food.consumed_below);
    EXPECT_NEAR(st.patches[0].radius, s.food.radius_per_sqrt_size * std::sqrt(st.patches[0].size),
                1e-12);
    // The signal shrinks with the size.
    EXPECT_NEAR(model.concentration(st.patches, c + Vec2{20, 0}), st.patches[0].size / 400.0,
                1e-15);
    EXPECT_EQ(st.patches_left, 1);
    previous = st.patches[0].size;
  }
  const double expected = (1.0 - s.food.consumed_below) / bite;
  EXPECT_NEAR(static_cast<double>(consumed_at), expected, 1.01);
  EXPECT_EQ(st.patches_left, 0);
  EXPECT_EQ(st.patches[0].size, 0.0);
  EXPECT_EQ(st.patches[0].radius, 0.0);
  EXPECT_EQ(model.concentration(st.patches, c + Vec2{20, 0}), 0.0);
  model.step(testing::condition("reactive"), st);
  EXPECT_EQ(st.taste, 0.0);  // gone: nothing left to touch
  EXPECT_EQ(st.patches_left, 0);
}

TEST(Forager, OnlyTheNearestTouchedPatchIsEaten) {
  Scenario s = still_scenario();
  s.arena.patches = {{{40, 80}, 1.0}, {{47, 80}, 1.0}};
  const ForagerModel model(s);
  ForagerState st = model.make_state({43.0, 80.0}, 0.0, 1);  // touches both, nearer the first
  model.step(testing::condition("reactive"), st);
  EXPECT_EQ(st.taste, 1.0);
  EXPECT_LT(st.patches[0].size, 1.0);
  EXPECT_EQ(st.patches[1].size, 1.0);
}

// ---- Locomotion and barriers ---------------------------------------------------------------

TEST(Forager, StraightDriveSpeedIsKvTimesMeanMotorRate) {
  Scenario s = open_scenario(/*motor_bias=*/1.0, /*chemotaxis=*/false);
  const ForagerModel model(s);
  ForagerState st = model.make_state({20, 20}, 0.0, 1);
  for (int k = 0; k < 50; ++k) model.step(testing::condition("reactive"), st);
  // Motors at rate 1 (bias 1, tau = dt), so speed = k_v, straight along +x.
  const Vec2 before = st.position;
  model.step(testing::condition("reactive"), st);
  EXPECT_NEAR(st.position.x - before.x, s.body.k_v * s.dt, 1e-12);
  EXPECT_NEAR(st.position.y, 20.0, 1e-12);
  EXPECT_EQ(st.turn, 0.0);
}

TEST(Forager, TurnRateIsKThetaTimesMotorDifference) {
  Scenario s = open_scenario(0.5, false);
  for (NeuronDef& n : s.network.neurons) {
    if (n.name == "LM") n.bias = 0.7;
    if (n.name == "RM") n.bias = 0.3;
  }
  const ForagerModel model(s);
  ForagerState st = model.make_state({50, 30}, 3.0, 1);
  for (int k = 0; k < 20; ++k) model.step(testing::condition("reactive"), st);
  double x0 = st.position.x, x1 = x0, y0 = st.position.y, y1 = y0;
  for (int k = 0; k < 2000; ++k) {
    const Vec2 before = st.position;
    model.step(testing::condition("reactive"), st);
    // m_l - m_r = 0.4 (a right turn, dtheta > 0); speed k_v (0.7 + 0.3) / 2.
    ASSERT_NEAR(st.turn, s.body.k_theta * 0.4 * s.dt, 1e-12);
    ASSERT_NEAR(norm(st.position - before), s.body.k_v * 0.5 * s.dt, 1e-9);
    // The heading stays in (-pi, pi] as it wraps round.
    ASSERT_GT(st.heading, -std::numbers::pi);
    ASSERT_LE(st.heading, std::numbers::pi);
    x0 = std::min(x0, st.position.x), x1 = std::max(x1, st.position.x);
    y0 = std::min(y0, st.position.y), y1 = std::max(y1, st.position.y);
  }
  // The path is a circle of radius v / omega (here 6.25 u, clear of every wall).
  const double radius = (s.body.k_v * 0.5) / (s.body.k_theta * 0.4);
  EXPECT_NEAR(x1 - x0, 2 * radius, 0.02 * radius);
  EXPECT_NEAR(y1 - y0, 2 * radius, 0.02 * radius);
}

void expect_never_crosses(const Scenario& s, Vec2 start, double heading, int steps) {
  const ForagerModel model(s);
  const double r = s.body.radius;
  const Segment barrier = s.arena.barriers.at(0);
  ForagerState st = model.make_state(start, heading, 3);
  for (int k = 0; k < steps; ++k) {
    model.step(testing::condition("reactive"), st);
    ASSERT_LE(st.position.y, barrier.a.y - r + 1e-9) << "step " << k;
    for (const Segment& solid : model.solids())
      ASSERT_GE(distance(solid, st.position), r - 1e-9) << "step " << k;
  }
  EXPECT_NEAR(st.position.y, barrier.a.y - r, 1e-6);  // pressed against it
  EXPECT_EQ(st.patches_left, 1);
}

TEST(Forager, AgentDrivenStraightAtBarrierStopsAndNeverCrosses) {
  const Scenario s = walled_scenario(1.0, false);
  expect_never_crosses(s, {50, 30}, std::numbers::pi / 2, 2000);
  expect_never_crosses(s, {50, 30}, 1.2, 2000);  // oblique: slides along, still never crosses
}

TEST(Forager, FastAgentDoesNotTunnelThroughBarrier) {
  for (const double k_v : {100.0, 1e4, 1e8}) {
    Scenario s = walled_scenario(1.0, false);
    s.body.k_v = k_v;  // up to 1e7 u per step
    expect_never_crosses(s, {50, 30}, std::numbers::pi / 2, 200);
  }
}

TEST(Forager, ReactiveChemotaxisStaysBehindBarrierFromRandomStarts) {
  const Scenario s = walled_scenario();
  const ForagerModel model(s);
  const double r = s.body.radius;
  for (const Condition c : {testing::condition("reactive"), testing::condition("random"),
                            testing::condition("stasis+cyclic")}) {
    for (std::uint64_t seed = 1; seed <= 8; ++seed) {
      ForagerState st = model.make_state(seed);
      for (int k = 0; k < 3000; ++k) {
        model.step(c, st);
        ASSERT_LE(st.position.y, 50.0 - r + 1e-9)
            << c.name() << " seed " << seed << " step " << k;
        ASSERT_GE(st.position.x, r - 1e-9);
        ASSERT_LE(st.position.x, s.arena.width - r + 1e-9);
        ASSERT_GE(st.position.y, r - 1e-9);
      }
      EXPECT_EQ(st.patches_left, 1);
      EXPECT_LT(st.fault_step, 0);
    }
  }
}

// ---- Conditions ----------------------------------------------------------------------------

// Max |turn| over steps of a condition, with symmetric motors and no chemotaxis: any turn
// comes from the random injection or the motor noise.
double max_abs_turn(Condition c, int steps, double* max_gate = nullptr) {
  const ForagerModel model(open_scenario(0.5, false));
  ForagerState st = model.make_state({50, 20}, 0.3, 11);
  double turn = 0.0, gate = 0.0;
  for (int k = 0; k < steps; ++k) {
    model.step(c, st);
    turn = std::max(turn, std::abs(st.turn));
    gate = std::max(gate, st.gate);
  }
  if (max_gate != nullptr) *max_gate = gate;
  return turn;
}

TEST(Forager, ConditionsWireTheRandomCurrents) {
  double gate = -1.0;
  EXPECT_EQ(max_abs_turn(testing::condition("reactive"), 100, &gate), 0.0);
  EXPECT_EQ(gate, 0.0);
  // Stasis alone: gate shut while stasis is low, so the injection does not reach the motors.
  EXPECT_EQ(max_abs_turn(testing::condition("stasis"), 20, &gate), 0.0);
  EXPECT_EQ(gate, 0.0);
  // Motor noise reaches the motors even with the gate shut.
  EXPECT_GT(max_abs_turn(testing::condition("stasis+noise"), 20, &gate), 0.0);
  EXPECT_EQ(gate, 0.0);
  // Random: the synapses are fixed open.
  EXPECT_GT(max_abs_turn(testing::condition("random"), 20, &gate), 0.0);
  EXPECT_EQ(gate, open_scenario().conditions.random_weight);
}

// ---- Starts and determinism ----------------------------------------------------------------

TEST(Forager, RandomStartsAreFreeAndInTheStartRegion) {
  const Scenario s = walled_scenario();
  const ForagerModel model(s);
  const Rect& r = s.arena.start_region;
  for (std::uint64_t seed = 0; seed < 300; ++seed) {
    const ForagerState st = model.make_state(seed);
    EXPECT_GE(st.position.x, r.x0);
    EXPECT_LE(st.position.x, r.x1);
    EXPECT_GE(st.position.y, r.y0);
    EXPECT_LE(st.position.y, r.y1);
    EXPECT_TRUE(model.is_free(st.position, s.body.radius)) << "seed " << seed;
    EXPECT_GT(st.heading, -std::numbers::pi - 1e-12);
    EXPECT_LE(st.heading, std::numbers::pi);
  }
}

void expect_same_state(const ForagerState& a, const ForagerState& b) {
  EXPECT_EQ(a.step, b.step);
  EXPECT_EQ(a.position, b.position);
  EXPECT_EQ(a.heading, b.heading);
  EXPECT_EQ(a.patches, b.patches);
  EXPECT_EQ(a.patches_left, b.patches_left);
  EXPECT_EQ(a.network, b.network);
  EXPECT_EQ(a.stasis.level(), b.stasis.level());
  EXPECT_EQ(a.cycle.level(), b.cycle.level());
  EXPECT_EQ(a.gate, b.gate);
  EXPECT_EQ(a.taste, b.taste);
  EXPECT_TRUE(a.rng == b.rng);
}

TEST(Forager, SameSeedGivesIdenticalState) {
  const ForagerModel model(open_scenario());
  for (const Condition c : all_conditions()) {
    ForagerState a = model.make_state(42);
    ForagerState b = model.make_state(42);
    for (int k = 0; k < 1500; ++k) {
      model.step(c, a);
      model.step(c, b);
    }
    expect_same_state(a, b);
    // A different seed gives a different start (and so a different trajectory).
    const ForagerState other = model.make_state(43);
    EXPECT_NE(other.position, model.make_state(42).position);
  }
}

TEST(Forager, CopiesAreIndependentSnapshots) {
  const ForagerModel model(open_scenario());
  ForagerState a = model.make_state(7);
  for (int k = 0; k < 300; ++k) model.step(testing::condition("stasis+noise"), a);
  const ForagerState snapshot = a;
  ForagerState replay = a;
  for (int k = 0; k < 300; ++k) model.step(testing::condition("stasis+noise"), a);
  // The snapshot did not move with the original.
  EXPECT_EQ(snapshot.step, 300);
  EXPECT_EQ(a.step, 600);
  EXPECT_FALSE(snapshot.rng == a.rng);  // the noise stream moved on in the original only
  // Replaying from the snapshot reproduces the original exactly.
  for (int k = 0; k < 300; ++k) model.step(testing::condition("stasis+noise"), replay);
  expect_same_state(a, replay);
}

// ---- Validation ----------------------------------------------------------------------------

std::string model_error(const Scenario& s) {
  return invalid_message([&] { ForagerModel m(s); });
}

bool starts_with(const std::string& m, const std::string& key) { return m.rfind(key, 0) == 0; }

std::string s_neuron_3_name() { return walled_scenario().network.neurons[3].name; }

TEST(Forager, ValidationNamesTheKey) {
  const Scenario ok = walled_scenario();
  EXPECT_EQ(model_error(ok), "");
  auto broken = [&](auto edit) {
    Scenario s = ok;
    edit(s);
    return model_error(s);
  };
  EXPECT_TRUE(starts_with(broken([](Scenario& s) { s.dt = 0.0; }), "dt:"));
  EXPECT_TRUE(starts_with(broken([](Scenario& s) { s.arena.width = -5; }), "arena.width:"));
  EXPECT_TRUE(starts_with(broken([](Scenario& s) { s.body.radius = -1; }), "body.radius:"));
  EXPECT_TRUE(starts_with(broken([](Scenario& s) { s.body.radius = 60; }), "body.radius:"));
  EXPECT_TRUE(
      starts_with(broken([](Scenario& s) { s.body.sensor_angle = 2.0; }), "body.sensor_angle:"));
  EXPECT_TRUE(starts_with(broken([](Scenario& s) { s.body.k_v = -1; }), "body.k_v:"));
  EXPECT_TRUE(
      starts_with(broken([](Scenario& s) { s.body.chem_reference = 0; }), "body.chem_reference:"));
  EXPECT_TRUE(starts_with(broken([](Scenario& s) { s.food.eat_rate = 0; }), "food.eat_rate:"));
  EXPECT_TRUE(starts_with(broken([](Scenario& s) { s.arena.patches.clear(); }), "arena.patches"));
  EXPECT_TRUE(starts_with(broken([](Scenario& s) { s.arena.patches[0].size = -1; }),
                          "arena.patches[0].size:"));
  EXPECT_TRUE(starts_with(broken([](Scenario& s) { s.arena.patches[0].center.x = 99; }),
                          "arena.patches[0].x:"));
  EXPECT_TRUE(starts_with(broken([](Scenario& s) { s.arena.patches[0].center.y = 51; }),
                          "arena.patches[0]"));  // overlaps the barrier
  EXPECT_TRUE(starts_with(broken([](Scenario& s) { s.arena.barriers[0].a.x = NAN; }),
                          "arena.barriers[0]"));
  EXPECT_TRUE(starts_with(broken([](Scenario& s) { s.arena.start_region = {50, 10, 40, 20}; }),
                          "arena.start_region"));
  // A start region on the barrier has no free point: an error, not a hang.
  EXPECT_TRUE(starts_with(broken([](Scenario& s) { s.arena.start_region = {50, 50, 50, 50}; }),
                          "arena.start_region"));
  EXPECT_TRUE(starts_with(broken([](Scenario& s) { s.detectors.stasis.k1 = -1; }),
                          "detectors."));
  EXPECT_TRUE(starts_with(broken([](Scenario& s) { s.conditions.noise_amplitude = -1; }),
                          "conditions.noise_amplitude:"));
  EXPECT_TRUE(starts_with(broken([](Scenario& s) { s.classify.window_steps = 0; }),
                          "classify.window_steps:"));
  EXPECT_TRUE(starts_with(broken([](Scenario& s) { s.classify.loop_returns = 0; }),
                          "classify.loop_returns:"));
  EXPECT_TRUE(starts_with(broken([](Scenario& s) { s.classify.return_radius = 0; }),
                          "classify.return_radius:"));
  EXPECT_TRUE(starts_with(broken([](Scenario& s) { s.classify.return_heading = NAN; }),
                          "classify.return_heading:"));
  // Neurons: a missing required one is named; a time constant below dt is named.
  std::string m = broken([](Scenario& s) {
    std::erase_if(s.network.neurons, [](const NeuronDef& n) { return n.name == "RMI"; });
    std::erase_if(s.network.synapses, [](const SynapseDef& y) { return y.from == "RMI"; });
  });
  EXPECT_NE(m.find("RMI"), std::string::npos) << m;
  // (Named as the neuron's time constant or as dt against that neuron: either points at it.)
  m = broken([](Scenario& s) { s.network.neurons[3].time_constant = 0.05; });
  EXPECT_NE(m.find(s_neuron_3_name()), std::string::npos) << m;
  EXPECT_TRUE(m.find("time_constant") != std::string::npos || starts_with(m, "dt:")) << m;
}

// The detector constants' errors name the scenario key, section included.
TEST(Forager, DetectorValidationNamesTheScenarioKey) {
  Scenario s = walled_scenario();
  s.detectors.stasis.k1 = -1;
  EXPECT_TRUE(starts_with(model_error(s), "detectors.stasis.k1:")) << model_error(s);
  s = walled_scenario();
  s.detectors.cycle.window = 0;
  EXPECT_TRUE(starts_with(model_error(s), "detectors.cycle.window:")) << model_error(s);
  s = walled_scenario();
  s.detectors.gate.tau_sigma = 1;
  EXPECT_TRUE(starts_with(model_error(s), "detectors.gate.tau_sigma:")) << model_error(s);
}

}  // namespace
}  // namespace unstuck
