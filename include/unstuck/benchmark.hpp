// `unstuck benchmark`, its arithmetic: which arenas a benchmark draws, one row per
// (arena, condition) from that arena's experiment, and the summary over arenas (found-all rates
// with bootstrap intervals, mean ranks, the Friedman test and pairwise Wilcoxon signed-rank
// tests with Holm's correction), and the runner: every arena's experiment, arenas in parallel
// on a pool of threads, with hooks for a journal. No files, no terminal: benchmark.json and the
// journals are the I/O library's (src/app). docs/benchmark.md describes the command and its
// output.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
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
  /// progress-recovery's rungs over the row's trials (TrialResult::rungs, rung_failures,
  /// gave_up, summed); has_rungs for a row of that strategy.
  bool has_rungs = false;
  std::array<long long, 4> rungs{};
  long long rung_failures = 0;
  long long gave_up = 0;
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

/// Condition a against b on speed, over the arenas: per arena the ratio of their Kaplan–Meier
/// medians of the steps to find all food (a over b: below 1, a is faster), over the arenas where
/// both medians are defined; the median of those ratios, with a 95 % percentile bootstrap
/// interval (arenas resampled within each family among those arenas, from a stream of its
/// own); and the log-rank test stratified by arena over every arena's trials (censored at the
/// steps they ran), Holm-adjusted over all the pairs.
struct BenchmarkSpeedPair {
  Condition a, b;
  int arenas = 0;  ///< arenas where both medians are defined (the ratio's sample)
  std::optional<double> ratio;  ///< median over those arenas of median_a / median_b
  std::optional<Interval> interval;
  LogRankResult log_rank;
  double p_holm = 1.0;  ///< the log-rank p, Holm-adjusted over all the pairs
};

struct BenchmarkSummary {
  std::vector<BenchmarkConditionSummary> overall;
  std::vector<BenchmarkFamilySummary> families;  ///< in the order of the arenas' families
  /// Over every arena (the blocks), the conditions the treatments, on the found-all rates;
  /// nullopt with fewer than 2 arenas or 2 conditions.
  std::optional<FriedmanResult> friedman;
  std::vector<BenchmarkPairTest> pairs;  ///< every pair, in condition order
  std::vector<BenchmarkSpeedPair> speed;  ///< every pair, in condition order
  std::uint64_t bootstrap_seed = 0;
  std::uint64_t speed_bootstrap_seed = 0;  ///< the speed ratios' resampling stream
  int bootstrap_resamples = kBenchmarkBootstrapResamples;
};

/// The summary of rows[arena][condition] (every arena's rows in the same condition order). The
/// bootstrap resamples arenas with replacement within each family (the design fixes how many
/// arenas each family has), the same resampled arenas for every condition, from a stream
/// seeded by derive_seed(seed, a slot of its own, 0): the same rows give the same summary.
BenchmarkSummary summarize_benchmark(const std::vector<std::vector<BenchmarkRow>>& rows,
                                     std::uint64_t seed);

/// A finished benchmark, as its outputs record it.
struct BenchmarkOutcome {
  std::uint64_t seed = 1;
  std::vector<ArenaFamily> families;
  int arenas_per_family = 0;
  int trials = 0;
  long long max_steps = 0;
  std::vector<Condition> conditions;
  Starts starts = Starts::shared;  ///< where each trial's start pose comes from (config.starts)
  std::vector<BenchmarkArena> arenas;
  std::vector<std::string> arena_files;         ///< per arena, relative to the output directory
  std::vector<std::uint64_t> scenario_hashes;   ///< per arena, scenario_hash of its scenario
  std::vector<std::vector<BenchmarkRow>> rows;  ///< [arena][condition]
  /// Per condition, the settings (KEY=VALUE) its trials ran with on top of each arena's
  /// scenario file, as `reproduce --scenario FILE --set` applies them; empty: none (or, from
  /// benchmark_outcome, unknown to the core: the front end fills it in).
  std::vector<std::vector<std::string>> condition_settings;
  BenchmarkSummary summary;
  long long total_steps = 0;
  double wall_seconds = 0.0;  ///< of the session that finished the benchmark
};

/// One arena of a benchmark, ready to run: the model its trials run on, and what the outputs
/// call it.
struct BenchmarkRunArena {
  BenchmarkArena arena;
  const ForagerModel* model = nullptr;  ///< outlives the run
  std::string file;                     ///< its scenario file, relative to the output directory
  std::uint64_t scenario_hash = 0;      ///< scenario_hash of the scenario its model runs
  /// Per condition of the config (by index), the model its trials run on where it is not
  /// `model` (a condition with settings of its own: the arena's scenario with them applied);
  /// empty, or null entries, for `model`. Conditions on one model run as one experiment.
  std::vector<const ForagerModel*> condition_models;
  const ForagerModel& model_of(std::size_t condition) const {
    return condition < condition_models.size() && condition_models[condition] != nullptr
               ? *condition_models[condition]
               : *model;
  }
};

/// What a benchmark run calls back.
struct BenchmarkHooks {
  /// The hooks of arena k's experiment (known trials, on_trial; their stop is ignored). Every
  /// on_trial of every arena is called serialised: one at a time, whichever thread runs it.
  std::function<ExperimentHooks(std::size_t arena)> arena;
  /// Checked between trials and inside long ones: set it to stop every arena early. The run
  /// sets it too when an arena's experiment throws, so that the others stop.
  std::atomic<bool>* stop = nullptr;
};

/// Runs every arena's experiment: `config`'s trials, seed, step limit, lanes and conditions on
/// each arena's model (a condition with a model of its own, BenchmarkRunArena::condition_models,
/// on that one: the conditions of each model run as one experiment of theirs, and the arena's
/// result gathers them in the config's condition order), from its first arena on. The
/// experiments run in parallel, one per worker, `threads` workers (0: every hardware thread);
/// with fewer experiments than workers, each gets the spare threads (config.threads is
/// ignored). The hooks of arena k see condition indices of the config, whichever experiment
/// runs the condition. Which thread runs a trial
/// changes none of its bits. Returns each arena's result, `complete` false where a stop came
/// first (an arena not started then has no conditions). Rethrows the first exception an arena's
/// experiment threw, once every worker has stopped.
std::vector<ExperimentResult> run_benchmark_arenas(const std::vector<BenchmarkRunArena>& arenas,
                                                   const ExperimentConfig& config, int threads,
                                                   const BenchmarkHooks& hooks = {});

/// Whether every arena's experiment finished every trial.
bool benchmark_complete(const std::vector<ExperimentResult>& results);

/// The outcome of a complete run (run_benchmark_arenas with every result complete): the rows,
/// their summary (summarize_benchmark) and the steps, with `wall_seconds` as given.
BenchmarkOutcome benchmark_outcome(const std::vector<BenchmarkRunArena>& arenas,
                                   const std::vector<ExperimentResult>& results,
                                   const ExperimentConfig& config,
                                   const std::vector<ArenaFamily>& families, int arenas_per_family,
                                   double wall_seconds);

}  // namespace unstuck
