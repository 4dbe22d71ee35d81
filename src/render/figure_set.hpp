// The figures of an experiment (what `unstuck reproduce` draws), and the path figure of one
// trial: which trial stands for a condition, its captions, and its drawing functions.
#pragma once

#include <functional>
#include <string>

#include "figure.hpp"
#include "path_record.hpp"
#include "unstuck/experiment.hpp"

namespace unstuck::render {

struct FigureSpec {
  std::string id;       ///< file stem, e.g. "path-stasis+cyclic"
  std::string title;
  std::string caption;  ///< plain text, also drawn in the figure
  double width = 0, height = 0;  ///< [pt]
  DrawFn draw;
};

/// The trial that stands for a condition. If at least half its trials found all food: the one
/// whose steps are the median of those (the lower one for an even count; ties to the lowest
/// trial index). Otherwise a failure is typical: the lowest-index trial of the most common
/// failure class (ties to the class seen first).
int typical_trial(const ConditionResult& result);

/// Runs trial `trial` of `condition` again from its seed (trials are deterministic), recording
/// every step.
PathRecord record_trial(const ForagerModel& model, Condition condition, std::uint64_t seed,
                        long long max_steps);

/// The path figure of a recorded trial.
FigureSpec path_figure(const ForagerModel& model, const PathRecord& record, std::string id,
                       std::string title, std::string caption);

/// A caption for a recorded trial's outcome: steps, patches eaten, failure.
std::string outcome_text(const PathRecord& record, const TrialResult& result,
                         long long max_steps);

/// Calls emit for each figure of the experiment in turn: arena, a path per condition run (and,
/// where the typical trial found all food but some trials did not, path-<name>-failure of the
/// first that failed), timeline-stasis+cyclic (if that condition was run), times. Recorded trials live only while
/// their figures are emitted, so memory stays at one trial's record.
void for_each_experiment_figure(const ForagerModel& model, const ExperimentResult& result,
                                const std::function<void(const FigureSpec&)>& emit);

}  // namespace unstuck::render
