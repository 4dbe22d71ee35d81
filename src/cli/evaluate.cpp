// `unstuck evaluate`: every detector as an observer on the same labelled forager traces
// (include/unstuck/evaluation.hpp), written as DIR/detectors.json and DIR/evaluate.html.
#include <filesystem>
#include <iostream>

#include "atomic_file.hpp"
#include "commands.hpp"
#include "evaluate_figure.hpp"
#include "evaluation_json.hpp"
#include "experiment_options.hpp"
#include "figure.hpp"
#include "journaled_run.hpp"
#include "scenario_toml.hpp"
#include "unstuck/error.hpp"

namespace unstuck::cli {

int evaluate(const EvaluateOptions& opt) {
  const EvaluateConfig config = evaluate_config(
      {opt.trials, opt.seed, opt.threads, opt.max_steps, opt.window, opt.conditions}, "--");
  const Scenario scenario = apply_settings(
      opt.scenario.empty() ? paper_scenario() : load_scenario(opt.scenario), opt.settings);
  const ForagerModel model(scenario);
  make_output_directory(opt.out, "--out");
  const EvaluationResult r = evaluate_detectors(model, config);
  // Everything is computed before anything is written; each file appears whole or not at all.
  const std::string png = render::render_png(
      [&r](cairo_t* cr, double w, double h) { render::draw_evaluate_figure(cr, w, h, r); },
      render::kEvaluateWidth, render::kEvaluateHeight, 2.0);
  const std::filesystem::path dir = opt.out;
  write_file_atomically(dir / "evaluate.png", png);
  write_file_atomically(dir / "evaluate.html", render::evaluate_html(r, opt.command_line, png));
  write_file_atomically(dir / "detectors.json",
                        evaluation_to_json(r, opt.command_line).dump(2) + "\n");
  std::cout << "evaluated " << r.detectors.size() << " detectors on " << r.traces
            << " traces: " << r.stuck_episodes << " stuck and " << r.looping_episodes
            << " looping episodes, " << r.productive_steps << " productive steps\n"
            << "wrote " << (dir / "detectors.json").string() << ", "
            << (dir / "evaluate.html").string() << " and " << (dir / "evaluate.png").string()
            << "\n";
  return 0;
}

}  // namespace unstuck::cli
