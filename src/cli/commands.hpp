// The unstuck subcommands. Each returns the process exit status; bad input throws
// InvalidInput, which main() reports and turns into exit status 2.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "benchmark_setup.hpp"
#include "experiment_options.hpp"
#include "unstuck/conditions.hpp"

namespace unstuck::cli {

struct ReproduceOptions {
  int trials = 100;
  std::uint64_t seed = 1;
  int threads = 0;
  int lanes = 0;  ///< ExperimentConfig::lanes: 0 (widest), 8, 4 or 1; the same results
  long long max_steps = 1'000'000;
  std::string scenario;  ///< empty: the built-in paper scenario
  std::vector<std::string> settings;  ///< --set KEY=VALUE, applied on top of the scenario
  std::string out = "results";
  std::vector<std::string> conditions;  ///< empty: the rows with a paper row (paper_conditions)
  std::string starts = "independent";  ///< ExperimentConfig::starts: "independent" or "shared"
  std::string command_line;
  std::string resume;                    ///< --resume DIR: finish the run journaled there
  std::vector<std::string> given_flags;  ///< flags given on the command line, e.g. "--seed"
};
int reproduce(const ReproduceOptions& options);

struct RunOptions {
  std::string condition;
  std::uint64_t seed = 1;
  int trial = 0;
  std::string starts = "independent";  ///< as reproduce's, so that --seed --trial name its trial
  std::string scenario;
  std::vector<std::string> settings;  ///< --set KEY=VALUE, applied on top of the scenario
  long long max_steps = 1'000'000;
  std::string trace;
  std::string figure;  ///< draw the path to this .svg or .png
};
int run(const RunOptions& options);

struct DetectOptions {
  std::string input;
  std::string output;  ///< empty: stdout
  std::vector<std::string> sensors;
  std::string reward = "reward";
  std::optional<double> dt, k1, k2, tau_s, alpha_tau, k3, k4, window, w_max, tau_sigma, lambda;
  std::string cycle_detector = "interval";  ///< "interval" or "recurrence"
  std::optional<long long> recurrence_slots, recurrence_stride;
  std::optional<double> recurrence_lag, recurrence_tolerance, recurrence_excursion,
      recurrence_growth, recurrence_decay;
  std::string fit;                        ///< --fit NORMAL.csv: fit the detectors to it first
  std::optional<double> detection_time;   ///< --detection-time [s], required with --fit
  double false_alarm_rate = 0.01;         ///< --false-alarm-rate: the fit's budget
  std::string write_detectors;            ///< --write-detectors FILE: the fitted TOML tables
};
int detect(const DetectOptions& options);

struct ScenarioOptions {
  std::string write;
  std::string check;
  std::vector<std::string> settings;  ///< --set KEY=VALUE, applied to what --write writes
};
int scenario(const ScenarioOptions& options);

struct ConditionsOptions {
  bool json = false;  ///< the table as JSON (conditions_to_json) instead of text
};
/// Prints the condition table: what each condition does, its seed slot and the paper's row.
int conditions(const ConditionsOptions& options);
struct ArenaOptions {
  std::string family;  ///< an ArenaFamily's name
  std::uint64_t seed = 1;
  std::string write;
};
/// Writes the scenario of a generated arena (include/unstuck/arena_families.hpp).
int arena(const ArenaOptions& options);

struct EvaluateOptions {
  EvaluationSettings settings;       ///< trials, seed, threads, steps, agents, arenas, horizons
  std::string scenario;              ///< empty: the built-in paper scenario (the arenas' base)
  std::vector<std::string> set;      ///< --set KEY=VALUE
  std::string out = "evaluation";
  std::string command_line;
};
/// Scores every detector on outcome-labelled traces (include/unstuck/evaluation.hpp,
/// docs/detectors.md): writes DIR/detectors.json, DIR/evaluate.html and DIR/evaluate.png, and
/// prints the table at the default thresholds.
int evaluate(const EvaluateOptions& options);
struct BenchmarkOptions {
  /// --families, --arenas, --trials, --max-steps, --seed, --conditions, --lanes, --set,
  /// --settings and --starts, as unstuck.benchmark()'s keywords give them too.
  BenchmarkSettings settings;
  int threads = 0;
  bool failures = false;  ///< --failures: why trials failed, from their traces (failures.json)
  std::string out = "benchmark";
  std::string resume;  ///< --resume DIR: finish the benchmark journaled there
  std::string command_line;
  std::vector<std::string> given_flags;  ///< flags given on the command line, e.g. "--seed"
};
/// Runs every condition on arenas drawn from families (src/cli/benchmark.cpp, docs/benchmark.md).
int benchmark(const BenchmarkOptions& options);

}  // namespace unstuck::cli
