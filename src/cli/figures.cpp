#include "figures.hpp"

#include <iostream>

#include "atomic_file.hpp"
#include "figure_set.hpp"
#include "report.hpp"
#include "scenario_toml.hpp"
#include "timeline_figure.hpp"
#include "unstuck/error.hpp"
#include "unstuck/trial.hpp"

namespace unstuck::cli {

namespace {

constexpr double kPngScale = 2.0;  // pixels per point: sharp on HiDPI screens

void write_figure(const render::FigureSpec& f, const std::filesystem::path& path) {
  const auto format = render::format_for_path(path);
  write_file_atomically(path, render::render(*format, f.draw, f.width, f.height, kPngScale));
}

}  // namespace

void check_figure_path(const std::string& path, const std::string& flag) {
  if (!render::format_for_path(path))
    throw InvalidInput(flag + ": '" + path +
                       "': unknown figure format (expected a file name ending in .svg or .png)");
}

void write_figures_and_report(const ForagerModel& model, const ExperimentResult& result,
                              const std::filesystem::path& out, const std::string& command_line,
                              const std::string& scenario_label) {
  const std::filesystem::path dir = out / "figures";
  std::filesystem::create_directories(dir);
  render::ReportInputs report;
  report.command = command_line;
  report.scenario = scenario_label;
  if (!result.complete)
    report.notes.push_back("The run was stopped early; the figures show the trials that ran.");
  render::for_each_experiment_figure(model, result, [&](const render::FigureSpec& f) {
    write_file_atomically(dir / (f.id + ".svg"), render::render_svg(f.draw, f.width, f.height));
    std::string png = render::render_png(f.draw, f.width, f.height, kPngScale);
    write_file_atomically(dir / (f.id + ".png"), png);
    report.figures.push_back({f.id, f.title, f.caption, std::move(png), f.width});
  });
  const std::filesystem::path html = out / "report.html";
  write_file_atomically(html, render::report_html(result, report));
  std::cout << "figures: " << dir.string() << " (" << report.figures.size()
            << " figures, .svg and .png)\nreport:  " << html.string() << "\n";
}

void write_trial_figure(const ForagerModel& model, Condition condition, std::uint64_t seed,
                        int trial, long long max_steps, const std::string& path) {
  const std::uint64_t ts = trial_seed(seed, condition, trial);
  ForagerState state = model.make_state(ts);
  render::PathRecorder recorder(model, state);
  TrialResult result = run_trial(model, condition, state, max_steps, recorder);
  const render::PathRecord record = recorder.take();
  const std::string name(condition_name(condition));
  const std::string caption = name + " trial " + std::to_string(trial) + ", experiment seed " +
                              std::to_string(seed) + ", trial seed " + std::to_string(ts) +
                              ". " + render::outcome_text(record, result, max_steps);
  write_figure(render::path_figure(model, record, "path", "Path of " + name + " trial " +
                                                              std::to_string(trial),
                                   caption),
               path);
  std::cout << "figure         " << path << "\n";
}

int render_trace(const RenderOptions& opt) {
  check_figure_path(opt.figure, "--figure");
  if (!opt.timeline.empty()) check_figure_path(opt.timeline, "--timeline");
  const Scenario scenario = opt.scenario.empty() ? paper_scenario() : load_scenario(opt.scenario);
  const ForagerModel model(scenario);
  const render::PathRecord record = render::read_trace(opt.trace, scenario);
  int eaten = 0;
  for (const PatchState& p : record.final_patches) eaten += p.eaten ? 1 : 0;
  const std::string caption =
      "Trace " + std::filesystem::path(opt.trace).filename().string() + ": steps " +
      std::to_string(record.first_step) + " to " + std::to_string(record.last_step()) + ", " +
      std::to_string(eaten) + " of " + std::to_string(record.final_patches.size()) +
      " patches eaten (each drop of patches_left is assigned to the uneaten patch nearest the "
      "agent). Scenario: " +
      (opt.scenario.empty() ? std::string("built-in (paper)") : opt.scenario) + ".";
  write_figure(render::path_figure(model, record, "path",
                                   "Path of " +
                                       std::filesystem::path(opt.trace).filename().string(),
                                   caption),
               opt.figure);
  std::cout << "figure: " << opt.figure << " (" << record.samples.size() << " steps from "
            << opt.trace << ")\n";
  if (!opt.timeline.empty()) {
    const std::string name = std::filesystem::path(opt.trace).filename().string();
    const std::string title = "Detectors, gate and sensors over time (" + name + ")";
    const std::string tcap = "Trace " + name + ", steps " + std::to_string(record.first_step) +
                             " to " + std::to_string(record.last_step()) +
                             ". Numbers mark the steps at which patches were eaten up.";
    const render::FigureSpec f{
        "timeline", title, tcap, render::kTimelineWidth, render::kTimelineHeight,
        [&](cairo_t* cr, double w, double h) {
          render::draw_timeline_figure(cr, w, h, record, scenario.detectors.gate, scenario.dt,
                                       title, tcap);
        }};
    write_figure(f, opt.timeline);
    std::cout << "timeline: " << opt.timeline << "\n";
  }
  return 0;
}

}  // namespace unstuck::cli
