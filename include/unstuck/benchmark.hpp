// `unstuck benchmark`, its arithmetic: which arenas a benchmark draws, one row per
// (arena, condition) from that arena's experiment, and the summary over arenas (found-all rates
// with bootstrap intervals, mean ranks, the Friedman test and pairwise Wilcoxon signed-rank
// tests with Holm's correction). Pure: no files, no terminal. docs/benchmark.md describes the
// command and its output.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "unstuck/arena_families.hpp"
#include "unstuck/conditions.hpp"
#include "unstuck/experiment.hpp"
#include "unstuck/stats.hpp"

namespace unstuck {

/// One arena of a benchmark: its family and the seed `unstuck arena --family --seed` takes.
struct BenchmarkArena {
  ArenaFamily family = ArenaFamily::paper;
  std::uint64_t seed = 0;
  friend bool operator==(const BenchmarkArena&, const BenchmarkArena&) = default;
};

/// The seed of arena `index` of `family` in a benchmark of seed `seed`: derive_seed(seed, a
/// slot of the family's own, index), so that a family's arenas do not depend on which other
/// families run, nor on how many arenas.
std::uint64_t benchmark_arena_seed(std::uint64_t seed, ArenaFamily family, int index);

/// The arenas of a benchmark, family by family in the order given, `per_family` of each; the
/// paper family, whose seed is ignored, gives one arena (seed 0), since its copies would run the
/// same trials.
std::vector<BenchmarkArena> benchmark_arenas(std::uint64_t seed,
                                             const std::vector<ArenaFamily>& families,
                                             int per_family);

/// One (arena, condition): what its trials give.
struct BenchmarkRow {
  BenchmarkArena arena;
  Condition condition;
  int trials = 0;
  int found_all = 0;
  std::optional<double> mean_steps;    ///< over the trials that found all food
  std::optional<double> median_steps;  ///< Kaplan–Meier, not finding all food censored
  double patches_eaten_mean = 0.0;
  /// Trials a numerical fault ended (a non-finite state: failure "numerical"), counted apart
  /// so that a diverging scenario is not read as one where the agent only failed to find food.
  int numerical = 0;
  /// Per trial, the steps to find all food (event) or the steps it ran without (censored): the
  /// sample of the Kaplan–Meier estimate, pooled over a family's arenas by the survival figure.
  std::vector<SurvivalObservation> times;
  double found_all_rate() const {
    return trials > 0 ? static_cast<double>(found_all) / trials : 0.0;
  }
};

/// The row of one condition's trials. A trial that did not find all food is censored at the
/// steps it ran (the step limit, or the step a numerical fault ended it).
BenchmarkRow benchmark_row(const BenchmarkArena& arena, const ConditionResult& result);

/// Bootstrap resamples of the summary's intervals.
inline constexpr int kBenchmarkBootstrapResamples = 2000;

/// One condition summarised over a set of arenas.
struct BenchmarkConditionSummary {
  Condition condition;
  int arenas = 0;
  double found_all_rate = 0.0;  ///< the mean of its rows' found_all / trials
  Interval interval;            ///< 95 % percentile bootstrap over the arenas
  double mean_rank = 0.0;       ///< per arena, rank 1 = the highest found-all rate (ties: midranks)
};

struct BenchmarkFamilySummary {
  ArenaFamily family = ArenaFamily::paper;
  std::vector<BenchmarkConditionSummary> conditions;
};

/// Condition a against b over the arenas: the signed-rank test on their found-all rates.
struct BenchmarkPairTest {
  Condition a, b;
  WilcoxonResult test;
  double p_holm = 1.0;  ///< Holm-adjusted over all the pairs
};

struct BenchmarkSummary {
  std::vector<BenchmarkConditionSummary> overall;
  std::vector<BenchmarkFamilySummary> families;  ///< in the order of the arenas' families
  /// Over every arena (the blocks), the conditions the treatments, on the found-all rates;
  /// nullopt with fewer than 2 arenas or 2 conditions.
  std::optional<FriedmanResult> friedman;
  std::vector<BenchmarkPairTest> pairs;  ///< every pair, in condition order
  std::uint64_t bootstrap_seed = 0;
  int bootstrap_resamples = kBenchmarkBootstrapResamples;
};

/// The summary of rows[arena][condition] (every arena's rows in the same condition order). The
/// bootstrap resamples arenas with replacement within each family (the design fixes how many
/// arenas each family has), the same resampled arenas for every condition, from a stream
/// seeded by derive_seed(seed, a slot of its own, 0): the same rows give the same summary.
BenchmarkSummary summarize_benchmark(const std::vector<std::vector<BenchmarkRow>>& rows,
                                     std::uint64_t seed);

}  // namespace unstuck
