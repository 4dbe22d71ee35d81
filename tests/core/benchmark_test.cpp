// The benchmark's arithmetic (include/unstuck/benchmark.hpp): which arenas it draws, a row from
// a condition's trials, and the summary over arenas, on hand-built results.
#include "unstuck/benchmark.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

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

}  // namespace
}  // namespace unstuck
