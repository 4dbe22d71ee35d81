// Golden results: the referee of every speed-up. A fixed scenario
// (tests/data/golden_scenario.toml, the built-in scenario as it was when the golden values were
// made, so that later calibration does not move it) is run for a fixed seed, and each trial's
// steps, found_all, patches_eaten and failure must equal tests/data/golden_results.txt exactly.
// So must a hash of the bits of the whole final ForagerState (pose, heading, patches, network,
// detectors, gate, random stream) of one trial per condition, computed on 1 and on 2 threads.
//
// The pin, tests/data/golden_results_portable.txt, was generated when unstuck's own sin, cos and
// log1p (portable_math.hpp) were added, before any optimisation that followed. (The C library's
// functions, and their pin, were retired when the step was written once for every lane width;
// docs/model.md, "Portable maths".) A pin is generated once:
//   UNSTUCK_GOLDEN_GENERATE=portable ./build/tests/golden_test
// (the tests are then skipped). Never regenerate one to make an optimisation pass: a change of
// any value means the optimisation changed what a trial does.
#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "condition_names.hpp"
#include "scenario_toml.hpp"
#include "unstuck/experiment.hpp"
#include "unstuck/forager.hpp"
#include "forager_batch.hpp"
#include "unstuck/trial.hpp"

namespace unstuck {
namespace {

constexpr std::uint64_t kSeed = 20261212;
constexpr int kTrials = 6;
constexpr long long kMaxSteps = 30000;

const std::string kScenarioPath = std::string(UNSTUCK_TEST_DATA) + "/golden_scenario.toml";
std::string results_path() {
  return std::string(UNSTUCK_TEST_DATA) + "/golden_results_portable.txt";
}

// The pins are of the paper's conditions (the rows with a paper row); the escape strategies'
// rows are checked lane against lane by forager_batch_test and conditions_test.

// FNV-1a over 64-bit words.
struct Hasher {
  std::uint64_t h = 0xcbf29ce484222325ull;
  void word(std::uint64_t w) {
    for (int i = 0; i < 8; ++i) {
      h ^= (w >> (8 * i)) & 0xFF;
      h *= 0x100000001b3ull;
    }
  }
  void real(double d) { word(std::bit_cast<std::uint64_t>(d)); }
};

std::uint64_t state_hash(const ForagerState& s) {
  Hasher h;
  h.word(static_cast<std::uint64_t>(s.step));
  h.real(s.position.x);
  h.real(s.position.y);
  h.real(s.heading);
  for (const PatchState& p : s.patches) {
    h.real(p.center.x);
    h.real(p.center.y);
    h.real(p.size);
    h.real(p.radius);
    h.word(p.eaten ? 1 : 0);
  }
  h.word(static_cast<std::uint64_t>(s.patches_left));
  for (double v : s.network.v) h.real(v);
  for (double v : s.network.rate) h.real(v);
  for (double v : s.network.net) h.real(v);
  h.real(s.stasis.level());
  h.real(s.stasis.last_rate());
  h.real(s.cycle.level());
  h.word(static_cast<std::uint64_t>(s.cycle.last_hits()));
  for (std::size_t i = 0; i < s.cycle.sensors(); ++i) h.real(s.cycle.threshold(i));
  h.real(s.gate);
  h.real(s.taste);
  h.real(s.chem_left);
  h.real(s.chem_right);
  h.real(s.turn);
  Rng rng = s.rng;  // the stream's position: its next draws
  h.word(rng.next_u64());
  h.word(rng.next_u64());
  h.word(static_cast<std::uint64_t>(s.fault_step));
  return h.h;
}

std::string hex(std::uint64_t v) {
  std::ostringstream out;
  out << std::hex << v;
  return out.str();
}

std::string result_line(Condition c, int trial, const TrialResult& r) {
  std::ostringstream out;
  out << "trial " << c.name() << ' ' << trial << ' ' << r.seed << ' ' << r.steps << ' '
      << (r.found_all ? 1 : 0) << ' ' << r.patches_eaten << ' '
      << (r.failure == Failure::none ? "-" : std::string(failure_name(r.failure)));
  return out.str();
}

std::string hash_line(Condition c, std::uint64_t hash) {
  return "state " + std::string(c.name()) + " 0 " + hex(hash);
}

// Final-state hash of trial 0 of every condition, the trials shared among `threads` threads.
std::vector<std::uint64_t> final_state_hashes(const ForagerModel& model, int threads) {
  std::vector<std::uint64_t> hashes(paper_conditions().size());
  auto work = [&](int first) {
    for (std::size_t i = static_cast<std::size_t>(first); i < paper_conditions().size();
         i += static_cast<std::size_t>(threads)) {
      const Condition c = paper_conditions()[i];
      ForagerState s = model.make_state(trial_seed(kSeed, c, 0));
      run_trial(model, c, s, kMaxSteps);
      hashes[i] = state_hash(s);
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work, t);
  work(0);
  for (std::thread& t : pool) t.join();
  return hashes;
}

ExperimentResult run_golden(const ForagerModel& model, int threads, int lanes) {
  ExperimentConfig config;
  config.trials = kTrials;
  config.seed = kSeed;
  config.threads = threads;
  config.lanes = lanes;
  config.max_steps = kMaxSteps;
  // The default, said explicitly: the pins predate Starts::shared, and each (condition, trial)
  // draws its start from its own seed, as make_state(trial_seed) below does. Shared starts
  // differ only in the start pose drawn (experiment_test checks them), not in how a trial steps.
  config.starts = Starts::independent;
  return run_experiment(model, config);
}

std::vector<std::string> golden_lines(const ExperimentResult& result,
                                      const std::vector<std::uint64_t>& hashes) {
  std::vector<std::string> lines;
  for (const ConditionResult& cr : result.conditions) {
    for (int t = 0; t < kTrials; ++t)
      lines.push_back(result_line(cr.condition, t, cr.runs[static_cast<std::size_t>(t)]));
  }
  for (std::size_t i = 0; i < paper_conditions().size(); ++i)
    lines.push_back(hash_line(paper_conditions()[i], hashes[i]));
  return lines;
}

std::vector<std::string> read_expected() {
  std::ifstream in(results_path());
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    lines.push_back(line);
  }
  return lines;
}

bool generating() {
  return std::getenv("UNSTUCK_GOLDEN_GENERATE") != nullptr;
}

class Golden : public ::testing::Test {
 protected:
  void SetUp() override { model_ = std::make_unique<ForagerModel>(load_scenario(kScenarioPath)); }
  std::unique_ptr<ForagerModel> model_;
};

TEST_F(Golden, GenerateWhenAsked) {
  const char* which = std::getenv("UNSTUCK_GOLDEN_GENERATE");
  if (which == nullptr || std::string(which) != "portable") GTEST_SKIP() << "not generating";
  const std::vector<std::string> lines =
      golden_lines(run_golden(*model_, 1, 1), final_state_hashes(*model_, 1));
  std::ofstream out(results_path());
  out << "# Golden results of tests/core/golden_test.cpp: seed " << kSeed << ", " << kTrials
      << " trials per condition, max_steps " << kMaxSteps
      << ", tests/data/golden_scenario.toml, math = " << which << ".\n"
      << "# trial CONDITION TRIAL SEED STEPS FOUND_ALL PATCHES_EATEN FAILURE\n"
      << "# state CONDITION TRIAL FNV1A-HASH-OF-THE-FINAL-FORAGERSTATE\n"
      << "# Generated once, before the speed work that followed (UNSTUCK_GOLDEN_GENERATE); do not "
         "regenerate.\n";
  for (const std::string& line : lines) out << line << '\n';
  ASSERT_TRUE(out.good());
}

TEST_F(Golden, ScenarioFileIsStable) {
  // The scenario file reads back to itself, so the golden values do not depend on the defaults.
  const Scenario s = load_scenario(kScenarioPath);
  EXPECT_EQ(scenario_from_toml(scenario_to_toml(s), "round trip"), s);
}

TEST_F(Golden, PerTrialResultsOnOneAndTwoThreads) {
  if (generating()) GTEST_SKIP() << "generating";
  const std::vector<std::string> expected = read_expected();
  ASSERT_EQ(expected.size(), paper_conditions().size() * (kTrials + 1))
      << "missing or incomplete " << results_path();
  const std::vector<std::uint64_t> hashes = final_state_hashes(*model_, 1);
  // lanes = 8 and 4 step the trials in ForagerBatch lanes of that width (where the build and CPU
  // have them), 1 with ForagerModel::step alone: all must give the pinned results.
  for (int lanes : {1, 4, 8}) {
    for (int threads : {1, 2}) {
      const std::vector<std::string> got =
          golden_lines(run_golden(*model_, threads, lanes), hashes);
      ASSERT_EQ(got.size(), expected.size());
      for (std::size_t i = 0; i < got.size(); ++i)
        EXPECT_EQ(got[i], expected[i])
            << "threads = " << threads << ", lanes = " << lanes << ", line " << i;
    }
  }
}

// Trial 0 of every condition in the lanes of one ForagerBatch<W> (conditions repeating across
// the lanes), each stepped until it ends as run_trial would end it; the stored states hash as
// the scalar ones do.
template <int W>
void expect_batch_final_states(const ForagerModel& model, BatchCode code) {
  const std::vector<std::uint64_t> expected = final_state_hashes(model, 1);
  const auto condition = [](int lane) {
    return paper_conditions()[lane % paper_conditions().size()];
  };
  ForagerBatch<W> batch(model, code);
  std::vector<ForagerState> states;
  for (int lane = 0; lane < W; ++lane)
    states.push_back(model.make_state(trial_seed(kSeed, condition(lane), 0)));
  for (int lane = 0; lane < W; ++lane)
    batch.load(lane, condition(lane), states[static_cast<std::size_t>(lane)]);
  for (bool any = true; any;) {
    any = false;
    for (int lane = 0; lane < W; ++lane) {
      if (!batch.busy(lane)) continue;
      if (batch.steps(lane) >= kMaxSteps || batch.patches_left(lane) == 0 ||
          batch.fault_step(lane) >= 0) {
        batch.store(lane, states[static_cast<std::size_t>(lane)]);
        batch.release(lane);
      } else {
        any = true;
      }
    }
    if (any) batch.step();
  }
  for (int lane = 0; lane < W; ++lane)
    EXPECT_EQ(state_hash(states[static_cast<std::size_t>(lane)]),
              expected[static_cast<std::size_t>(lane) % paper_conditions().size()])
        << W << " lanes (" << (code == BatchCode::native ? "native" : "portable") << "), lane "
        << lane << ", " << condition(lane).name();
}

TEST_F(Golden, FinalStateHashThroughPortableBatchLanes) {
  // The portable lane code runs on every machine: the pin holds through it at 4 and 8 lanes.
  if (generating()) GTEST_SKIP() << "generating";
  expect_batch_final_states<4>(*model_, BatchCode::portable);
  expect_batch_final_states<8>(*model_, BatchCode::portable);
}

TEST_F(Golden, FinalStateHashThroughNativeBatchLanes) {
  if (generating()) GTEST_SKIP() << "generating";
  bool ran = false;
  if (ForagerBatch<4>::supports(*model_)) {
    expect_batch_final_states<4>(*model_, BatchCode::native);
    ran = true;
  }
  if (ForagerBatch<8>::supports(*model_)) {
    expect_batch_final_states<8>(*model_, BatchCode::native);
    ran = true;
  }
  if (!ran) GTEST_SKIP() << "no native SIMD batch for this build or CPU";
}

TEST_F(Golden, FinalStateHashIndependentOfThreads) {
  if (generating()) GTEST_SKIP() << "generating";
  const std::vector<std::uint64_t> one = final_state_hashes(*model_, 1);
  const std::vector<std::uint64_t> two = final_state_hashes(*model_, 2);
  EXPECT_EQ(one, two);
  // A run interrupted by nothing and one stepped by hand end in the same state.
  const Condition c = testing::condition("stasis+cyclic");
  ForagerState by_hand = model_->make_state(trial_seed(kSeed, c, 0));
  while (by_hand.step < kMaxSteps && by_hand.patches_left > 0 && by_hand.fault_step < 0)
    model_->step(c, by_hand);
  EXPECT_EQ(state_hash(by_hand), one[4]);
}

}  // namespace
}  // namespace unstuck
