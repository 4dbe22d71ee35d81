// `unstuck evaluate`: every detector as an observer on the same labelled forager traces
// (src/app/evaluation.hpp), written as DIR/detectors.json and DIR/evaluate.html.
#include <filesystem>
#include <iostream>

#include "atomic_file.hpp"
#include "commands.hpp"
#include "evaluate_figure.hpp"
#include "evaluation.hpp"
#include "figure.hpp"
#include "journaled_run.hpp"
#include "replay.hpp"
#include "run_lock.hpp"
#include "scenario_toml.hpp"
#include "unstuck/error.hpp"

namespace unstuck::cli {

int evaluate(const EvaluateOptions& opt) {
  require(opt.window >= 2, "--window", "at least 2 steps", static_cast<double>(opt.window));
  require(opt.max_steps >= opt.window, "--max-steps",
          "at least --window (" + std::to_string(opt.window) + " steps)",
          static_cast<double>(opt.max_steps));
  EvaluateConfig config;
  config.trials = opt.trials;
  config.seed = opt.seed;
  config.max_steps = opt.max_steps;
  config.threads = opt.threads;
  config.labels.window = opt.window;
  if (opt.conditions.empty()) {
    config.conditions = paper_conditions();
  } else {
    for (const std::string& name : opt.conditions)
      config.conditions.push_back(condition_or_throw(name, "--conditions"));
  }
  const Scenario scenario = apply_settings(
      opt.scenario.empty() ? paper_scenario() : load_scenario(opt.scenario), opt.settings);
  const ForagerModel model(scenario);
  make_output_directory(opt.out, "--out");
  // The lock reproduce and benchmark hold: no two commands write one directory at once.
  const RunLock lock(opt.out, "--out");
  const EvaluationResult r = evaluate_detectors(model, config);
  // Everything is computed before anything is written; each file appears whole or not at all.
  const std::string png = render::render_png(
      [&r](cairo_t* cr, double w, double h) { render::draw_evaluate_figure(cr, w, h, r); },
      render::kEvaluateWidth, render::kEvaluateHeight, 2.0);
  const std::filesystem::path dir = opt.out;
  write_file_atomically(dir / "evaluate.png", png);
  std::string view_flags;  // for the page's replay commands (docs/viewer.md)
  if (!opt.scenario.empty()) view_flags += " --scenario " + render::shell_word(opt.scenario);
  for (const std::string& s : opt.settings) view_flags += " --set " + render::shell_word(s);
  write_file_atomically(dir / "evaluate.html",
                        render::evaluate_html(r, opt.command_line, png, view_flags));
  write_file_atomically(dir / "detectors.json",
                        evaluation_to_json(r, opt.command_line).dump(2) + "\n");
  std::cout << "evaluated " << r.detectors.size() << " detectors on " << r.traces
            << " traces: " << r.stuck_episodes << " stuck and " << r.looping_episodes
            << " looping episodes, " << r.productive_steps << " productive steps\n";
  if (r.numerical_traces > 0)
    std::cout << "warning: " << r.numerical_traces << " of " << r.traces
              << " traces ended in a numerical fault (a non-finite state), scored up to it\n";
  std::cout << "wrote " << (dir / "detectors.json").string() << ", "
            << (dir / "evaluate.html").string() << " and " << (dir / "evaluate.png").string()
            << "\n";
  return 0;
}

}  // namespace unstuck::cli
