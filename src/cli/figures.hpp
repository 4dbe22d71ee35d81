// Figure output of the CLI: the figures and report.html of `unstuck reproduce`, the path
// figure of `unstuck run --figure`, and `unstuck render TRACE.csv --figure FILE`.
#pragma once

#include <cstdint>
#include <filesystem>
#include <ostream>
#include <string>

#include "figure_set.hpp"
#include "path_record.hpp"
#include "replay.hpp"
#include "unstuck/experiment.hpp"

namespace unstuck::cli {

/// A trial run once and recorded twice: its path at every step, for a figure, and its replay.
struct RecordedPathAndReplay {
  render::PathRecord path;
  render::ReplayTrial replay;
};

/// Runs trial `trial` of `condition` from make_trial_state(model, seed, condition, trial,
/// starts) (trials are deterministic) and records both; `flags` go into the replay's
/// `unstuck run` command (render::record_replay), and `expected_steps` (the trial's known
/// length) sizes the path's record up front. Touches no Cairo state, so it may run on any
/// thread.
RecordedPathAndReplay record_path_and_replay(const ForagerModel& model, Condition condition,
                                             std::uint64_t seed, int trial, Starts starts,
                                             long long max_steps, const std::string& flags,
                                             long long expected_steps);

/// Writes out/figures/<id>.svg and .png for every figure of the experiment, the drawn trials'
/// replays out/replays/<id>.html, and out/report.html (all atomically, in the figures' order);
/// prints what it wrote. `threads` worker threads (0: one per core; 1: none, all on the calling
/// thread) re-run the drawn trials, each once for its figure and its replay, make the replay
/// pages and encode the PNGs while the calling thread draws; the files are the same for any
/// count.
void write_figures_and_report(const ForagerModel& model, const ExperimentResult& result,
                              const std::filesystem::path& out, const std::string& command_line,
                              const std::string& scenario_label, int threads = 1);

/// Throws InvalidInput naming `flag` unless path ends in .svg or .png.
void check_figure_path(const std::string& path, const std::string& flag);

/// Runs trial `trial` of `condition` (experiment seed `seed`, start poses `starts`) again,
/// recording it, and draws its path to `path` (.svg or .png); says so on `report`.
void write_trial_figure(const ForagerModel& model, Condition condition, std::uint64_t seed,
                        int trial, Starts starts, long long max_steps, const std::string& path,
                        std::ostream& report);

struct RenderOptions {
  std::string trace;     ///< CSV written by `unstuck run --trace`
  std::string figure;    ///< output, .svg or .png
  std::string scenario;  ///< the scenario the trace was recorded in; empty: built-in
  std::string timeline;  ///< optional: also draw its detectors, gate and sensors against time
};
int render_trace(const RenderOptions& options);

}  // namespace unstuck::cli
