// `unstuck evaluate`: every detector as an observer on the traces of agents that do not escape,
// labelled by outcome (include/unstuck/evaluation.hpp), written as DIR/detectors.json,
// DIR/evaluate.html and DIR/evaluate.png, with the table at the default thresholds printed.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "atomic_file.hpp"
#include "commands.hpp"
#include "evaluate_figure.hpp"
#include "evaluation_json.hpp"
#include "experiment_options.hpp"
#include "figure.hpp"
#include "journaled_run.hpp"
#include "replay.hpp"
#include "run_lock.hpp"
#include "scenario_toml.hpp"
#include "unstuck/error.hpp"

namespace unstuck::cli {

int evaluate(const EvaluateOptions& opt) {
  const Scenario base = apply_settings(
      opt.scenario.empty() ? paper_scenario() : load_scenario(opt.scenario), opt.set);
  std::string set_flags;
  for (const std::string& s : opt.set) set_flags += (set_flags.empty() ? "--set " : " --set ") + s;
  const PreparedEvaluation prepared = prepare_evaluation(opt.settings, base, "--", set_flags);
  make_output_directory(opt.out, "--out");
  // The lock reproduce and benchmark hold: no two commands write one directory at once.
  const RunLock lock(opt.out, "--out");
  const auto started = std::chrono::steady_clock::now();
  const EvaluationResult r = evaluate_detectors(prepared.config);
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  // Everything is computed before anything is written; each file appears whole or not at all.
  const std::string png = render::render_png(
      [&r](cairo_t* cr, double w, double h) { render::draw_evaluate_figure(cr, w, h, r); },
      render::kEvaluateWidth, render::kEvaluateHeight, 2.0);
  const std::filesystem::path dir = opt.out;
  write_file_atomically(dir / "evaluate.png", png);
  std::string view_flags;  // for the page's replay commands (docs/viewer.md)
  for (const std::string& s : opt.set) view_flags += " --set " + render::shell_word(s);
  write_file_atomically(dir / "evaluate.html",
                        render::evaluate_html(r, opt.command_line, png, view_flags, opt.scenario));
  write_file_atomically(dir / "detectors.json",
                        evaluation_to_json(r, opt.command_line).dump(2) + "\n");
  std::cout << render::evaluate_table(r);
  std::cout << "evaluated " << r.detectors.size() << " detectors on " << r.traces << " traces ("
            << r.config.arenas.size() << " arenas, " << r.steps << " steps) in ";
  char w[32];
  std::snprintf(w, sizeof w, "%.1f s", wall);
  std::cout << w << "\n";
  if (r.numerical_traces > 0)
    std::cout << "warning: " << r.numerical_traces << " of " << r.traces
              << " traces ended in a numerical fault (a non-finite state), scored up to it\n";
  std::cout << "wrote " << (dir / "detectors.json").string() << ", "
            << (dir / "evaluate.html").string() << " and " << (dir / "evaluate.png").string()
            << "\n";
  return 0;
}

}  // namespace unstuck::cli
