// An experiment's settings as a user gives them (names, not enum values), for every front end:
// `unstuck reproduce`, `benchmark` and `evaluate` (their flags) and unstuck.reproduce(),
// benchmark() and evaluate() in Python (their keywords). One builder each turns them into the
// core's ExperimentConfig or EvaluateConfig, with the same checks and the same messages
// everywhere.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "unstuck/conditions.hpp"
#include "unstuck/evaluation.hpp"
#include "unstuck/experiment.hpp"

namespace unstuck {

struct ExperimentOptions {
  int trials = 100;
  std::uint64_t seed = 1;
  int threads = 0;  ///< 0: all hardware threads
  int lanes = 0;    ///< ExperimentConfig::lanes: 0 (widest), 8, 4 or 1; the same results
  long long max_steps = 1'000'000;
  std::vector<std::string> conditions;  ///< names of the condition table; empty: the default
  std::string starts = "independent";   ///< "independent" or "shared"
};

/// The condition of the table named `name`; InvalidInput naming `what` (a flag, "--conditions",
/// or an argument, "conditions") and the choices if there is none.
Condition condition_or_throw(const std::string& name, const std::string& what);

/// The start mode named `name`; InvalidInput naming `what` if it is neither independent nor
/// shared.
Starts starts_or_throw(const std::string& name, const std::string& what);

/// The ExperimentConfig of `options`, checked (ExperimentConfig::validate). An empty condition
/// list gives `default_conditions`. `prefix` goes before the names of options.conditions and
/// options.starts in a message: "--" for the command line's flags, "" for Python's keywords.
/// Throws InvalidInput.
ExperimentConfig experiment_config(const ExperimentOptions& options,
                                   const std::vector<Condition>& default_conditions,
                                   const std::string& prefix);

/// `unstuck evaluate`'s settings (include/unstuck/evaluation.hpp).
struct EvaluationSettings {
  int trials = 8;  ///< per agent and arena
  std::uint64_t seed = 1;
  int threads = 0;  ///< 0: all hardware threads
  long long max_steps = 50000;
  std::vector<std::string> conditions;  ///< agent names; empty: observer_agents()
  std::vector<std::string> families = {"paper", "box-canyon", "maze", "clutter", "rooms"};
  int arenas = 10;  ///< per generated family (the paper family gives one: the base's own arena)
  std::vector<double> horizons = {60.0, 300.0, 1000.0};  ///< [s]
  int bootstrap = 1000;
};

/// An evaluation ready to run: its configuration and the arenas' models it points to.
struct PreparedEvaluation {
  EvaluateConfig config;
  std::vector<std::unique_ptr<const ForagerModel>> models;
};

/// The evaluation of `settings` on arenas drawn from `base` (the paper family is `base`'s own
/// arena; the others generate_arena(family, benchmark_arena_seed(seed, family, i), base), the
/// benchmark's arenas): the agents known and each once, the families known and each once, at
/// least one arena, the horizons ascending and at least a step, the step limit at least twice
/// the longest horizon. `prefix` as for experiment_config ("--": --max-steps, --conditions,
/// ...; "": max_steps, conditions, ...); `settings_name` names the settings base was made with
/// ("--set", "settings"), for an arena its settings keep the families from drawing. Throws
/// InvalidInput.
PreparedEvaluation prepare_evaluation(const EvaluationSettings& settings, const Scenario& base,
                                      const std::string& prefix,
                                      const std::string& settings_name = {});

}  // namespace unstuck
