// The figures of an experiment (what `unstuck reproduce` draws), and the path figure of one
// trial: which trial stands for a condition, its captions, and its drawing functions.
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

/// Runs a trial of `condition` from `state` (e.g. make_trial_state's: trials are
/// deterministic), recording every step; `expected_steps` (its known length, if any) sizes the
/// record up front.
PathRecord record_trial(const ForagerModel& model, Condition condition, ForagerState state,
                        long long max_steps, long long expected_steps = 0);

/// The path figure of a recorded trial.
FigureSpec path_figure(const ForagerModel& model, const PathRecord& record, std::string id,
                       std::string title, std::string caption);
/// The path figure of a prepared path (prepare_path_drawing on arena_frame of the scenario).
FigureSpec path_figure(const ForagerModel& model, const PathDrawing& path, std::string id,
                       std::string title, std::string caption);

/// A caption for a recorded trial's outcome: steps, patches eaten, failure.
std::string outcome_text(const PathRecord& record, const TrialResult& result,
                         long long max_steps);

/// A trial that the experiment's figures draw, run again from its seed.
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

/// Records `trial` again and prepares its path. Touches no Cairo state (it measures and draws
/// nothing), so it may run on any thread.
RecordedFigureTrial record_figure_trial(const ForagerModel& model, const FigureTrial& trial,
                                        long long max_steps);

/// Supplies experiment_figure_trials(result)[i] recorded; called once for each i, in order.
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

/// The same, recording each trial when its figure needs it (record_figure_trial), so memory
/// stays at one trial's record.
void for_each_experiment_figure(const ForagerModel& model, const ExperimentResult& result,
                                const std::function<void(const FigureSpec&)>& emit);

}  // namespace unstuck::render
