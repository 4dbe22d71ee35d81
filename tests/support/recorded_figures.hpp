// Recorded trials for the figure tests: the renderer draws records and never simulates, so the
// tests run the trials again themselves, as the CLI's figures phase does (src/cli/figures.cpp).
#pragma once

#include <algorithm>
#include <cstddef>
#include <functional>
#include <vector>

#include "figure_set.hpp"
#include "path_record.hpp"
#include "unstuck/experiment.hpp"
#include "unstuck/trial.hpp"

namespace unstuck::render::testing {

/// A trial of `condition` from `state`, recorded at every step.
inline PathRecord record_trial(const ForagerModel& model, Condition condition, ForagerState state,
                               long long max_steps) {
  PathRecorder recorder(model, state);
  run_trial(model, condition, state, max_steps, recorder);
  return recorder.take();
}

/// experiment_figure_trials(result)[i], `trials` holding them, run again and prepared to draw.
inline RecordedFigureTrial recorded_figure_trial(const ForagerModel& model,
                                                 const ExperimentResult& result,
                                                 const std::vector<FigureTrial>& trials,
                                                 std::size_t i) {
  const FigureTrial& t = trials.at(i);
  return prepare_figure_trial(
      model, t,
      record_trial(model, t.condition,
                   make_trial_state(model, t.experiment_seed, t.condition, t.trial, t.starts),
                   result.config.max_steps));
}

/// for_each_experiment_figure with each figure trial run again when its figure needs it.
inline void for_each_recorded_figure(const ForagerModel& model, const ExperimentResult& result,
                                     const std::function<void(const FigureSpec&)>& emit) {
  const std::vector<FigureTrial> trials = experiment_figure_trials(result);
  for_each_experiment_figure(model, result, emit, [&](std::size_t i) {
    return recorded_figure_trial(model, result, trials, i);
  });
}

}  // namespace unstuck::render::testing
