// `unstuck view`: an animated replay of recorded trials as one self-contained HTML page
// (src/render/replay.hpp, docs/viewer.md).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "figure_set.hpp"
#include "replay.hpp"
#include "report.hpp"
#include "unstuck/experiment.hpp"

namespace unstuck::cli {

struct ViewOptions {
  std::string trace;                 ///< a trace CSV of `unstuck run --trace`, or ""
  std::string condition;             ///< --condition NAME, or ""
  std::vector<std::string> compare;  ///< --compare A,B,...: several side by side
  std::uint64_t seed = 1;
  int trial = 0;
  std::string starts;  ///< "" : independent, shared with --compare
  std::string scenario;
  std::vector<std::string> settings;  ///< --set KEY=VALUE
  long long max_steps = 1'000'000;
  std::string out;    ///< FILE.html
  bool live = false;  ///< --live: the simulation in the page (render/live_page.hpp)
  std::string command_line;
  std::vector<std::string> given_flags;  ///< flags given, to refuse those a trace ignores
};
/// A word as a shell reads it back: itself if plain, else single-quoted.
std::string shell_quote(const std::string& word);

/// Records the trials (or reads the trace), writes the page atomically, prints where. Bad input
/// throws InvalidInput before anything is written.
int view(const ViewOptions& options);

/// Writes the replay page of one recorded trial to `path` (atomically, its directory made),
/// `command` shown as the one that made it.
void write_replay_page(const ForagerModel& model, render::ReplayTrial trial,
                       const std::string& scenario_label, const std::string& command,
                       const std::filesystem::path& path);

/// The replay page of one recorded trial as HTML, `command` shown as the one that made it.
std::string replay_page_html(const ForagerModel& model, render::ReplayTrial trial,
                             const std::string& scenario_label, const std::string& command);

/// The replay of a trial an experiment's figures draw (render::experiment_figure_trials): the
/// trial, its figure's id, its page (replays/<id>.html, under the output directory) and the
/// command that makes the page again, run from there.
struct ExperimentReplay {
  render::FigureTrial trial;
  std::string id, page, command;
};

/// The replays of the trials an experiment's figures draw, in their order; `flags`
/// (" --scenario scenario.toml") go into their commands.
std::vector<ExperimentReplay> experiment_replays(const ExperimentResult& result,
                                                 const std::string& flags);

}  // namespace unstuck::cli
