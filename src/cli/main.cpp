// unstuck: command-line front end. Errors in input are reported here, once, as
// "unstuck: <what>" with exit status 2.
#include <CLI/CLI.hpp>
#include <cstdlib>
#include <iostream>
#include <utility>

#include "commands.hpp"
#include "figures.hpp"
#include "flag_checks.hpp"
#include "unstuck/arena_families.hpp"
#include "unstuck/conditions.hpp"
#include "unstuck/error.hpp"
#include "view.hpp"

namespace {

std::vector<std::string> split_commas(const std::string& s) {
  std::vector<std::string> out;
  std::string item;
  for (char c : s) {
    if (c == ',') {
      out.push_back(item);
      item.clear();
    } else {
      item += c;
    }
  }
  out.push_back(item);
  return out;
}

// --set KEY=VALUE, repeatable; each occurrence takes exactly one argument.
void add_set_option(CLI::App* command, std::vector<std::string>& settings, const char* base) {
  command
      ->add_option("--set", settings,
                   std::string("Set one scenario constant, KEY=VALUE with KEY as in a scenario "
                               "file (detectors.gate.tau_sigma=0.5, body.k_v=1.2, "
                               "arena.patches[0].size=2, conditions.random_weight=8), on top of ") +
                       base + "; repeatable")
      ->allow_extra_args(false)
      ->type_name("KEY=VALUE");
}

// The condition table's names, comma-separated, for the help text.
std::string table_names() {
  std::string out;
  for (const unstuck::ConditionDef& d : unstuck::condition_table())
    out += (out.empty() ? "" : ",") + std::string(d.name);
  return out;
}

// --conditions: at least one name, none empty, none twice (a condition tested against itself
// says nothing). Whether each name is a condition, reproduce() checks.
std::vector<std::string> condition_list(const std::string& text,
                                        const std::string& flag = "--conditions") {
  const std::vector<std::string> names = split_commas(text);
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i].empty())
      throw unstuck::InvalidInput(
          flag + ": expected a comma-separated list of condition names, got '" + text +
          (text.empty() ? "' (an empty list)" : "' (an empty name)"));
    for (std::size_t j = 0; j < i; ++j) {
      if (names[j] == names[i])
        throw unstuck::InvalidInput(flag + ": expected each condition once, got '" + names[i] +
                                    "' twice in '" + text + "'");
    }
  }
  return names;
}

// Names joined with ", ", for the help text.
std::string listed(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

// An empty string is a value, not "not given": `--scenario ''` is no file name, `--dt ''` no
// number. Every option that takes a value is refused empty (--conditions and --families say
// more about their lists themselves).
void refuse_empty_values(const CLI::App& command) {
  for (const CLI::Option* option : command.get_options()) {
    if (option->count() == 0 || option->get_expected_max() == 0) continue;  // absent, or a flag
    const std::string name = option->get_name();
    if (name == "--conditions" || name == "--families") continue;
    for (const std::string& value : option->results()) {
      if (value.empty())
        throw unstuck::InvalidInput(name + ": expected a value, got '' (an empty string)");
    }
  }
  // Option groups (scenario's --write and --check) are subcommands without a name.
  for (const CLI::App* group :
       command.get_subcommands([](const CLI::App* a) { return a->get_name().empty(); }))
    refuse_empty_values(*group);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace unstuck::cli;
  CLI::App app{"unstuck: detect and escape static and cyclic behaviour in autonomous agents"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "unstuck 0.1.0");

  ReproduceOptions rep;
  std::string rep_conditions;
  auto* reproduce_cmd =
      app.add_subcommand("reproduce", "Run the paper's experiment (Table 1) and write results");
  reproduce_cmd->add_option("--trials", rep.trials, "Trials per condition")
      ->check(whole_range(1, unstuck::limits::kMaxTrials));
  reproduce_cmd->add_option("--seed", rep.seed, "Experiment seed")->check(seed_validator());
  reproduce_cmd->add_option("--threads", rep.threads, "Worker threads (0 = all cores)")
      ->check(whole_range(0, unstuck::limits::kMaxThreads));
  reproduce_cmd
      ->add_option("--lanes", rep.lanes,
                   "Trials each thread steps at once in SIMD lanes: at most 8 (AVX-512) or 4 "
                   "(AVX2), 1 for one at a time, 0 for the widest the CPU has; the results are "
                   "the same")
      ->check(CLI::IsMember({0, 1, 4, 8}))
      ->capture_default_str();
  reproduce_cmd->add_option("--max-steps", rep.max_steps, "Step limit per trial")
      ->check(whole_range(1, unstuck::limits::kMaxSteps));
  reproduce_cmd->add_option("--scenario", rep.scenario, "Scenario TOML file (default: built-in)");
  add_set_option(reproduce_cmd, rep.settings, "--scenario or the built-in scenario");
  reproduce_cmd->add_option("--out", rep.out, "Output directory")->capture_default_str();
  reproduce_cmd->add_option("--conditions", rep_conditions,
                            "Comma-separated subset of: " + table_names() +
                                " (default: the paper's, those with a Table 1 row; 'unstuck "
                                "conditions' describes them)");
  reproduce_cmd
      ->add_option("--starts", rep.starts,
                   "Start poses: independent (each condition draws its own) or shared (trial "
                   "k of every condition starts from the same pose)")
      ->check(CLI::IsMember({"independent", "shared"}))
      ->capture_default_str();
  reproduce_cmd->add_option("--resume", rep.resume,
                            "Finish the interrupted run journaled in DIR (settings not given are "
                            "taken from its journal)");

  RunOptions run_opts;
  auto* run_cmd = app.add_subcommand("run", "Run one trial and print a summary");
  run_cmd->add_option("--condition", run_opts.condition, "Condition: one of " + table_names())
      ->required();
  run_cmd->add_option("--seed", run_opts.seed, "Experiment seed (as for reproduce)")
      ->check(seed_validator());
  run_cmd->add_option("--trial", run_opts.trial, "Trial index: the trial reproduce runs")
      ->check(whole_range(0, 1000000000));
  run_cmd
      ->add_option("--starts", run_opts.starts,
                   "Start poses as for reproduce: independent or shared")
      ->check(CLI::IsMember({"independent", "shared"}))
      ->capture_default_str();
  run_cmd->add_option("--scenario", run_opts.scenario, "Scenario TOML file");
  add_set_option(run_cmd, run_opts.settings, "--scenario or the built-in scenario");
  run_cmd->add_option("--max-steps", run_opts.max_steps, "Step limit")
      ->check(whole_range(1, unstuck::limits::kMaxSteps));
  run_cmd->add_option("--trace", run_opts.trace, "Write a per-step CSV trace to this file");
  run_cmd->add_option("--figure", run_opts.figure, "Draw the path to this .svg or .png file");

  RenderOptions render_opts;
  auto* render_cmd =
      app.add_subcommand("render", "Draw the path of a trace written by 'unstuck run --trace'");
  render_cmd->add_option("trace", render_opts.trace, "Trace CSV")->required();
  render_cmd->add_option("--figure", render_opts.figure, "Output .svg or .png file")->required();
  render_cmd->add_option("--scenario", render_opts.scenario,
                         "Scenario TOML the trace was recorded in (default: built-in)");
  render_cmd->add_option("--timeline", render_opts.timeline,
                         "Also draw stasis, cyclic, gate, LSI/RSI and TS against time (.svg/.png)");

  DetectOptions det;
  std::string det_sensors;
  auto* detect_cmd = app.add_subcommand(
      "detect", "Run the stasis and cycle detectors and the gate over a logged sensor CSV");
  detect_cmd->add_option("input", det.input,
                         "CSV with a header and one row per step (optional with --fit)");
  detect_cmd->add_option("--output", det.output, "Output CSV (default: stdout)");
  detect_cmd->add_option("--sensors", det_sensors, "Comma-separated sensor columns");
  detect_cmd->add_option("--reward", det.reward, "Reward column name")->capture_default_str();
  detect_cmd->add_option("--dt", det.dt, "Step duration [s]");
  detect_cmd->add_option("--k1", det.k1, "Stasis decay rate [1/s]");
  detect_cmd->add_option("--k2", det.k2, "Stasis growth rate [1/s]");
  detect_cmd->add_option("--tau-s", det.tau_s, "Sensor-change threshold");
  detect_cmd->add_option("--alpha-tau", det.alpha_tau, "Event-threshold adaptation rate [1/s]");
  detect_cmd->add_option("--k3", det.k3, "Cyclic decay rate [1/s]");
  detect_cmd->add_option("--k4", det.k4, "Cyclic increase per similar interval");
  detect_cmd->add_option("--window", det.window, "Interval similarity window w [s]");
  detect_cmd->add_option("--w-max", det.w_max, "Largest gated weight");
  detect_cmd->add_option("--tau-sigma", det.tau_sigma, "Stasis level that opens the gate");
  detect_cmd->add_option("--lambda", det.lambda, "Gate exponent");
  detect_cmd
      ->add_option("--cycle-detector", det.cycle_detector,
                   "Detector behind the cyclic column: interval (the paper's) or recurrence")
      ->capture_default_str();
  detect_cmd->add_option("--recurrence-slots", det.recurrence_slots,
                         "Recurrence: boxes in the ring");
  detect_cmd->add_option("--recurrence-stride", det.recurrence_stride,
                         "Recurrence: samples per box");
  detect_cmd->add_option("--recurrence-lag", det.recurrence_lag,
                         "Recurrence: youngest age of a box a return may be to [s]");
  detect_cmd->add_option("--recurrence-tolerance", det.recurrence_tolerance,
                         "Recurrence: largest distance to a box that is a return");
  detect_cmd->add_option("--recurrence-excursion", det.recurrence_excursion,
                         "Recurrence: distance to go from a box before a return to it counts");
  detect_cmd->add_option("--recurrence-growth", det.recurrence_growth,
                         "Recurrence: rise of the level per second of returns [1/s]");
  detect_cmd->add_option("--recurrence-decay", det.recurrence_decay,
                         "Recurrence: fall of the level per second without [1/s]");
  detect_cmd->add_option("--fit", det.fit,
                         "Fit the detectors to this CSV of normal running first "
                         "(docs/spec/fitting.md); same columns as the input");
  detect_cmd->add_option("--detection-time", det.detection_time,
                         "With --fit: time [s] within which a stream that stops is flagged");
  detect_cmd->add_option("--false-alarm-rate", det.false_alarm_rate,
                         "With --fit: largest share of normal steps flagged")
      ->capture_default_str();
  detect_cmd->add_option("--write-detectors", det.write_detectors,
                         "With --fit: write the fitted constants as scenario [detectors] tables "
                         "(default: stdout when there is no input)");

  ScenarioOptions sc;
  auto* scenario_cmd =
      app.add_subcommand("scenario", "Write the built-in scenario as TOML, or check a file");
  // One of --write and --check (a group, so that --set does not count as the one).
  auto* scenario_mode = scenario_cmd->add_option_group("Mode", "Give one of --write and --check");
  auto* write_opt = scenario_mode->add_option(
      "--write", sc.write, "Write the built-in paper scenario here (with any --set applied)");
  auto* check_opt = scenario_mode->add_option("--check", sc.check, "Validate a scenario file");
  write_opt->excludes(check_opt);
  scenario_mode->require_option(1);
  add_set_option(scenario_cmd, sc.settings, "the built-in scenario");
  scenario_cmd->get_option("--set")->needs(write_opt);

  ConditionsOptions cond_opts;
  auto* conditions_cmd = app.add_subcommand(
      "conditions", "Print the conditions: what each does, its seed slot and the paper's row");
  conditions_cmd->add_flag("--json", cond_opts.json, "Print the table as JSON");
  ArenaOptions arena_opts;
  auto* arena_cmd = app.add_subcommand(
      "arena", "Write a scenario whose arena is drawn from a family (docs/arenas.md)");
  arena_cmd
      ->add_option("--family", arena_opts.family,
                   "paper (the built-in arena), box-canyon, maze, clutter, rooms, sparse, regrowth or "
                   "decoys")
      ->required();
  arena_cmd->add_option("--seed", arena_opts.seed, "Arena seed (ignored by paper)")
      ->check(seed_validator())
      ->capture_default_str();
  arena_cmd->add_option("--write", arena_opts.write, "Scenario TOML file to write")->required();

  EvaluateOptions eval;
  std::string eval_conditions, eval_families, eval_horizons;
  auto* evaluate_cmd = app.add_subcommand(
      "evaluate",
      "Score every stuck and loop detector on the traces of agents that do not escape, each step "
      "labelled by whether the agent eats within a horizon (docs/detectors.md)");
  evaluate_cmd->add_option("--trials", eval.settings.trials, "Traces per agent and arena")
      ->check(whole_range(1, unstuck::limits::kMaxTrials))
      ->capture_default_str();
  evaluate_cmd
      ->add_option("--arenas", eval.settings.arenas,
                   "Arenas per generated family, seeds drawn from --seed as benchmark draws them "
                   "(the paper family has one)")
      ->check(whole_range(1, 100000))
      ->capture_default_str();
  evaluate_cmd->add_option("--families", eval_families,
                           "Comma-separated arena families: " + unstuck::arena_family_choices() +
                               " (default: paper to rooms; paper is the --scenario's own arena)");
  evaluate_cmd->add_option("--seed", eval.settings.seed, "Seed")
      ->check(seed_validator())
      ->capture_default_str();
  evaluate_cmd->add_option("--max-steps", eval.settings.max_steps, "Steps per trace at most")
      ->check(whole_range(1, 1000000000))
      ->capture_default_str();
  evaluate_cmd->add_option("--horizons", eval_horizons,
                           "Comma-separated outcome horizons H [s], ascending: a step is "
                           "productive if the agent eats within H after it (default: 60,300,1000)");
  evaluate_cmd
      ->add_option("--bootstrap", eval.settings.bootstrap,
                   "Bootstrap resamples of the traces for the 95 % intervals (0: none)")
      ->check(whole_range(0, 100000))
      ->capture_default_str();
  evaluate_cmd->add_option("--threads", eval.settings.threads, "Worker threads (0: all)")
      ->check(whole_range(0, unstuck::limits::kMaxThreads))
      ->capture_default_str();
  evaluate_cmd->add_option("--conditions", eval_conditions,
                           "Comma-separated agents whose traces are scored, of: reactive+noise," +
                               table_names() +
                               " (default: reactive,reactive+noise, which act on no alarm)");
  evaluate_cmd->add_option("--scenario", eval.scenario,
                           "Scenario TOML file (default: built-in): the paper family's arena and "
                           "the base the other families are drawn from");
  add_set_option(evaluate_cmd, eval.set, "--scenario or the built-in scenario");
  evaluate_cmd->add_option("--out", eval.out, "Output directory")->capture_default_str();
  BenchmarkOptions bench;
  std::string bench_families, bench_conditions;
  auto* benchmark_cmd = app.add_subcommand(
      "benchmark", "Run every condition on arenas drawn from families (docs/benchmark.md)");
  benchmark_cmd->add_option("--families", bench_families,
                            "Comma-separated arena families: " + unstuck::arena_family_choices() +
                                " (default: " + listed(unstuck::BenchmarkSettings{}.families) +
                                ")");
  benchmark_cmd
      ->add_option("--arenas", bench.settings.arenas,
                   "Arenas per family, seeds drawn from --seed (the paper family has one)")
      ->check(whole_range(1, 100000))
      ->capture_default_str();
  benchmark_cmd->add_option("--trials", bench.settings.trials, "Trials per arena and condition")
      ->check(whole_range(1, unstuck::limits::kMaxTrials))
      ->capture_default_str();
  benchmark_cmd->add_option("--max-steps", bench.settings.max_steps, "Step limit per trial")
      ->check(whole_range(1, unstuck::limits::kMaxSteps))
      ->capture_default_str();
  benchmark_cmd
      ->add_option("--seed", bench.settings.seed,
                   "Benchmark seed: the arenas' seeds and every trial's (as reproduce --seed)")
      ->check(seed_validator())
      ->capture_default_str();
  benchmark_cmd->add_option("--conditions", bench_conditions,
                            "Comma-separated subset of: " + table_names() + " (default: all)");
  benchmark_cmd->add_option("--threads", bench.threads, "Worker threads (0 = all cores)")
      ->check(whole_range(0, unstuck::limits::kMaxThreads));
  benchmark_cmd
      ->add_option("--lanes", bench.settings.lanes,
                   "Trials each thread steps at once in SIMD lanes, as for reproduce")
      ->check(CLI::IsMember({0, 1, 4, 8}))
      ->capture_default_str();
  add_set_option(benchmark_cmd, bench.settings.settings,
                 "the built-in scenario, before the arenas are drawn from it; "
                 "CONDITION:KEY=VALUE: that condition's trials alone, on each arena's file");
  benchmark_cmd->add_option(
      "--settings", bench.settings.settings_file,
      "A tuned-settings file (JSON, as python -m unstuck.tune writes): each condition's own "
      "settings, applied before --set CONDITION:KEY=VALUE");
  benchmark_cmd
      ->add_option("--starts", bench.settings.starts,
                   "shared (paired: trial k of every condition in an arena starts from the same "
                   "pose) or independent, as for reproduce")
      ->check(CLI::IsMember({"shared", "independent"}))
      ->capture_default_str();
  benchmark_cmd->add_flag("--failures", bench.failures,
                          "Run every failed trial again and write why it failed (pinned, sliding, "
                          "orbiting, roaming; rungs fired) to DIR/failures.json");
  benchmark_cmd->add_option("--out", bench.out, "Output directory")->capture_default_str();
  benchmark_cmd->add_option("--resume", bench.resume,
                            "Finish the interrupted benchmark journaled in DIR (settings not "
                            "given are taken from its journal)");

  ViewOptions view_opts;
  std::string view_compare;
  auto* view_cmd = app.add_subcommand(
      "view",
      "Write an animated replay of a trial, a trace or several conditions side by side "
      "as one self-contained HTML page (docs/viewer.md)");
  view_cmd->add_option("trace", view_opts.trace, "Trace CSV written by 'unstuck run --trace'");
  view_cmd->add_option("--condition", view_opts.condition, "Condition: one of " + table_names());
  view_cmd->add_option("--compare", view_compare,
                       "Two or more conditions, comma-separated, side by side from the same "
                       "start (shared starts unless --starts says otherwise)");
  view_cmd->add_option("--seed", view_opts.seed, "Experiment seed (as for run)")
      ->check(seed_validator());
  view_cmd->add_option("--trial", view_opts.trial, "Trial index (as for run)")
      ->check(CLI::Range(0, 1000000000));
  view_cmd
      ->add_option("--starts", view_opts.starts,
                   "Start poses as for run: independent (default for --condition) or shared "
                   "(default for --compare)")
      ->check(CLI::IsMember({"independent", "shared"}));
  view_cmd->add_option("--scenario", view_opts.scenario,
                       "Scenario TOML file (with a trace: the one it was recorded in)");
  add_set_option(view_cmd, view_opts.settings, "--scenario or the built-in scenario");
  view_cmd->add_option("--max-steps", view_opts.max_steps, "Step limit")
      ->check(CLI::Range(1LL, 1000000000000LL));
  view_cmd->add_option("--out", view_opts.out, "The page to write, FILE.html")->required();
  view_cmd->add_flag("--live", view_opts.live,
                     "A live page instead: the simulation runs in the browser (WebAssembly), "
                     "starting from --condition, --seed, --trial, --starts, --scenario, --set "
                     "and --max-steps, each changeable in the page (needs a build with "
                     "-DUNSTUCK_WASM=ON)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // CLI11 reports a mistyped command only as "A subcommand is required": name it instead.
    std::string what = e.what();
    if (argc > 1 && argv[1][0] == '-' && what.find("subcommand is required") != std::string::npos) {
      std::string names;
      for (const CLI::App* c :
           std::as_const(app).get_subcommands([](const CLI::App*) { return true; }))
        names += (names.empty() ? "" : ", ") + c->get_name();
      what =
          "unknown option '" + std::string(argv[1]) + "' (expected a command first: " + names + ")";
    }
    if (argc > 1 && argv[1][0] != '-') {
      try {
        (void)app.get_subcommand(argv[1]);
      } catch (const CLI::OptionNotFound&) {
        what = "unknown command '" + std::string(argv[1]) + "'";
      }
    }
    std::cerr << "unstuck: " << what << "\n(run 'unstuck --help' or 'unstuck COMMAND --help')\n";
    return 2;
  }

  try {
    for (const CLI::App* command : app.get_subcommands()) refuse_empty_values(*command);
    if (*reproduce_cmd) {
      if (reproduce_cmd->count("--conditions") > 0) rep.conditions = condition_list(rep_conditions);
      for (int i = 0; i < argc; ++i) rep.command_line += (i ? " " : "") + std::string(argv[i]);
      for (const char* flag :
           {"--seed", "--trials", "--max-steps", "--conditions", "--out", "--starts"}) {
        if (reproduce_cmd->count(flag) > 0) rep.given_flags.emplace_back(flag);
      }
      return reproduce(rep);
    }
    if (*run_cmd) return run(run_opts);
    if (*render_cmd) return render_trace(render_opts);
    if (*detect_cmd) {
      if (!det_sensors.empty()) det.sensors = split_commas(det_sensors);
      return detect(det);
    }
    if (*scenario_cmd) return scenario(sc);
    if (*conditions_cmd) return conditions(cond_opts);
    if (*arena_cmd) return arena(arena_opts);
    if (*evaluate_cmd) {
      if (evaluate_cmd->count("--conditions") > 0)
        eval.settings.conditions = condition_list(eval_conditions);
      if (evaluate_cmd->count("--families") > 0) eval.settings.families = split_commas(eval_families);
      if (evaluate_cmd->count("--horizons") > 0) {
        eval.settings.horizons.clear();
        for (const std::string& h : split_commas(eval_horizons)) {
          char* end = nullptr;
          const double v = std::strtod(h.c_str(), &end);
          if (h.empty() || end != h.c_str() + h.size())
            throw unstuck::InvalidInput("--horizons: expected comma-separated seconds, got '" +
                                        eval_horizons + "'");
          eval.settings.horizons.push_back(v);
        }
      }
      for (int i = 0; i < argc; ++i) eval.command_line += (i ? " " : "") + std::string(argv[i]);
      return evaluate(eval);
    }
    if (*view_cmd) {
      if (view_cmd->count("--compare") > 0)
        view_opts.compare = condition_list(view_compare, "--compare");
      for (int i = 0; i < argc; ++i)
        view_opts.command_line += (i ? " " : "") + shell_quote(argv[i]);
      for (const char* flag : {"--seed", "--trial", "--starts", "--max-steps"}) {
        if (view_cmd->count(flag) > 0) view_opts.given_flags.emplace_back(flag);
      }
      return view(view_opts);
    }
    if (*benchmark_cmd) {
      if (benchmark_cmd->count("--families") > 0) {
        bench.settings.families = split_commas(bench_families);
        for (const std::string& f : bench.settings.families) {
          if (f.empty())
            throw unstuck::InvalidInput(
                "--families: expected a comma-separated list of arena families, got '" +
                bench_families + "'");
        }
      }
      if (benchmark_cmd->count("--conditions") > 0)
        bench.settings.conditions = condition_list(bench_conditions);
      for (int i = 0; i < argc; ++i) bench.command_line += (i ? " " : "") + std::string(argv[i]);
      for (const char* flag : {"--seed", "--families", "--arenas", "--trials", "--max-steps",
                               "--conditions", "--out", "--set", "--starts", "--settings"}) {
        if (benchmark_cmd->count(flag) > 0) bench.given_flags.emplace_back(flag);
      }
      return benchmark(bench);
    }
  } catch (const unstuck::InvalidInput& e) {
    std::cerr << "unstuck: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "unstuck: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
