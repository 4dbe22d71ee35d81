// The benchmark's arithmetic (include/unstuck/benchmark.hpp): which arenas it draws, a row from
// a condition's trials, and the summary over arenas, on hand-built results; and its runner on
// small arenas, against run_experiment.
#include "unstuck/benchmark.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>

#include "unstuck/arena_families.hpp"

namespace unstuck {
namespace {

Condition named(const char* name) {
  return *parse_condition(name);
}

TEST(Benchmark, ArenasPerFamilyFromTheSeed) {
  const auto a =
      benchmark_arenas(7, {ArenaFamily::paper, ArenaFamily::maze, ArenaFamily::rooms}, 3);
  ASSERT_EQ(a.size(), 7u) << "the paper family, whose seed is ignored, gives one arena";
  EXPECT_EQ(a[0], (BenchmarkArena{ArenaFamily::paper, 0}));
  std::set<std::uint64_t> seeds;
  for (std::size_t i = 1; i < a.size(); ++i) seeds.insert(a[i].seed);
  EXPECT_EQ(seeds.size(), 6u);
  EXPECT_EQ(a[1].family, ArenaFamily::maze);
  EXPECT_EQ(a[4].family, ArenaFamily::rooms);
  // A family's arenas depend neither on the other families nor on how many are drawn.
  const auto b = benchmark_arenas(7, {ArenaFamily::rooms}, 2);
  EXPECT_EQ(b[0], a[4]);
  EXPECT_EQ(b[1], a[5]);
  EXPECT_EQ(a[1].seed, benchmark_arena_seed(7, ArenaFamily::maze, 0));
  EXPECT_NE(benchmark_arenas(8, {ArenaFamily::rooms}, 1)[0], b[0]);
  EXPECT_NE(benchmark_arena_seed(7, ArenaFamily::maze, 0),
            benchmark_arena_seed(7, ArenaFamily::rooms, 0));
}

TEST(Benchmark, RowFromTrialsByHand) {
  ConditionResult cr;
  cr.condition = named("random");
  // Found all at 100 and 300 steps; cut off at the limit, 1000, with 2 of 4 patches.
  cr.runs = {{1, true, 300, 4, Failure::none, -1},
             {2, false, 1000, 2, Failure::stasis, -1},
             {3, true, 100, 4, Failure::none, -1}};
  const BenchmarkRow r = benchmark_row({ArenaFamily::maze, 9}, cr);
  EXPECT_EQ(r.trials, 3);
  EXPECT_EQ(r.found_all, 2);
  EXPECT_EQ(r.mean_steps, 200.0);
  // KM: at 100, S = 2/3; at 300, S = 2/3 · 1/2 = 1/3 <= 0.5.
  EXPECT_EQ(r.median_steps, 300.0);
  EXPECT_DOUBLE_EQ(r.patches_eaten_mean, 10.0 / 3.0);
  EXPECT_DOUBLE_EQ(r.found_all_rate(), 2.0 / 3.0);
  // None found all: no mean, and no median.
  for (TrialResult& t : cr.runs) t = {t.seed, false, 1000, 1, Failure::cycle, -1};
  const BenchmarkRow none = benchmark_row({ArenaFamily::maze, 9}, cr);
  EXPECT_FALSE(none.mean_steps);
  EXPECT_FALSE(none.median_steps);
}

// A row of `trials` trials of which `found` found all food.
BenchmarkRow row(ArenaFamily f, std::uint64_t seed, const char* condition, int found, int trials) {
  BenchmarkRow r;
  r.arena = {f, seed};
  r.condition = named(condition);
  r.trials = trials;
  r.found_all = found;
  return r;
}

TEST(Benchmark, SummaryByHand) {
  // Two mazes and two rooms; stasis+cyclic finds more than random in every arena but one tie.
  const std::vector<std::vector<BenchmarkRow>> rows = {
      {row(ArenaFamily::maze, 1, "random", 2, 10),
       row(ArenaFamily::maze, 1, "stasis+cyclic", 8, 10)},
      {row(ArenaFamily::maze, 2, "random", 4, 10),
       row(ArenaFamily::maze, 2, "stasis+cyclic", 6, 10)},
      {row(ArenaFamily::rooms, 3, "random", 5, 10),
       row(ArenaFamily::rooms, 3, "stasis+cyclic", 5, 10)},
      {row(ArenaFamily::rooms, 4, "random", 1, 10),
       row(ArenaFamily::rooms, 4, "stasis+cyclic", 9, 10)}};
  const BenchmarkSummary s = summarize_benchmark(rows, 11);
  ASSERT_EQ(s.overall.size(), 2u);
  EXPECT_DOUBLE_EQ(s.overall[0].found_all_rate, (0.2 + 0.4 + 0.5 + 0.1) / 4);
  EXPECT_DOUBLE_EQ(s.overall[1].found_all_rate, (0.8 + 0.6 + 0.5 + 0.9) / 4);
  // Ranks per arena (1 = best): 2, 2, 1.5, 2 and 1, 1, 1.5, 1.
  EXPECT_DOUBLE_EQ(s.overall[0].mean_rank, 7.5 / 4);
  EXPECT_DOUBLE_EQ(s.overall[1].mean_rank, 4.5 / 4);
  for (const BenchmarkConditionSummary& c : s.overall) {
    EXPECT_EQ(c.arenas, 4);
    EXPECT_LE(c.interval.low, c.found_all_rate);
    EXPECT_GE(c.interval.high, c.found_all_rate);
  }
  // Resampled within families: random's mean is at least (0.2 + 0.2 + 0.1 + 0.1)/4 and at most
  // (0.4 + 0.4 + 0.5 + 0.5)/4.
  EXPECT_GE(s.overall[0].interval.low, 0.15);
  EXPECT_LE(s.overall[0].interval.high, 0.45);
  ASSERT_EQ(s.families.size(), 2u);
  EXPECT_EQ(s.families[0].family, ArenaFamily::maze);
  EXPECT_DOUBLE_EQ(s.families[0].conditions[1].found_all_rate, 0.7);
  EXPECT_DOUBLE_EQ(s.families[1].conditions[0].mean_rank, 1.75);
  ASSERT_TRUE(s.friedman);
  EXPECT_EQ(s.friedman->blocks, 4);
  EXPECT_EQ(s.friedman->treatments, 2);
  EXPECT_EQ(s.friedman->mean_ranks, (std::vector<double>{7.5 / 4, 4.5 / 4}));
  ASSERT_EQ(s.pairs.size(), 1u);
  // Differences −0.6, −0.2, 0, −0.8: the zero dropped, n = 3, all negative: exact p = 2/8.
  EXPECT_EQ(s.pairs[0].test.n, 3);
  EXPECT_TRUE(s.pairs[0].test.exact);
  EXPECT_DOUBLE_EQ(s.pairs[0].test.p, 0.25);
  EXPECT_DOUBLE_EQ(s.pairs[0].p_holm, 0.25);
  // Deterministic from the seed; another seed resamples otherwise.
  const BenchmarkSummary again = summarize_benchmark(rows, 11);
  EXPECT_EQ(again.overall[0].interval.low, s.overall[0].interval.low);
  EXPECT_EQ(again.overall[1].interval.high, s.overall[1].interval.high);
  EXPECT_NE(summarize_benchmark(rows, 12).bootstrap_seed, s.bootstrap_seed);
}

TEST(Benchmark, EqualDifferencesOfRatesTieInTheSignedRankTest) {
  // 0.6 − 0.4 and 0.5 − 0.3 are not the same double, but the same difference of 2 trials in 10:
  // they share rank 1.5, so the test has ties (normal approximation), W− = 1.5 + 1.5 + 3.
  const std::vector<std::vector<BenchmarkRow>> rows = {
      {row(ArenaFamily::maze, 1, "random", 4, 10), row(ArenaFamily::maze, 1, "stasis", 6, 10)},
      {row(ArenaFamily::maze, 2, "random", 3, 10), row(ArenaFamily::maze, 2, "stasis", 5, 10)},
      {row(ArenaFamily::maze, 3, "random", 1, 10), row(ArenaFamily::maze, 3, "stasis", 9, 10)}};
  ASSERT_NE(0.6 - 0.4, 0.5 - 0.3);
  const BenchmarkSummary s = summarize_benchmark(rows, 1);
  ASSERT_EQ(s.pairs.size(), 1u);
  EXPECT_FALSE(s.pairs[0].test.exact);
  EXPECT_EQ(s.pairs[0].test.w_minus, 6.0);
  EXPECT_EQ(s.pairs[0].test.w_plus, 0.0);
  // z = (0 − 3) / sqrt(3·4·7/24 − (2³ − 2)/48) = −3 / sqrt(3.375).
  EXPECT_NEAR(s.pairs[0].test.z, -3.0 / std::sqrt(3.375), 1e-14);
}

// A row whose trials found all food at `times` (each censored at 1000 when negative).
BenchmarkRow timed(ArenaFamily f, std::uint64_t seed, const char* condition,
                   std::vector<double> times) {
  BenchmarkRow r = row(f, seed, condition, 0, static_cast<int>(times.size()));
  for (double t : times) {
    r.times.push_back({t < 0 ? 1000.0 : t, t >= 0});
    r.found_all += t >= 0 ? 1 : 0;
  }
  r.median_steps = kaplan_meier_median(r.times);
  return r;
}

TEST(Benchmark, SpeedRatioOfMediansAndStratifiedLogRank) {
  // Medians (KM, 3 trials: the second event) a/b: maze 1: 200/400, maze 2: 300/300, rooms 3:
  // 100/400; rooms 4: a never reaches one half (two censored), so it is left out of the ratio
  // but not of the log-rank test.
  const std::vector<std::vector<BenchmarkRow>> rows = {
      {timed(ArenaFamily::maze, 1, "random", {100, 200, 300}),
       timed(ArenaFamily::maze, 1, "levy", {350, 400, 500})},
      {timed(ArenaFamily::maze, 2, "random", {250, 300, 900}),
       timed(ArenaFamily::maze, 2, "levy", {200, 300, 320})},
      {timed(ArenaFamily::rooms, 3, "random", {50, 100, 150}),
       timed(ArenaFamily::rooms, 3, "levy", {380, 400, 420})},
      {timed(ArenaFamily::rooms, 4, "random", {600, -1, -1}),
       timed(ArenaFamily::rooms, 4, "levy", {500, 550, 700})}};
  const BenchmarkSummary s = summarize_benchmark(rows, 3);
  ASSERT_EQ(s.speed.size(), 1u);
  const BenchmarkSpeedPair& p = s.speed[0];
  EXPECT_EQ(p.a, named("random"));
  EXPECT_EQ(p.arenas, 3);
  ASSERT_TRUE(p.ratio && p.interval);
  EXPECT_DOUBLE_EQ(*p.ratio, 0.5);  // the median of 0.25, 0.5, 1
  // Resampled within families among the defined ratios (maze: 0.5, 1; rooms: 0.25): every
  // resample's median lies in [0.25, 1].
  EXPECT_GE(p.interval->low, 0.25);
  EXPECT_LE(p.interval->high, 1.0);
  EXPECT_LE(p.interval->low, *p.ratio);
  EXPECT_GE(p.interval->high, *p.ratio);
  // The log-rank test is over all four arenas, as stratified_log_rank of their samples.
  std::vector<std::vector<SurvivalObservation>> a, b;
  for (const auto& r : rows) {
    a.push_back(r[0].times);
    b.push_back(r[1].times);
  }
  const LogRankResult want = stratified_log_rank(a, b);
  EXPECT_EQ(p.log_rank.strata, 4);
  EXPECT_EQ(p.log_rank.z, want.z);
  EXPECT_EQ(p.log_rank.p, want.p);
  EXPECT_EQ(p.p_holm, want.p);  // one pair: Holm changes nothing
  // Seeded: the same rows give the same interval; the speed stream is not the rates'.
  EXPECT_EQ(summarize_benchmark(rows, 3).speed[0].interval->low, p.interval->low);
  EXPECT_NE(s.speed_bootstrap_seed, s.bootstrap_seed);
}

TEST(Benchmark, SpeedPairsAreHolmAdjusted) {
  const std::vector<std::vector<BenchmarkRow>> rows = {
      {timed(ArenaFamily::maze, 1, "random", {100, 110, 120, 130}),
       timed(ArenaFamily::maze, 1, "stasis", {500, 510, 520, 530}),
       timed(ArenaFamily::maze, 1, "levy", {105, 115, 125, 135})}};
  const BenchmarkSummary s = summarize_benchmark(rows, 1);
  ASSERT_EQ(s.speed.size(), 3u);
  std::vector<double> raw;
  for (const BenchmarkSpeedPair& p : s.speed) raw.push_back(p.log_rank.p);
  const std::vector<double> holm = holm_adjust(raw);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(s.speed[i].p_holm, holm[i]);
  EXPECT_GT(s.speed[0].log_rank.z, 0.0) << "random's events come before stasis's";
  EXPECT_DOUBLE_EQ(*s.speed[0].ratio, 110.0 / 510.0);  // KM medians: the second of four
}

// The runner (run_benchmark_arenas): each arena's results are run_experiment's on its model,
// whatever the threads; the hooks see every trial, serialised; a stop leaves results incomplete;
// an arena's exception comes out once the others have stopped.
class BenchmarkRun : public ::testing::Test {
 protected:
  BenchmarkRun() {
    for (const BenchmarkArena& a :
         benchmark_arenas(3, {ArenaFamily::paper, ArenaFamily::clutter}, 2))
      models_.push_back(std::make_unique<ForagerModel>(generate_arena(a.family, a.seed)));
    const auto drawn = benchmark_arenas(3, {ArenaFamily::paper, ArenaFamily::clutter}, 2);
    for (std::size_t k = 0; k < drawn.size(); ++k)
      arenas_.push_back({drawn[k], models_[k].get(), "arena-" + std::to_string(k), k, {}});
    config_.trials = 3;
    config_.seed = 5;
    config_.max_steps = 1500;
    config_.conditions = {named("reactive"), named("stasis+cyclic")};
  }
  std::vector<std::unique_ptr<ForagerModel>> models_;
  std::vector<BenchmarkRunArena> arenas_;
  ExperimentConfig config_;
};

TEST_F(BenchmarkRun, EachArenaIsItsExperimentAtAnyThreadCount) {
  ASSERT_EQ(arenas_.size(), 3u);
  std::vector<std::vector<long long>> expected;
  for (const BenchmarkRunArena& a : arenas_) {
    ExperimentConfig one = config_;
    one.threads = 1;
    std::vector<long long> steps;
    for (const ConditionResult& c : run_experiment(*a.model, one).conditions)
      for (const TrialResult& t : c.runs) steps.push_back(t.steps);
    expected.push_back(steps);
  }
  for (const int threads : {1, 2, 5}) {
    std::mutex seen_mutex;
    int calls = 0, concurrent = 0, most_concurrent = 0;
    BenchmarkHooks hooks;
    hooks.arena = [&](std::size_t) {
      ExperimentHooks h;
      h.on_trial = [&](std::size_t, int, const TrialResult&) {
        {
          std::lock_guard<std::mutex> hold(seen_mutex);
          most_concurrent = std::max(most_concurrent, ++concurrent);
          ++calls;
        }
        std::this_thread::sleep_for(std::chrono::microseconds(200));
        std::lock_guard<std::mutex> hold(seen_mutex);
        --concurrent;
      };
      return h;
    };
    const auto results = run_benchmark_arenas(arenas_, config_, threads, hooks);
    ASSERT_TRUE(benchmark_complete(results));
    EXPECT_EQ(calls, 3 * 2 * 3) << threads << " threads";
    EXPECT_EQ(most_concurrent, 1) << "on_trial is called serialised across arenas";
    for (std::size_t k = 0; k < results.size(); ++k) {
      std::vector<long long> steps;
      for (const ConditionResult& c : results[k].conditions)
        for (const TrialResult& t : c.runs) steps.push_back(t.steps);
      EXPECT_EQ(steps, expected[k]) << "arena " << k << ", " << threads << " threads";
    }
    const BenchmarkOutcome b = benchmark_outcome(
        arenas_, results, config_, {ArenaFamily::paper, ArenaFamily::clutter}, 2, 1.5);
    EXPECT_EQ(b.arena_files, (std::vector<std::string>{"arena-0", "arena-1", "arena-2"}));
    EXPECT_EQ(b.scenario_hashes, (std::vector<std::uint64_t>{0, 1, 2}));
    ASSERT_EQ(b.rows.size(), 3u);
    EXPECT_EQ(b.rows[1][1].condition, named("stasis+cyclic"));
    long long total = 0;
    for (const ExperimentResult& r : results) total += r.total_steps;
    EXPECT_EQ(b.total_steps, total);
    EXPECT_EQ(b.wall_seconds, 1.5);
  }
}

// A condition with a model of its own (a tuned setting) runs on it, as its own experiment: its
// results are run_experiment's of that model and that condition alone, the others' those of the
// arena's model, at any thread count; the hooks see the config's condition indices.
TEST_F(BenchmarkRun, AConditionWithAModelOfItsOwnRunsOnIt) {
  config_.max_steps = 40000;  // long enough for stasis+cyclic to find all food
  std::vector<std::unique_ptr<ForagerModel>> tuned;
  for (std::size_t k = 0; k < arenas_.size(); ++k) {
    Scenario s = models_[k]->scenario();
    s.detectors.gate.w_max = 4.0;
    tuned.push_back(std::make_unique<ForagerModel>(s));
    arenas_[k].condition_models = {nullptr, tuned.back().get()};
  }
  auto steps_of = [](const ConditionResult& c) {
    std::vector<long long> out;
    for (const TrialResult& t : c.runs) out.push_back(t.steps);
    return out;
  };
  ExperimentConfig alone = config_;
  alone.threads = 1;
  std::vector<std::vector<long long>> reactive, cyclic;
  for (std::size_t k = 0; k < arenas_.size(); ++k) {
    alone.conditions = {named("reactive")};
    reactive.push_back(steps_of(run_experiment(*models_[k], alone).conditions[0]));
    alone.conditions = {named("stasis+cyclic")};
    cyclic.push_back(steps_of(run_experiment(*tuned[k], alone).conditions[0]));
  }
  alone.conditions = {named("stasis+cyclic")};
  ASSERT_NE(steps_of(run_experiment(*models_[0], alone).conditions[0]), cyclic[0])
      << "the setting changes the paper arena's stasis+cyclic trials (else this test is void)";
  TrialResult fake;
  fake.steps = 7;
  fake.seed = trial_seed(config_.seed, named("stasis+cyclic"), 0);
  for (const int threads : {1, 3}) {
    std::mutex seen;
    std::vector<std::size_t> indices;
    BenchmarkHooks hooks;
    hooks.arena = [&](std::size_t k) {
      ExperimentHooks h;
      if (k == 2)
        h.known = [&](std::size_t ci, int t) -> std::optional<TrialResult> {
          if (ci == 1 && t == 1) return fake;
          return std::nullopt;
        };
      h.on_trial = [&](std::size_t ci, int, const TrialResult&) {
        std::lock_guard<std::mutex> hold(seen);
        indices.push_back(ci);
      };
      return h;
    };
    const auto results = run_benchmark_arenas(arenas_, config_, threads, hooks);
    ASSERT_TRUE(benchmark_complete(results));
    for (std::size_t k = 0; k < results.size(); ++k) {
      ASSERT_EQ(results[k].conditions.size(), 2u);
      EXPECT_EQ(results[k].conditions[0].condition, named("reactive"));
      EXPECT_EQ(results[k].conditions[1].condition, named("stasis+cyclic"));
      EXPECT_EQ(steps_of(results[k].conditions[0]), reactive[k]) << k << ", " << threads;
      std::vector<long long> want = cyclic[k];
      if (k == 2) want[1] = 7;  // the known trial, at the config's index 1
      EXPECT_EQ(steps_of(results[k].conditions[1]), want) << k << ", " << threads;
    }
    EXPECT_EQ(std::count(indices.begin(), indices.end(), 0u), 3 * 3);
    EXPECT_EQ(std::count(indices.begin(), indices.end(), 1u), 3 * 3 - 1);
  }
}

TEST_F(BenchmarkRun, KnownTrialsAreSkippedAndAStopLeavesItIncomplete) {
  // Arena 1's trial 0 of reactive is "known": it is not run again, and its result is the one
  // given.
  TrialResult fake;
  fake.steps = 7;
  fake.seed = trial_seed(config_.seed, named("reactive"), 0);
  int ran = 0;
  BenchmarkHooks hooks;
  hooks.arena = [&](std::size_t k) {
    ExperimentHooks h;
    if (k == 1)
      h.known = [&](std::size_t ci, int t) -> std::optional<TrialResult> {
        if (ci == 0 && t == 0) return fake;
        return std::nullopt;
      };
    h.on_trial = [&](std::size_t, int, const TrialResult&) { ++ran; };
    return h;
  };
  const auto results = run_benchmark_arenas(arenas_, config_, 2, hooks);
  EXPECT_EQ(ran, 3 * 2 * 3 - 1);
  EXPECT_EQ(results[1].conditions[0].runs[0].steps, 7);

  std::atomic<bool> stop{true};
  BenchmarkHooks stopped;
  stopped.stop = &stop;
  EXPECT_FALSE(benchmark_complete(run_benchmark_arenas(arenas_, config_, 2, stopped)));
}

TEST_F(BenchmarkRun, AnArenasExceptionStopsTheOthersAndComesOut) {
  std::atomic<bool> stop{false};
  BenchmarkHooks hooks;
  hooks.stop = &stop;
  hooks.arena = [&](std::size_t k) {
    ExperimentHooks h;
    h.on_trial = [k](std::size_t, int, const TrialResult&) {
      if (k == 0) throw std::runtime_error("journal full");
    };
    return h;
  };
  EXPECT_THROW(
      {
        try {
          run_benchmark_arenas(arenas_, config_, 1, hooks);
        } catch (const std::runtime_error& e) {
          EXPECT_STREQ(e.what(), "journal full");
          throw;
        }
      },
      std::runtime_error);
  EXPECT_TRUE(stop.load()) << "the stop flag is set for the other arenas";
}

}  // namespace
}  // namespace unstuck
