// The paper's experiment: conditions × trials in parallel, summarised as Table 1 with Welch
// t-tests. Each trial's stream is seeded from (seed, condition, trial), and so is its start pose
// unless the conditions share starts (Starts::shared: from (seed, trial)); so results do not
// depend on thread count or execution order.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string_view>
#include <vector>

#include "unstuck/forager.hpp"
#include "unstuck/stats.hpp"
#include "unstuck/trial.hpp"

namespace unstuck {

/// Where a trial's start pose comes from.
enum class Starts {
  /// From the trial's own seed (experiment seed, condition, trial), the default: each condition
  /// draws its own sample of starts, independent of the others'.
  independent,
  /// From (experiment seed, trial): trial k of every condition starts from the same pose
  /// (common random numbers), so that a difference between two conditions' means is not partly
  /// a difference between their samples of starts, and trials can be compared pair by pair.
  shared,
};
std::string_view starts_name(Starts s);                    ///< "shared" or "independent"
std::optional<Starts> parse_starts(std::string_view name);  ///< inverse of starts_name

struct ExperimentConfig {
  int trials = 100;                 ///< per condition, >= 1
  std::uint64_t seed = 1;           ///< experiment seed
  int threads = 0;                  ///< worker threads; 0 = all hardware threads
  long long max_steps = 1'000'000;  ///< step limit per trial, >= 1
  std::vector<Condition> conditions = paper_conditions();  ///< the paper's rows by default
  /// Trials each worker steps at once, in ForagerBatch SIMD lanes: 0 for the widest batch the
  /// CPU and model support, 8 or 4 for at most that many, 1 for one trial at a time (see
  /// batch_width). The results are the same whatever the lanes.
  int lanes = 0;
  Starts starts = Starts::independent;  ///< where each trial's start pose comes from
  void validate() const;
};

struct ConditionResult {
  Condition condition;
  std::vector<TrialResult> runs;  ///< indexed by trial
  int found_all = 0;
  Summary steps;  ///< over the trials that found all food
};

struct Comparison {
  Condition a, b;
  std::optional<WelchResult> test;  ///< nullopt if either side has < 2 successes
};

struct ExperimentResult {
  ExperimentConfig config;
  std::vector<ConditionResult> conditions;
  std::vector<Comparison> comparisons;  ///< every pair, in condition order
  long long total_steps = 0;      ///< steps of every trial, including those hooks.known gave
  long long simulated_steps = 0;  ///< steps of the trials this call ran (not hooks.known's)
  double wall_seconds = 0.0;      ///< of this call
  bool complete = true;  ///< false if stopped early; unfinished runs have steps == 0
};

/// The trials a worker steps at once for ExperimentConfig::lanes = `lanes` on this CPU: the
/// widest ForagerBatch width (8, then 4) that is at most `lanes` (any, for 0) and supports the
/// model, else 1.
int batch_width(int lanes, const ForagerModel& model);

/// Seed of trial `trial` of condition `c` in an experiment with seed `seed`: the seed of the
/// trial's own stream (and, with Starts::independent, of its start pose), from the condition's
/// stream slot (ConditionDef::stream).
std::uint64_t trial_seed(std::uint64_t seed, Condition c, int trial);
/// Seed of the stream that draws trial `trial`'s start pose under Starts::shared.
std::uint64_t start_seed(std::uint64_t seed, int trial);
/// Seed of the stream that draws the start pose of trial `trial` of condition `c`.
std::uint64_t start_seed(std::uint64_t seed, Condition c, int trial, Starts starts);

/// Throws InvalidInput if one of `conditions` cannot run on `model`: a condition gated by the
/// recurrence detector where its lag reaches past the ring's memory at the model's dt
/// (ForagerModel::require_recurrence). run_experiment checks it; a front end calls it before it
/// writes anything.
void check_conditions(const ForagerModel& model, std::span<const Condition> conditions);

/// The initial state of trial `trial` of condition `c` in an experiment with seed `seed`:
/// what run_experiment starts that trial from, and `unstuck run --seed --trial` too.
ForagerState make_trial_state(const ForagerModel& model, std::uint64_t seed, Condition c,
                              int trial, Starts starts);

/// Fills per-condition summaries and comparisons from runs.
void summarize_experiment(ExperimentResult& result);

/// Hooks into a running experiment (all optional).
struct ExperimentHooks {
  /// Trials already done (e.g. from a journal) and skipped: (condition index, trial) -> result.
  std::function<std::optional<TrialResult>(std::size_t, int)> known;
  /// Called (serialised) after each trial finishes with (condition index, trial, result).
  std::function<void(std::size_t, int, const TrialResult&)> on_trial;
  /// Checked between trials and every 4,096 steps inside one; set it to stop early. A trial
  /// stopped inside is not reported to on_trial and its result stays unfinished.
  const std::atomic<bool>* stop = nullptr;
};

ExperimentResult run_experiment(const ForagerModel& model, const ExperimentConfig& config,
                                const ExperimentHooks& hooks = {});

}  // namespace unstuck
