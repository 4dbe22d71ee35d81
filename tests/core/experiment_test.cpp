// The experiment runner: per-trial results independent of thread count, recorded seeds,
// summaries and comparisons consistent with the runs, hooks, and validation.
#include "unstuck/experiment.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <set>
#include <string>
#include <vector>

#include "condition_names.hpp"
#include "test_scenarios.hpp"
#include "unstuck/error.hpp"
#include "unstuck/limits.hpp"

namespace unstuck {
namespace {

// Two patches in an open arena: within the step limit some trials find both, some do not.
Scenario small_scenario() {
  Scenario s = testing::open_scenario();
  s.arena.patches = {{{30.0, 30.0}, 1.0}, {{70.0, 75.0}, 1.0}};
  s.arena.start_region = {40.0, 10.0, 90.0, 50.0};
  s.classify.window_steps = 300;
  return s;
}

ExperimentConfig small_config(int threads) {
  ExperimentConfig c;
  c.trials = 4;
  c.seed = 77;
  c.threads = threads;
  c.max_steps = 2000;
  return c;
}

TEST(Experiment, SameSeedSameResultsWithOneAndTwoThreads) {
  const ForagerModel model(small_scenario());
  const ExperimentResult one = run_experiment(model, small_config(1));
  const ExperimentResult two = run_experiment(model, small_config(2));
  const ExperimentResult again = run_experiment(model, small_config(2));
  ASSERT_EQ(one.conditions.size(), paper_conditions().size());
  ASSERT_EQ(two.conditions.size(), one.conditions.size());
  for (std::size_t c = 0; c < one.conditions.size(); ++c) {
    EXPECT_EQ(one.conditions[c].condition, paper_conditions()[c]);
    ASSERT_EQ(one.conditions[c].runs.size(), 4u);
    EXPECT_EQ(one.conditions[c].runs, two.conditions[c].runs) << paper_conditions()[c].name();
    EXPECT_EQ(two.conditions[c].runs, again.conditions[c].runs);
  }
  EXPECT_EQ(one.total_steps, two.total_steps);
  EXPECT_TRUE(one.complete);
  EXPECT_TRUE(two.complete);
}

// A trial of an experiment is make_trial_state's start run alone: with either kind of start.
TEST(Experiment, RecordedSeedsAreTrialSeedsAndRunsAreReproducibleAlone) {
  const ForagerModel model(small_scenario());
  for (const Starts starts : {Starts::shared, Starts::independent}) {
    SCOPED_TRACE(std::string(starts_name(starts)));
    ExperimentConfig config = small_config(2);
    config.starts = starts;
    const ExperimentResult r = run_experiment(model, config);
    std::set<std::uint64_t> seeds;
    for (const ConditionResult& cr : r.conditions) {
      for (int i = 0; i < config.trials; ++i) {
        const TrialResult& run = cr.runs[static_cast<std::size_t>(i)];
        EXPECT_EQ(run.seed, trial_seed(config.seed, cr.condition, i));
        seeds.insert(run.seed);
        ForagerState state = make_trial_state(model, config.seed, cr.condition, i, starts);
        TrialResult alone = run_trial(model, cr.condition, state, config.max_steps);
        alone.seed = run.seed;
        EXPECT_EQ(run, alone);
        // Independent starts: each trial is a function of its seed alone, as it always was.
        if (starts == Starts::independent) {
          EXPECT_EQ(run, run_trial(model, cr.condition, run.seed, config.max_steps));
        }
      }
    }
    EXPECT_EQ(seeds.size(), paper_conditions().size() * static_cast<std::size_t>(config.trials));
  }
}

// Shared starts: trial k of every condition starts from one pose, drawn from (seed, k); the
// trials' own streams still differ. Independent starts (the default) differ by condition.
TEST(Experiment, SharedStartsGiveTrialKOfEveryConditionTheSamePose) {
  const ForagerModel model(small_scenario());
  EXPECT_EQ(ExperimentConfig{}.starts, Starts::independent);
  std::set<std::pair<double, double>> trial_starts;
  for (int k = 0; k < 20; ++k) {
    const ForagerState first =
        make_trial_state(model, 9, testing::condition("reactive"), k, Starts::shared);
    EXPECT_EQ(start_seed(9, testing::condition("reactive"), k, Starts::shared), start_seed(9, k));
    trial_starts.insert({first.position.x, first.heading});
    std::set<double> independent_x;
    for (const Condition c : all_conditions()) {
      const ForagerState s = make_trial_state(model, 9, c, k, Starts::shared);
      EXPECT_EQ(s.position, first.position) << c.name() << " trial " << k;
      EXPECT_EQ(s.heading, first.heading) << c.name() << " trial " << k;
      EXPECT_TRUE(s.rng == Rng(trial_seed(9, c, k))) << "its own stream, fresh";
      const ForagerState own = make_trial_state(model, 9, c, k, Starts::independent);
      EXPECT_EQ(start_seed(9, c, k, Starts::independent), trial_seed(9, c, k));
      independent_x.insert(own.position.x);
    }
    EXPECT_EQ(independent_x.size(), all_conditions().size()) << "trial " << k;
  }
  EXPECT_EQ(trial_starts.size(), 20u) << "each trial its own start";
  EXPECT_NE(make_trial_state(model, 9, testing::condition("stasis"), 0, Starts::shared).position,
            make_trial_state(model, 10, testing::condition("stasis"), 0, Starts::shared).position);
  // The start stream is none of the trials' own streams.
  for (const Condition c : all_conditions()) EXPECT_NE(start_seed(9, 3), trial_seed(9, c, 3));
}

TEST(Experiment, StartsNamesRoundTrip) {
  for (const Starts s : {Starts::shared, Starts::independent})
    EXPECT_EQ(parse_starts(starts_name(s)), s);
  EXPECT_EQ(parse_starts("paired"), std::nullopt);
}

TEST(Experiment, TrialSeedDependsOnEveryPart) {
  std::set<std::uint64_t> seeds;
  for (const std::uint64_t seed : {1ull, 2ull, 1ull << 40}) {
    for (const Condition c : all_conditions()) {
      for (int t = 0; t < 50; ++t) seeds.insert(trial_seed(seed, c, t));
    }
  }
  EXPECT_EQ(seeds.size(), 3u * all_conditions().size() * 50u);
  EXPECT_EQ(trial_seed(5, testing::condition("random"), 3),
            trial_seed(5, testing::condition("random"), 3));
}

TEST(Experiment, SubsetOfConditionsGivesTheSameRuns) {
  const ForagerModel model(small_scenario());
  const ExperimentResult all = run_experiment(model, small_config(1));
  ExperimentConfig subset = small_config(2);
  subset.conditions = {testing::condition("stasis+cyclic"), testing::condition("random")};
  const ExperimentResult some = run_experiment(model, subset);
  ASSERT_EQ(some.conditions.size(), 2u);
  EXPECT_EQ(some.conditions[0].condition, testing::condition("stasis+cyclic"));
  EXPECT_EQ(some.conditions[0].runs, all.conditions[4].runs);
  EXPECT_EQ(some.conditions[1].runs, all.conditions[1].runs);
  ASSERT_EQ(some.comparisons.size(), 1u);
  EXPECT_EQ(some.comparisons[0].a, testing::condition("stasis+cyclic"));
  EXPECT_EQ(some.comparisons[0].b, testing::condition("random"));
}

TEST(Experiment, SummaryAndComparisonsAreConsistentWithRuns) {
  const ForagerModel model(small_scenario());
  ExperimentConfig config = small_config(2);
  config.trials = 6;
  const ExperimentResult r = run_experiment(model, config);
  long long total = 0;
  int successes = 0;
  for (const ConditionResult& cr : r.conditions) {
    std::vector<double> steps;
    for (const TrialResult& run : cr.runs) {
      total += run.steps;
      EXPECT_GE(run.steps, 1);
      EXPECT_LE(run.steps, config.max_steps);
      EXPECT_EQ(run.found_all, run.failure == Failure::none);
      EXPECT_GE(run.patches_eaten, 0);
      EXPECT_LE(run.patches_eaten, 2);
      if (run.found_all) {
        EXPECT_EQ(run.patches_eaten, 2);
        steps.push_back(static_cast<double>(run.steps));
      } else {
        EXPECT_EQ(run.steps, config.max_steps);
      }
    }
    EXPECT_EQ(cr.found_all, static_cast<int>(steps.size()));
    const Summary expected = summarize(steps);
    EXPECT_EQ(cr.steps.n, expected.n);
    EXPECT_DOUBLE_EQ(cr.steps.mean, expected.mean);
    EXPECT_DOUBLE_EQ(cr.steps.sd, expected.sd);
    successes += cr.found_all;
  }
  EXPECT_EQ(r.total_steps, total);
  EXPECT_GT(r.wall_seconds, 0.0);
  // Every pair once, in condition order, with the Welch test of their step summaries.
  const std::size_t n = r.conditions.size();
  ASSERT_EQ(r.comparisons.size(), n * (n - 1) / 2);
  std::size_t k = 0;
  int tested = 0;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j, ++k) {
      const Comparison& cmp = r.comparisons[k];
      EXPECT_EQ(cmp.a, r.conditions[i].condition);
      EXPECT_EQ(cmp.b, r.conditions[j].condition);
      const auto expected = welch_t_test(r.conditions[i].steps, r.conditions[j].steps);
      ASSERT_EQ(cmp.test.has_value(), expected.has_value());
      if (expected) {
        ++tested;
        EXPECT_EQ(cmp.test->t, expected->t);
        EXPECT_EQ(cmp.test->df, expected->df);
        EXPECT_EQ(cmp.test->p, expected->p);
      }
    }
  }
  // The scenario is meant to give a mix of outcomes, so the checks above were exercised.
  EXPECT_GT(successes, 0);
  EXPECT_LT(successes, static_cast<int>(n) * config.trials);
  EXPECT_GT(tested, 0);
}

TEST(Experiment, SummarizeExperimentRecomputesFromRuns) {
  ExperimentResult r;
  ConditionResult a, b;
  a.condition = testing::condition("random");
  b.condition = testing::condition("stasis");
  a.runs = {{1, true, 100, 2, Failure::none, -1}, {2, true, 300, 2, Failure::none, -1},
            {3, false, 1000, 1, Failure::other, -1}};
  b.runs = {{4, true, 200, 2, Failure::none, -1}, {5, true, 220, 2, Failure::none, -1},
            {6, true, 240, 2, Failure::none, -1}};
  r.conditions = {a, b};
  summarize_experiment(r);
  EXPECT_EQ(r.total_steps, 100 + 300 + 1000 + 200 + 220 + 240);
  EXPECT_EQ(r.conditions[0].found_all, 2);
  EXPECT_DOUBLE_EQ(r.conditions[0].steps.mean, 200.0);
  EXPECT_NEAR(r.conditions[0].steps.sd, std::sqrt(20000.0), 1e-9);
  EXPECT_EQ(r.conditions[1].found_all, 3);
  EXPECT_DOUBLE_EQ(r.conditions[1].steps.mean, 220.0);
  EXPECT_NEAR(r.conditions[1].steps.sd, 20.0, 1e-12);
  ASSERT_EQ(r.comparisons.size(), 1u);
  ASSERT_TRUE(r.comparisons[0].test);
  EXPECT_NEAR(r.comparisons[0].test->t, -20.0 / std::sqrt(20000.0 / 2 + 400.0 / 3), 1e-12);
  // Too few successes: no test.
  r.conditions[1].runs.resize(1);
  summarize_experiment(r);
  EXPECT_FALSE(r.comparisons[0].test);
}

TEST(Experiment, HooksSeeEveryTrialAndKnownResultsAreNotRerun) {
  const ForagerModel model(small_scenario());
  ExperimentConfig config = small_config(2);
  config.conditions = {testing::condition("reactive"), testing::condition("stasis")};
  const TrialResult fake{999, true, 5, 2, Failure::none, -1};
  std::vector<std::pair<std::size_t, int>> seen;
  ExperimentHooks hooks;
  hooks.known = [&](std::size_t ci, int trial) -> std::optional<TrialResult> {
    if (ci == 1 && trial == 2) return fake;
    return std::nullopt;
  };
  hooks.on_trial = [&](std::size_t ci, int trial, const TrialResult& r) {
    seen.emplace_back(ci, trial);
    EXPECT_EQ(r.seed, trial_seed(config.seed, config.conditions[ci], trial));
  };
  const ExperimentResult r = run_experiment(model, config, hooks);
  EXPECT_EQ(r.conditions[1].runs[2], fake);
  EXPECT_EQ(seen.size(), 2u * 4u - 1u);  // every trial but the known one
  EXPECT_EQ(std::count(seen.begin(), seen.end(), std::pair<std::size_t, int>{1, 2}), 0);
  EXPECT_TRUE(r.complete);
  // The known trial's steps count in the total but were not simulated by this call.
  EXPECT_EQ(r.simulated_steps, r.total_steps - fake.steps);
  EXPECT_EQ(r.conditions[1].found_all, 1 + static_cast<int>(std::count_if(
                                               r.conditions[1].runs.begin(),
                                               r.conditions[1].runs.end(),
                                               [&](const TrialResult& t) {
                                                 return t.found_all && !(t == fake);
                                               })));
}

TEST(Experiment, StopFlagEndsEarlyAndMarksIncomplete) {
  const ForagerModel model(small_scenario());
  std::atomic<bool> stop{true};
  ExperimentHooks hooks;
  hooks.stop = &stop;
  const ExperimentResult r = run_experiment(model, small_config(2), hooks);
  EXPECT_FALSE(r.complete);
  EXPECT_EQ(r.total_steps, 0);
  for (const ConditionResult& cr : r.conditions) {
    for (const TrialResult& t : cr.runs) EXPECT_EQ(t.steps, 0);
  }
}

TEST(Experiment, ValidationNamesTheSetting) {
  const ForagerModel model(small_scenario());
  auto message = [&](ExperimentConfig c) -> std::string {
    try {
      (void)run_experiment(model, c);
    } catch (const InvalidInput& e) {
      return e.what();
    }
    return "";
  };
  ExperimentConfig c = small_config(1);
  c.trials = 0;
  EXPECT_EQ(message(c).rfind("trials:", 0), 0u) << message(c);
  c = small_config(1);
  c.max_steps = 0;
  EXPECT_EQ(message(c).rfind("max_steps:", 0), 0u) << message(c);
  c = small_config(1);
  c.threads = -1;
  EXPECT_EQ(message(c).rfind("threads:", 0), 0u) << message(c);
  c = small_config(1);
  c.conditions.clear();
  EXPECT_EQ(message(c).rfind("conditions", 0), 0u) << message(c);
}

// The limits every front end shares (unstuck/limits.hpp): 100,000 threads used to abort the
// process when they could not all be created; a condition twice ran its trials twice.
TEST(Experiment, LimitsAreTheSharedOnes) {
  auto message = [&](ExperimentConfig c) -> std::string {
    try {
      c.validate();
    } catch (const InvalidInput& e) {
      return e.what();
    }
    return "";
  };
  ExperimentConfig c = small_config(1);
  c.threads = limits::kMaxThreads;
  EXPECT_EQ(message(c), "");
  c.threads = 100000;
  EXPECT_EQ(message(c), "threads: expected 0 (all cores) or a count up to 1024, got 100000");
  c = small_config(1);
  c.trials = static_cast<int>(limits::kMaxTrials) + 1;
  EXPECT_EQ(message(c).rfind("trials: expected a value in [1, 1000000]", 0), 0u) << message(c);
  c = small_config(1);
  c.max_steps = limits::kMaxSteps + 1;
  EXPECT_EQ(message(c).rfind("max_steps: expected a value in [1, 10^12]", 0), 0u) << message(c);
  c = small_config(1);
  c.conditions = {c.conditions[0], c.conditions[0]};
  EXPECT_EQ(message(c), "conditions: expected each condition once, got '" +
                            std::string(c.conditions[0].name()) + "' twice");
}

}  // namespace
}  // namespace unstuck
