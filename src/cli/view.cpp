#include "view.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string_view>

#include "atomic_file.hpp"
#include "commands.hpp"
#include "experiment_options.hpp"
#include "figure_set.hpp"
#include "live_module.hpp"
#include "live_page.hpp"
#include "number_text.hpp"
#include "path_record.hpp"
#include "replay.hpp"
#include "scenario_toml.hpp"
#include "unstuck/error.hpp"
#include "unstuck/experiment.hpp"
#include "unstuck/forager.hpp"
#include "unstuck/trial.hpp"

namespace unstuck::cli {

std::string shell_quote(const std::string& word) {
  return render::shell_word(word);
}

namespace {

void check_out(const std::string& out) {
  if (out.empty()) throw InvalidInput("--out: expected FILE.html, the page to write");
  const std::string ext = std::filesystem::path(out).extension().string();
  if (ext != ".html" && ext != ".htm")
    throw InvalidInput("--out: expected a file ending in .html, got '" + out + "'");
  const std::filesystem::path dir = std::filesystem::path(out).parent_path();
  std::error_code ec;
  if (!dir.empty() && !std::filesystem::is_directory(dir, ec))
    throw InvalidInput("--out: the directory of '" + out + "' does not exist");
}

// A trace of `unstuck run --trace`, checked against its scenario.
render::ReplayTrial from_trace(const ViewOptions& opt, const Scenario& sc,
                               const std::string& scenario_label) {
  const render::PathRecord r = render::read_trace(opt.trace, sc);
  render::check_trace_fits(r, sc, opt.trace, scenario_label);
  render::ReplayTrial t;
  const std::string name = std::filesystem::path(opt.trace).filename().string();
  t.title = "trace " + name;
  t.colour = 0x555555;
  t.samples.reserve(r.samples.size());
  for (std::size_t k = 0; k < r.samples.size(); ++k) {
    const render::PathSample& p = r.samples[k];
    render::ReplaySample s;
    s.step = r.first_step + static_cast<long long>(k);
    s.x = p.x;
    s.y = p.y;
    s.heading = p.heading;
    s.stasis = p.stasis;
    s.level = p.cyclic;
    s.gate = p.gate;
    s.patches_left = p.patches_left;
    t.samples.push_back(s);
  }
  // A trace holds no patch sizes: a patch is drawn whole until the step it is eaten up.
  for (const render::EatenEvent& e : r.eaten) t.bites.push_back({e.step, e.patch, 0.0, 0.0});
  int eaten = 0;
  for (const PatchState& p : r.final_patches) eaten += p.eaten ? 1 : 0;
  t.outcome = "Trace " + name + ": steps " + with_commas(r.first_step) + " to " +
              with_commas(r.last_step()) + ", " + std::to_string(eaten) + " of " +
              std::to_string(r.final_patches.size()) +
              " patches eaten (each drop of patches_left is taken as the uneaten patch nearest "
              "the body; a trace has no patch sizes, no taste and no verdict).";
  render::find_marks(t, sc.detectors.gate.w_max);
  return t;
}

// `view --live`: the page that runs the trial in the browser, its module embedded.
int live_view(const ViewOptions& opt) {
  if (!opt.trace.empty())
    throw InvalidInput(
        "--live: a live page runs a trial, not a trace (give --condition NAME, "
        "or no trace)");
  if (!opt.compare.empty())
    throw InvalidInput(
        "--live: a live page runs one condition at a time (give --condition "
        "NAME, not --compare)");
  check_out(opt.out);
  const std::string condition = opt.condition.empty() ? "stasis+cyclic" : opt.condition;
  condition_or_throw(condition, "--condition");
  bool shared = false;
  if (!opt.starts.empty()) {
    const auto s = parse_starts(opt.starts);
    if (!s)
      throw InvalidInput("--starts: unknown start mode '" + opt.starts +
                         "' (expected independent or shared)");
    shared = *s == Starts::shared;
  }
  // The scenario and the settings are checked here as `unstuck run` checks them; the page
  // applies the same settings to the same text with the same reader.
  render::LivePage page;
  Scenario base = paper_scenario();
  if (!opt.scenario.empty()) {
    base = load_scenario(opt.scenario);
    page.scenario_toml = scenario_to_toml(base);
    page.scenario_flag = " --scenario " + shell_quote(opt.scenario);
  }
  const ForagerModel model(apply_settings(base, opt.settings));
  // The flags are checked first, so that a build without the module names a bad one too.
  const char* module = render::live_module_js();
  if (module == nullptr)
    throw InvalidInput(
        "--live: this unstuck was built without the live page's WebAssembly module (configure "
        "with -DUNSTUCK_WASM=ON, which needs Emscripten's em++: apt-get install emscripten; "
        "docs/viewer.md)");
  page.scenario_label = opt.scenario.empty() ? std::string("built-in (paper)") : opt.scenario;
  page.settings = opt.settings;
  page.condition = condition;
  page.seed = std::to_string(opt.seed);
  page.trial = opt.trial;
  page.shared = shared;
  page.max_steps = opt.max_steps;
  page.command = opt.command_line;
  page.title = "unstuck live: the forager in the browser";
  const std::string html = render::live_html(page, module);
  write_file_atomically(opt.out, html);
  std::cout << "live page: " << opt.out << " (" << condition << ", seed " << opt.seed << ", trial "
            << opt.trial << "; " << with_commas(static_cast<long long>(html.size())) << " bytes)\n";
  return 0;
}

}  // namespace

std::string replay_page_html(const ForagerModel& model, render::ReplayTrial trial,
                             const std::string& scenario_label, const std::string& command) {
  render::ReplayPage page;
  page.scenario = &model.scenario();
  page.scenario_label = scenario_label;
  page.command = command;
  page.title = "Replay: " + trial.title;
  page.trials.push_back(std::move(trial));
  return render::replay_html(page);
}

void write_replay_page(const ForagerModel& model, render::ReplayTrial trial,
                       const std::string& scenario_label, const std::string& command,
                       const std::filesystem::path& path) {
  const std::string html = replay_page_html(model, std::move(trial), scenario_label, command);
  if (!path.parent_path().empty()) std::filesystem::create_directories(path.parent_path());
  write_file_atomically(path, html);
}

std::vector<ExperimentReplay> experiment_replays(const ExperimentResult& result,
                                                 const std::string& flags) {
  std::vector<ExperimentReplay> replays;
  std::optional<Condition> previous;
  for (const render::FigureTrial& t : render::experiment_figure_trials(result)) {
    // A condition's first trial is its typical one, a second its first failure.
    std::string id =
        "path-" + std::string(t.condition.name()) + (previous == t.condition ? "-failure" : "");
    previous = t.condition;
    std::string page = "replays/" + id + ".html";
    std::string command = render::view_command(t.condition, t.experiment_seed, t.trial, t.starts,
                                               result.config.max_steps, flags, page);
    replays.push_back({t, std::move(id), std::move(page), std::move(command)});
  }
  return replays;
}

int view(const ViewOptions& opt) {
  if (opt.live) return live_view(opt);
  // Everything is checked before anything is run or written.
  const int sources =
      (opt.trace.empty() ? 0 : 1) + (opt.condition.empty() ? 0 : 1) + (opt.compare.empty() ? 0 : 1);
  if (sources != 1)
    throw InvalidInput(std::string(sources == 0 ? "expected" : "expected only one of") +
                       " a trace (TRACE.csv), --condition NAME or --compare A,B,...");
  check_out(opt.out);
  std::vector<Condition> conditions;
  if (!opt.condition.empty())
    conditions.push_back(condition_or_throw(opt.condition, "--condition"));
  if (!opt.compare.empty()) {
    if (opt.compare.size() < 2)
      throw InvalidInput("--compare: expected two or more conditions side by side, got '" +
                         opt.compare.front() + "' alone (one condition: --condition " +
                         opt.compare.front() + ")");
    for (const std::string& name : opt.compare) {
      const Condition c = condition_or_throw(name, "--compare");
      if (std::find(conditions.begin(), conditions.end(), c) != conditions.end())
        throw InvalidInput("--compare: expected each condition once, got '" + name + "' twice");
      conditions.push_back(c);
    }
  }
  if (!opt.trace.empty()) {
    for (const std::string& flag : opt.given_flags) {
      if (flag == "--seed" || flag == "--trial" || flag == "--starts" || flag == "--max-steps")
        throw InvalidInput(flag +
                           ": a trace is replayed as recorded (give --condition to run "
                           "a trial instead)");
    }
  }
  Starts starts = opt.compare.empty() ? Starts::independent : Starts::shared;
  if (!opt.starts.empty()) {
    const auto s = parse_starts(opt.starts);
    if (!s)
      throw InvalidInput("--starts: unknown start mode '" + opt.starts +
                         "' (expected independent or shared)");
    starts = *s;
  }
  const std::string scenario_label =
      opt.scenario.empty() ? std::string("built-in (paper)") : opt.scenario;
  const Scenario scenario = apply_settings(
      opt.scenario.empty() ? paper_scenario() : load_scenario(opt.scenario), opt.settings);
  const ForagerModel model(scenario);

  render::ReplayPage page;
  page.scenario = &scenario;
  page.scenario_label = scenario_label;
  page.command = opt.command_line;
  if (!opt.trace.empty()) {
    page.trials.push_back(from_trace(opt, scenario, scenario_label));
    page.title = "Replay of " + std::filesystem::path(opt.trace).filename().string();
  } else {
    std::string flags;
    if (!opt.scenario.empty()) flags += " --scenario " + shell_quote(opt.scenario);
    for (const std::string& s : opt.settings) flags += " --set " + shell_quote(s);
    for (Condition c : conditions)
      page.trials.push_back(
          render::record_replay(model, c, opt.seed, opt.trial, starts, opt.max_steps, flags));
    std::string names;
    for (Condition c : conditions) names += (names.empty() ? "" : " vs ") + std::string(c.name());
    page.title =
        "Replay: " + names + ", seed " + std::to_string(opt.seed) + ", trial " +
        std::to_string(opt.trial) +
        (conditions.size() > 1 ? " (" + std::string(starts_name(starts)) + " starts)" : "");
  }
  const std::string html = render::replay_html(page);
  write_file_atomically(opt.out, html);
  std::size_t steps = 0;
  for (const auto& t : page.trials) steps += t.samples.size();
  std::cout << "replay: " << opt.out << " (" << page.trials.size()
            << (page.trials.size() == 1 ? " trial, " : " trials, ")
            << with_commas(static_cast<long long>(steps)) << " steps recorded, "
            << with_commas(static_cast<long long>(html.size())) << " bytes)\n";
  return 0;
}

}  // namespace unstuck::cli
