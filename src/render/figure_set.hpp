// The figures of an experiment (what `unstuck reproduce` draws), and the path figure of one
// trial: which trial stands for a condition, its captions, and its drawing functions. The
// figures draw recorded trials: the caller runs them again (src/cli/figures.hpp records them)
// and hands the records over; nothing here simulates.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "arena_figure.hpp"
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

/// The path figure of a recorded trial.
FigureSpec path_figure(const ForagerModel& model, const PathRecord& record, std::string id,
                       std::string title, std::string caption);
/// The path figure of a prepared path (prepare_path_drawing on arena_frame of the scenario).
FigureSpec path_figure(const ForagerModel& model, const PathDrawing& path, std::string id,
                       std::string title, std::string caption);

/// A caption for a recorded trial's outcome: steps, patches eaten, failure.
std::string outcome_text(const PathRecord& record, const TrialResult& result,
                         long long max_steps);

/// A trial that the experiment's figures draw, to be run again from its seed by the caller.
struct FigureTrial {
  Condition condition;
  int trial = 0;
  std::uint64_t experiment_seed = 0;  ///< with `starts`, what make_trial_state needs
  Starts starts = Starts::independent;
  long long steps = 0;    ///< its steps in the experiment: its record has steps + 1 samples
  bool timeline = false;  ///< drawn against time too (timeline-<name>), not only its path
};

/// The trials for_each_experiment_figure draws, in the order it needs them.
std::vector<FigureTrial> experiment_figure_trials(const ExperimentResult& result);

/// A figure trial recorded and ready to draw: its path prepared for the path figure, and its
/// record, whose samples are kept only if `timeline` (they are what takes memory).
struct RecordedFigureTrial {
  PathRecord record;
  PathDrawing path;
};

/// The record of `trial` (its steps from make_trial_state, as the caller ran it again) made
/// ready to draw: its path prepared, and its samples dropped unless trial.timeline. Touches no
/// Cairo state (it measures and draws nothing), so it may run on any thread.
RecordedFigureTrial prepare_figure_trial(const ForagerModel& model, const FigureTrial& trial,
                                         PathRecord record);

/// Supplies experiment_figure_trials(result)[i] recorded (prepare_figure_trial of its record);
/// called once for each i, in order.
using FigureTrialSource = std::function<RecordedFigureTrial(std::size_t i)>;

/// Calls emit for each figure of the experiment in turn: arena, a path per condition run (and,
/// where the typical trial found all food but some trials did not, path-<name>-failure of the
/// first that failed), timeline-<name> after the path of a condition whose row sets timeline,
/// times. Recorded trials come from `trials` as their figures need them and live only while
/// those are emitted. All measuring of text (layouts) happens here, on the calling thread,
/// before each emit.
void for_each_experiment_figure(const ForagerModel& model, const ExperimentResult& result,
                                const std::function<void(const FigureSpec&)>& emit,
                                const FigureTrialSource& trials);

}  // namespace unstuck::render
