// ForagerBatch: each lane must give the bits ForagerModel::step gives the same trial.
#include "forager_batch.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>
#include <vector>

#include "condition_names.hpp"
#include "unstuck/arena_families.hpp"
#include "unstuck/detectors.hpp"
#include "unstuck/error.hpp"
#include "unstuck/experiment.hpp"
#include "unstuck/trial.hpp"

namespace unstuck {
namespace {

std::uint64_t bits(double x) {
  return std::bit_cast<std::uint64_t>(x);
}

// Every field of the state, compared bit for bit (the one list of them: for_each_field).
void expect_same_state(const ForagerState& a, const ForagerState& b, const char* where) {
  SCOPED_TRACE(where);
  ForagerState x = a, y = b;
  ForagerState::for_each_field(
      [](const char* name, const auto& u, const auto& v) {
        using T = std::remove_cvref_t<decltype(u)>;
        if constexpr (std::is_same_v<T, double>)
          EXPECT_EQ(bits(u), bits(v)) << name;
        else
          EXPECT_EQ(u, v) << name;
      },
      x, y);
  EXPECT_EQ(a.step, b.step);
  EXPECT_EQ(bits(a.position.x), bits(b.position.x));
  EXPECT_EQ(bits(a.position.y), bits(b.position.y));
  EXPECT_EQ(bits(a.heading), bits(b.heading));
  EXPECT_EQ(a.patches_left, b.patches_left);
  ASSERT_EQ(a.patches.size(), b.patches.size());
  for (std::size_t i = 0; i < a.patches.size(); ++i) {
    EXPECT_EQ(bits(a.patches[i].size), bits(b.patches[i].size));
    EXPECT_EQ(bits(a.patches[i].radius), bits(b.patches[i].radius));
    EXPECT_EQ(a.patches[i].eaten, b.patches[i].eaten);
  }
  for (std::size_t i = 0; i < a.network.v.size(); ++i) {
    EXPECT_EQ(bits(a.network.v[i]), bits(b.network.v[i])) << "v " << i;
    EXPECT_EQ(bits(a.network.rate[i]), bits(b.network.rate[i])) << "rate " << i;
    EXPECT_EQ(bits(a.network.net[i]), bits(b.network.net[i])) << "net " << i;
  }
  EXPECT_EQ(bits(a.stasis.level()), bits(b.stasis.level()));
  EXPECT_EQ(bits(a.stasis.last_rate()), bits(b.stasis.last_rate()));
  EXPECT_EQ(bits(a.cycle.level()), bits(b.cycle.level()));
  EXPECT_EQ(a.cycle.last_hits(), b.cycle.last_hits());
  EXPECT_EQ(a.cycle.samples(), b.cycle.samples());
  for (std::size_t i = 0; i < a.cycle.sensors(); ++i)
    EXPECT_EQ(bits(a.cycle.threshold(i)), bits(b.cycle.threshold(i)));
  EXPECT_EQ(bits(a.gate), bits(b.gate));
  EXPECT_EQ(bits(a.taste), bits(b.taste));
  EXPECT_EQ(bits(a.chem_left), bits(b.chem_left));
  EXPECT_EQ(bits(a.chem_right), bits(b.chem_right));
  EXPECT_EQ(bits(a.turn), bits(b.turn));
  EXPECT_TRUE(a.rng == b.rng);
  EXPECT_EQ(a.fault_step, b.fault_step);
}

// A batch of W lanes running the native code (AVX2, AVX-512) or the portable one.
template <int W, BatchCode C>
struct BatchKind {
  static constexpr int kLanes = W;
  static constexpr BatchCode kCode = C;
};

// Every test below runs for each batch width: the portable code everywhere, the native code on
// CPUs that have its instruction set.
template <class Kind>
class ForagerBatchTest : public ::testing::Test {
 protected:
  static constexpr int kLanes = Kind::kLanes;
  static constexpr BatchCode kCode = Kind::kCode;
  struct Batch : ForagerBatch<kLanes> {
    explicit Batch(const ForagerModel& m) : ForagerBatch<kLanes>(m, kCode) {}
  };

  void SetUp() override {
    if (kCode == BatchCode::native && !ForagerBatch<kLanes>::supports(model_))
      GTEST_SKIP() << "this build or CPU has no native " << kLanes << "-lane SIMD batch";
  }

  // Steps `states` (one per lane, conditions[i]) in a batch and, beside it, copies of them with
  // ForagerModel::step, for `steps` steps or until each trial ends; compares every lane with its
  // scalar twin every `every` steps and at the end.
  void expect_lanes_match_scalar(const ForagerModel& model, std::vector<ForagerState> states,
                                 const std::vector<Condition>& conditions, long long steps,
                                 long long every) {
    Batch batch(model);
    std::vector<ForagerState> twins = states;
    std::vector<ForagerState> out = states;
    const int lanes = static_cast<int>(states.size());
    for (int i = 0; i < lanes; ++i) batch.load(i, conditions[i], states[i]);
    for (long long k = 1; k <= steps; ++k) {
      batch.step();
      for (int i = 0; i < lanes; ++i) {
        if (!batch.busy(i)) continue;
        model.step(conditions[i], twins[i]);
        const bool ended = twins[i].patches_left == 0 || twins[i].fault_step >= 0;
        if (ended || k % every == 0 || k == steps) {
          batch.store(i, out[i]);
          expect_same_state(out[i], twins[i], conditions[i].name().data());
          if (::testing::Test::HasFailure()) return;
        }
        if (ended) batch.release(i);
      }
    }
  }

  ForagerModel model_{paper_scenario()};
};
using Widths = ::testing::Types<BatchKind<4, BatchCode::native>, BatchKind<8, BatchCode::native>,
                                BatchKind<4, BatchCode::portable>, BatchKind<8, BatchCode::portable>>;
TYPED_TEST_SUITE(ForagerBatchTest, Widths);

TYPED_TEST(ForagerBatchTest, EveryLaneGivesTheScalarStepsBitsInEveryCondition) {
  // Twelve (or 24) trials, the five conditions mixed across lanes, 30,000 steps: feeding,
  // walls, barriers, injection, noise, open and shut gates.
  constexpr int kLanes = TestFixture::kLanes;
  for (int group = 0; group < 3; ++group) {
    std::vector<ForagerState> states;
    std::vector<Condition> conditions;
    for (int lane = 0; lane < kLanes; ++lane) {
      const Condition c = all_conditions()[static_cast<std::size_t>(group * kLanes + lane) %
                                           all_conditions().size()];
      conditions.push_back(c);
      states.push_back(this->model_.make_state(trial_seed(7, c, group * kLanes + lane)));
    }
    this->expect_lanes_match_scalar(this->model_, states, conditions, 30000, 997);
    if (this->HasFailure()) return;
  }
}

// The paper scenario with a recurrence detector that checks every third sample and counts
// coarser returns, so that its level moves within a test's few thousand steps.
Scenario quick_recurrence_scenario() {
  Scenario s = paper_scenario();
  s.detectors.recurrence = {.slots = 16,
                            .stride = 3,
                            .lag = 2.0,
                            .tolerance = 0.02,
                            .excursion = 0.05,
                            .growth = 0.05,
                            .decay = 0.02};
  return s;
}

TYPED_TEST(ForagerBatchTest, StasisRecurrenceLanesGiveTheScalarBitsWhereverTheirChecksFall) {
  // Every lane stasis+recurrence, or every other one beside stasis+cyclic lanes (whose ring
  // stays untouched); some lanes start at step 0 (their checks on the same steps), others
  // stepped on alone first (checks on other steps). The paper's recurrence constants, and
  // quicker ones whose level moves within the run.
  const Condition recurrence = testing::condition("stasis+recurrence");
  const Condition cyclic = testing::condition("stasis+cyclic");
  for (const Scenario& sc : {paper_scenario(), quick_recurrence_scenario()}) {
    const ForagerModel model(sc);
    for (const bool mixed : {false, true}) {
      std::vector<ForagerState> states;
      std::vector<Condition> conditions;
      for (int lane = 0; lane < TestFixture::kLanes; ++lane) {
        conditions.push_back(mixed && lane % 2 == 1 ? cyclic : recurrence);
        ForagerState st = model.make_state(trial_seed(19, conditions.back(), lane));
        for (int k = 0; k < (lane % 3) * 7; ++k) model.step(conditions.back(), st);
        states.push_back(std::move(st));
      }
      this->expect_lanes_match_scalar(model, states, conditions, 20000, 1021);
      if (this->HasFailure()) return;
    }
  }
}

// The recurrence stage of the step is the library's RecurrenceDetector on the watched sensors
// (LSI, RSI, TS after the step), and the gate is gate_weight() of σ and r; a condition whose gate
// it does not feed never runs it.
TEST(ForagerRecurrence, AGatedAgentsLevelIsTheRecurrenceDetectorsOnItsSensors) {
  const Condition c = testing::condition("stasis+recurrence");
  double r_max = 0.0;
  long long returns = 0;
  for (const Scenario& sc : {paper_scenario(), quick_recurrence_scenario()}) {
    const ForagerModel model(sc);
    const ForagerModel::Wiring& w = model.wiring();
    const DetectorParams& p = model.scenario().detectors;
    for (int trial = 0; trial < 3; ++trial) {
      ForagerState s = model.make_state(trial_seed(11, c, trial));
      RecurrenceDetector recurrence(p.recurrence, 3, p.dt);
      StasisDetector stasis(p.stasis, 3, p.dt);
      for (int k = 0; k < 15000 && s.patches_left > 0; ++k) {
        model.step(c, s);
        const std::array<double, 3> x = {s.network.rate[w.lsi], s.network.rate[w.rsi],
                                         s.network.rate[w.ts]};
        const double r = recurrence.observe(x);
        const double sigma = stasis.observe(x, s.taste);
        ASSERT_EQ(bits(s.recurrence.level()), bits(r)) << "trial " << trial << " step " << k;
        ASSERT_EQ(s.recurrence.checks, recurrence.checks()) << "step " << k;
        ASSERT_EQ(s.recurrence.last_return != 0, recurrence.last_return()) << "step " << k;
        ASSERT_EQ(bits(s.stasis.level()), bits(sigma)) << "step " << k;
        ASSERT_EQ(bits(s.gate), bits(gate_weight(p.gate, sigma, r))) << "step " << k;
        r_max = std::max(r_max, r);
        returns += recurrence.last_return() && s.recurrence.phase == 0;
      }
    }
  }
  EXPECT_GT(r_max, 0.0);  // the streams exercise the level, not only its zero
  EXPECT_GT(returns, 0);
  // A stasis+cyclic agent's recurrence state stays as make_state left it.
  const ForagerModel model(quick_recurrence_scenario());
  ForagerState s = model.make_state(5);
  for (int k = 0; k < 3000; ++k) model.step(testing::condition("stasis+cyclic"), s);
  EXPECT_EQ(s.recurrence.checks, 0);
  EXPECT_EQ(s.recurrence.phase, 0);
  EXPECT_EQ(s.recurrence.r, 0.0);
}

// run_experiment's batches start stasis+recurrence trials on batch steps that are multiples of
// the detector's stride (so that lanes check together); the results are those of one trial at a
// time all the same. 5,990 steps is no multiple of the stride 20, so lanes refill off it.
TEST(ForagerRecurrence, ExperimentsGiveTheSameRunsAtEveryLaneWidth) {
  const ForagerModel model(paper_scenario());
  ExperimentConfig config;
  config.trials = 10;
  config.seed = 23;
  config.threads = 2;
  config.max_steps = 5990;
  config.conditions = {testing::condition("stasis+recurrence"), testing::condition("random"),
                       testing::condition("stasis+cyclic")};
  config.lanes = 1;
  const ExperimentResult one = run_experiment(model, config);
  for (const int lanes : {4, 8}) {
    config.lanes = lanes;
    const ExperimentResult wide = run_experiment(model, config);
    ASSERT_TRUE(wide.complete);
    for (std::size_t c = 0; c < config.conditions.size(); ++c)
      EXPECT_EQ(wide.conditions[c].runs, one.conditions[c].runs)
          << lanes << " lanes, " << config.conditions[c].name();
  }
  int found = 0;
  for (const TrialResult& r : one.conditions[0].runs) found += r.found_all;
  EXPECT_GT(found, 0);  // some trials end early, so lanes refill at other steps
}

TYPED_TEST(ForagerBatchTest, LanesMatchWithAGateExponentAndNetworkOfAnotherShape) {
  // λ = 1.5 takes the gate's pow() path; an extra neuron and synapse give the network an odd
  // shape; a stronger injection reaches the walls more often.
  Scenario s = paper_scenario();
  s.detectors.gate.lambda = 1.5;
  s.detectors.gate.tau_sigma = 0.3;
  s.conditions.injection_amplitude = 2.0;
  s.network.neurons.push_back({"EXTRA", 0.5, 0.1, 0.2});
  s.network.synapses.push_back({"LCS", "EXTRA", 0.7, false});
  s.network.synapses.push_back({"EXTRA", "RM", -0.3, true});
  const ForagerModel model(s);
  const Condition kinds[] = {testing::condition("stasis+cyclic"), testing::condition("stasis"),
                             testing::condition("random"), testing::condition("stasis+noise")};
  std::vector<ForagerState> states;
  std::vector<Condition> conditions;
  for (int lane = 0; lane < TestFixture::kLanes; ++lane) {
    conditions.push_back(kinds[lane % 4]);
    states.push_back(model.make_state(trial_seed(3, conditions.back(), lane)));
  }
  this->expect_lanes_match_scalar(model, states, conditions, 20000, 1009);
}

TYPED_TEST(ForagerBatchTest, LanesMatchInArenasWithFewerAndMoreSegments) {
  // The collision takes each lane's segments in rounds when the walls and barriers fit in one
  // lane vector, and the segments some lane lists otherwise: four walls alone (rounds at both
  // widths), eight segments with a degenerate one (rounds with 8 lanes, lists with 4), and
  // thirteen with diagonals (lists at both widths).
  Scenario bare = paper_scenario();
  bare.arena.barriers.clear();
  Scenario eight = paper_scenario();
  eight.arena.barriers.push_back({{36, 22}, {36, 22}});  // a point, beside patch (30, 22)
  Scenario many = eight;
  many.arena.barriers.push_back({{50, 70}, {70, 90}});
  many.arena.barriers.push_back({{5, 50}, {25, 50}});
  many.arena.barriers.push_back({{60, 10}, {60, 20}});
  many.arena.barriers.push_back({{45, 40}, {55, 45}});
  many.arena.barriers.push_back({{85, 70}, {95, 80}});
  for (const Scenario* s : {&bare, &eight, &many}) {
    const ForagerModel model(*s);
    std::vector<ForagerState> states;
    std::vector<Condition> conditions;
    for (int lane = 0; lane < TestFixture::kLanes; ++lane) {
      conditions.push_back(
          all_conditions()[static_cast<std::size_t>(lane + 1) % all_conditions().size()]);
      states.push_back(model.make_state(trial_seed(13, conditions.back(), lane)));
    }
    this->expect_lanes_match_scalar(model, states, conditions, 20000, 1013);
    if (this->HasFailure()) return;
  }
}

TYPED_TEST(ForagerBatchTest, LanesMatchOnGeneratedArenasOfEveryFamily) {
  // Generated arenas (include/unstuck/arena_families.hpp): canyons, a maze and rooms (9 to 64
  // segments: listed), and clutter past 64 segments (every segment visited), each lane in its
  // own condition, starting where the family puts its starts.
  std::vector<Scenario> arenas = {generate_arena(ArenaFamily::box_canyon, 2),
                                  generate_arena(ArenaFamily::maze, 4),
                                  generate_arena(ArenaFamily::rooms, 6)};
  for (std::uint64_t seed = 0; arenas.size() < 4; ++seed) {
    ASSERT_LT(seed, 50u) << "no clutter arena with more than 64 segments";
    Scenario s = generate_arena(ArenaFamily::clutter, seed);
    if (s.arena.barriers.size() + 4 > 64) arenas.push_back(std::move(s));
  }
  for (const Scenario& s : arenas) {
    const ForagerModel model(s);
    SCOPED_TRACE(std::to_string(model.solids().size()) + " segments");
    ASSERT_GT(model.solids().size(), 8u);
    std::vector<ForagerState> states;
    std::vector<Condition> conditions;
    for (int lane = 0; lane < TestFixture::kLanes; ++lane) {
      conditions.push_back(all_conditions()[static_cast<std::size_t>(lane + 2) % all_conditions().size()]);
      states.push_back(model.make_state(trial_seed(17, conditions.back(), lane)));
    }
    this->expect_lanes_match_scalar(model, states, conditions, 20000, 1019);
    if (this->HasFailure()) return;
  }
}

TYPED_TEST(ForagerBatchTest, LanesMatchOnTheTaskFamiliesAndFoodThatGrowsBackFast) {
  // The task families (sparse: 200 u, few small patches; regrowth: food.regrow_rate; decoys),
  // and the paper arena with food that grows back ten times as fast as the regrowth family's and
  // decoys beside it, so that patches are eaten, regrow and come back in some lanes and not in
  // others; every lane in its own condition, the strategies' rows among them.
  Scenario fast = paper_scenario();
  fast.food.regrow_rate = 0.2;
  fast.arena.patches.push_back({{60.0, 45.0}, 2.0, true});
  fast.arena.patches.push_back({{10.0, 70.0}, 0.5, true});
  const std::vector<Scenario> arenas = {generate_arena(ArenaFamily::sparse, 3),
                                        generate_arena(ArenaFamily::regrowth, 5),
                                        generate_arena(ArenaFamily::decoys, 7), fast};
  for (const Scenario& s : arenas) {
    const ForagerModel model(s);
    std::vector<ForagerState> states;
    std::vector<Condition> conditions;
    for (int lane = 0; lane < TestFixture::kLanes; ++lane) {
      conditions.push_back(all_conditions()[static_cast<std::size_t>(lane * 3 + 1) % all_conditions().size()]);
      states.push_back(model.make_state(trial_seed(23, conditions.back(), lane)));
    }
    this->expect_lanes_match_scalar(model, states, conditions, 20000, 997);
    if (this->HasFailure()) return;
  }
}

TYPED_TEST(ForagerBatchTest, EscapeStrategiesGiveTheScalarStepsBitsOnPaperAndGeneratedArenas) {
  // The strategies' rows (docs/strategies.md) beside stasis+cyclic in every lane position, on
  // the paper arena with the defaults and with constants that make every strategy act often
  // (short allowances, a strong steering current), and on an arena of each generated family.
  std::vector<Condition> kinds;
  for (const char* name : {"progress+recovery", "progress+random-turn", "reward-timeout", "levy",
                           "avoid-past", "stasis+cyclic"})
    kinds.push_back(testing::condition(name));
  Scenario eager = paper_scenario();
  eager.strategies.progress_recovery.time = 2.0;
  eager.strategies.progress_recovery.radius = 8.0;
  eager.strategies.progress_random_turn.time = 1.5;
  eager.strategies.progress_random_turn.radius = 8.0;
  eager.strategies.progress_random_turn.drive_time = 1.0;
  eager.strategies.reward_timeout.time = 3.0;
  eager.strategies.reward_timeout.duration = 2.0;
  eager.strategies.levy.time = 1.0;
  eager.strategies.levy.mu = 1.5;
  eager.strategies.avoid_past.gain = 1.0;
  eager.strategies.avoid_past.max_current = 0.6;
  eager.strategies.avoid_past.cell = 3.0;
  const std::vector<Scenario> arenas = {paper_scenario(),
                                        eager,
                                        generate_arena(ArenaFamily::box_canyon, 3),
                                        generate_arena(ArenaFamily::maze, 5),
                                        generate_arena(ArenaFamily::clutter, 7),
                                        generate_arena(ArenaFamily::rooms, 8)};
  for (std::size_t a = 0; a < arenas.size(); ++a) {
    const ForagerModel model(arenas[a]);
    SCOPED_TRACE("arena " + std::to_string(a));
    // Three groups: at 4 lanes, each of the six kinds is in some group.
    for (int group = 0; group < 3; ++group) {
      std::vector<ForagerState> states;
      std::vector<Condition> conditions;
      for (int lane = 0; lane < TestFixture::kLanes; ++lane) {
        conditions.push_back(kinds[static_cast<std::size_t>(lane + group) % kinds.size()]);
        states.push_back(model.make_state(trial_seed(19 + a, conditions.back(), lane)));
      }
      this->expect_lanes_match_scalar(model, states, conditions, 12000, 499);
      if (this->HasFailure()) return;
    }
  }
}

TYPED_TEST(ForagerBatchTest, OddStatesTakeTheScalarFunctionsRarePathsAlike) {
  // A heading of 1e-30 (sin x = x), one beyond the reduction's range (the C library's sin and
  // cos), a NaN (the numerical guard), and an ordinary one, side by side.
  std::vector<ForagerState> states;
  std::vector<Condition> conditions(TestFixture::kLanes, testing::condition("stasis+cyclic"));
  const double headings[] = {1e-30, 1e7, std::numeric_limits<double>::quiet_NaN(), 0.5};
  for (int lane = 0; lane < TestFixture::kLanes; ++lane) {
    ForagerState st = this->model_.make_state(trial_seed(5, conditions[lane], lane));
    st.heading = headings[lane % 4];
    states.push_back(st);
  }
  this->expect_lanes_match_scalar(this->model_, states, conditions, 300, 1);
}

TYPED_TEST(ForagerBatchTest, StoreGivesBackWhatLoadTook) {
  const ForagerModel& model = this->model_;
  ForagerState st = model.make_state(trial_seed(2, testing::condition("stasis+noise"), 4));
  for (int k = 0; k < 2500; ++k) model.step(testing::condition("stasis+noise"), st);
  typename TestFixture::Batch batch(model);
  const int lane = TestFixture::kLanes - 1;
  batch.load(lane, testing::condition("stasis+noise"), st);
  ForagerState back = model.make_state(trial_seed(9, testing::condition("reactive"), 0));
  batch.store(lane, back);
  expect_same_state(back, st, "round trip");
  EXPECT_EQ(batch.steps(lane), st.step);
  EXPECT_EQ(batch.patches_left(lane), st.patches_left);
  EXPECT_EQ(batch.position(lane), st.position);
}

TYPED_TEST(ForagerBatchTest, OnlyBusyLanesAdvance) {
  typename TestFixture::Batch batch(this->model_);
  for (int lane = 0; lane < TestFixture::kLanes; ++lane) EXPECT_FALSE(batch.busy(lane));
  const ForagerState st = this->model_.make_state(trial_seed(1, testing::condition("random"), 0));
  const int last = TestFixture::kLanes - 1;
  batch.load(0, testing::condition("random"), st);
  batch.load(2, testing::condition("random"), st);
  batch.load(last, testing::condition("random"), st);
  batch.release(2);
  for (int k = 0; k < 10; ++k) batch.step();
  EXPECT_TRUE(batch.busy(0));
  EXPECT_FALSE(batch.busy(2));
  EXPECT_EQ(batch.steps(0), 10);
  EXPECT_EQ(batch.steps(2), 0);
  EXPECT_EQ(batch.steps(last), 10);
  EXPECT_EQ(batch.position(last), batch.position(0));
}

TYPED_TEST(ForagerBatchTest, AnActionMovesOnlyTheLanesItsMasksSelect) {
  // A policy's action (lanes/action.hpp) on some lanes: motor rates on lane 0, currents into
  // LMI and RMI on lane 1 (a gated condition, so that they reach the motors); every other lane
  // steps with the bits of the step without an action, and the two driven lanes leave their
  // twins' paths.
  constexpr int kLanes = TestFixture::kLanes;
  const ForagerModel& model = this->model_;
  typename TestFixture::Batch batch(model);
  std::vector<ForagerState> twins;
  std::vector<Condition> conditions;
  for (int lane = 0; lane < kLanes; ++lane) {
    const Condition c = lane == 1 ? testing::condition("random")
                                  : all_conditions()[static_cast<std::size_t>(lane) %
                                                     all_conditions().size()];
    conditions.push_back(c);
    twins.push_back(model.make_state(trial_seed(5, c, lane)));
    batch.load(lane, c, twins.back());
  }
  ActionLanes<kLanes> action;
  action.motors[0] = -1;
  action.motor_left[0] = 0.9;
  action.motor_right[0] = 0.4;
  action.currents[1] = -1;
  action.current_left[1] = 1.0;
  action.current_right[1] = -1.0;
  ForagerState out = twins[0];
  for (int k = 0; k < 3000; ++k) {
    batch.step(&action);
    for (int lane = 0; lane < kLanes; ++lane) model.step(conditions[lane], twins[lane]);
  }
  for (int lane = 0; lane < kLanes; ++lane) {
    batch.store(lane, out);
    if (lane < 2) {
      EXPECT_NE(out.position, twins[lane].position) << "lane " << lane;
    } else {
      expect_same_state(out, twins[lane], conditions[lane].name().data());
    }
  }
}

TYPED_TEST(ForagerBatchTest, StoodStillMeansPinnedWithASettledNetwork) {
  // A reactive agent pressed against a barrier for 20,000 steps has settled; a fresh one moves.
  const ForagerModel& model = this->model_;
  ForagerState pinned = model.make_state(trial_seed(1, testing::condition("reactive"), 0));
  for (int k = 0; k < 20000; ++k) model.step(testing::condition("reactive"), pinned);
  const ForagerState fresh = model.make_state(trial_seed(1, testing::condition("reactive"), 1));
  typename TestFixture::Batch batch(model);
  batch.load(0, testing::condition("reactive"), pinned);
  batch.load(1, testing::condition("reactive"), fresh);
  batch.step();
  EXPECT_TRUE(batch.stood_still(0));
  EXPECT_FALSE(batch.stood_still(1));
}

TEST(ForagerBatchSupport, BatchWidthIsTheWidestSupportedUpToTheRequest) {
  const ForagerModel model(paper_scenario());
  const bool has4 = ForagerBatch<4>::supports(model), has8 = ForagerBatch<8>::supports(model);
  const int widest = has8 ? 8 : has4 ? 4 : 1;
  EXPECT_EQ(batch_width(0, model), widest);
  EXPECT_EQ(batch_width(8, model), widest);
  EXPECT_EQ(batch_width(4, model), has4 ? 4 : 1);
  EXPECT_EQ(batch_width(1, model), 1);
}

TEST(ForagerBatchExperiment, LanesGiveTheSameResultsAsOneTrialAtATime) {
  const ForagerModel model(paper_scenario());
  ExperimentConfig config;
  config.trials = 12;
  config.seed = 11;
  config.max_steps = 40000;
  std::vector<std::vector<TrialResult>> runs;
  for (int lanes : {1, 4, 8}) {
    for (int threads : {1, 2}) {
      config.lanes = lanes;
      config.threads = threads;
      const ExperimentResult r = run_experiment(model, config);
      std::vector<TrialResult> all;
      for (const ConditionResult& c : r.conditions)
        all.insert(all.end(), c.runs.begin(), c.runs.end());
      runs.push_back(all);
    }
  }
  for (std::size_t i = 1; i < runs.size(); ++i) EXPECT_EQ(runs[i], runs[0]) << "run " << i;
  // Some trials found all food and some failed, so both endings went through the lanes.
  int found = 0;
  for (const TrialResult& t : runs[0]) found += t.found_all ? 1 : 0;
  EXPECT_GT(found, 0);
  EXPECT_LT(found, static_cast<int>(runs[0].size()));
}

TEST(ForagerBatchExperiment, TheEscapeStrategiesGiveTheSameResultsAtEveryWidth) {
  // The strategies' rows, run by name (reproduce runs the paper's rows unless told), through
  // the experiment's lanes and refills, at every width and on one and two threads.
  const ForagerModel model(generate_arena(ArenaFamily::box_canyon, 1));
  ExperimentConfig config;
  config.trials = 6;
  config.seed = 12;
  config.max_steps = 20000;
  config.conditions.clear();
  for (const char* name :
       {"progress+recovery", "progress+random-turn", "reward-timeout", "levy", "avoid-past"})
    config.conditions.push_back(testing::condition(name));
  std::vector<std::vector<TrialResult>> runs;
  for (int lanes : {1, 4, 8}) {
    for (int threads : {1, 2}) {
      config.lanes = lanes;
      config.threads = threads;
      const ExperimentResult r = run_experiment(model, config);
      std::vector<TrialResult> all;
      for (const ConditionResult& c : r.conditions)
        all.insert(all.end(), c.runs.begin(), c.runs.end());
      runs.push_back(all);
    }
  }
  for (std::size_t i = 1; i < runs.size(); ++i) EXPECT_EQ(runs[i], runs[0]) << "run " << i;
}

TEST(ForagerBatchExperiment, TheDefaultConditionsAreThePapers) {
  const ExperimentConfig config;
  ASSERT_EQ(config.conditions.size(), 5u);
  for (const Condition c : config.conditions) EXPECT_TRUE(c.def().paper.has_value()) << c.name();
}

TEST(ForagerBatchExperiment, RefusesOtherLaneCounts) {
  ExperimentConfig config;
  config.lanes = 3;
  EXPECT_THROW(config.validate(), InvalidInput);
}

}  // namespace
}  // namespace unstuck
