// Runs the installed simulation: a short stasis+cyclic trial of the paper scenario alone, and
// the same trial inside a two-thread experiment (where it may run in a SIMD lane). The two must
// agree bit for bit, as they do in the build tree. Exit status 0 if they do, 1 otherwise.
#include <cstdio>
#include <optional>

#include "unstuck/conditions.hpp"
#include "unstuck/experiment.hpp"
#include "unstuck/forager.hpp"
#include "unstuck/trial.hpp"

int main() {
  using namespace unstuck;
  const ForagerModel model(paper_scenario());
  const std::optional<Condition> found = parse_condition("stasis+cyclic");
  if (!found) {
    std::printf("FAILED: no condition named stasis+cyclic\n");
    return 1;
  }
  const Condition c = *found;
  const long long max_steps = 20'000;

  ExperimentConfig config;
  config.trials = 8;
  config.seed = 3;
  config.threads = 2;
  config.max_steps = max_steps;
  config.conditions = {c};
  const ExperimentResult experiment = run_experiment(model, config);

  int failures = 0;
  for (int trial = 0; trial < config.trials; ++trial) {
    const TrialResult alone = run_trial(model, c, trial_seed(config.seed, c, trial), max_steps);
    const TrialResult& in_experiment = experiment.conditions[0].runs[trial];
    const bool same = alone == in_experiment;
    const bool sane = alone.steps >= 1 && alone.steps <= max_steps && alone.patches_eaten >= 0;
    if (!same || !sane) ++failures;
    std::printf("trial %d: %lld steps, %d patches eaten, %s%s\n", trial, alone.steps,
                alone.patches_eaten,
                same ? "the same in the experiment" : "DIFFERS in the experiment",
                sane ? "" : ", OUT OF RANGE");
  }
  std::printf("%s\n", failures == 0 ? "ok" : "FAILED");
  return failures == 0 ? 0 : 1;
}
