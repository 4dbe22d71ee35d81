// An experiment's settings as a user gives them (names, not enum values), for every front end:
// `unstuck reproduce`, `benchmark` and `evaluate` (their flags) and unstuck.reproduce(),
// benchmark() and evaluate() in Python (their keywords). One builder each turns them into the
// core's ExperimentConfig or EvaluateConfig, with the same checks and the same messages
// everywhere.
#pragma once

#include <cstdint>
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
  int trials = 10;  ///< per condition
  std::uint64_t seed = 1;
  int threads = 0;  ///< 0: all hardware threads
  long long max_steps = 20000;
  long long window = 1000;              ///< the labels' window [steps]
  std::vector<std::string> conditions;  ///< names; empty: the paper's (paper_conditions)
};

/// The EvaluateConfig of `settings`: the window at least 2 steps, the step limit at least the
/// window, the conditions known. `prefix` as for experiment_config ("--": --window, --max-steps,
/// --conditions; "": window, max_steps, conditions). Throws InvalidInput.
EvaluateConfig evaluate_config(const EvaluationSettings& settings, const std::string& prefix);

}  // namespace unstuck
