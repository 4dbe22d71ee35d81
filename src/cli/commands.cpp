#include "commands.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>

#include "atomic_file.hpp"
#include "csv.hpp"
#include "detect_log.hpp"
#include "experiment_options.hpp"
#include "figures.hpp"
#include "input_file.hpp"
#include "interrupt.hpp"
#include "journaled_run.hpp"
#include "number_text.hpp"
#include "output_paths.hpp"
#include "replay.hpp"
#include "results_json.hpp"
#include "scenario_checks.hpp"
#include "scenario_toml.hpp"
#include "trace_columns.hpp"
#include "unstuck/arena_families.hpp"
#include "unstuck/detectors.hpp"
#include "unstuck/error.hpp"
#include "unstuck/fit.hpp"
#include "unstuck/experiment.hpp"
#include "unstuck/forager.hpp"
#include "unstuck/trial.hpp"

namespace unstuck::cli {

namespace {

// The scenario file (or the built-in scenario) with the --set settings applied.
Scenario scenario_or_default(const std::string& path, const std::vector<std::string>& settings) {
  Scenario s = apply_settings(path.empty() ? paper_scenario() : load_scenario(path), settings);
  std::string label = path.empty() ? std::string("the built-in scenario") : path;
  for (const std::string& setting : settings) label += " --set " + setting;
  warn_unreachable_patches(s, label, std::cerr);
  return s;
}

// " --set K=V" for each setting, for a command line to print.
std::string set_flags(const std::vector<std::string>& settings) {
  std::string out;
  for (const std::string& s : settings) out += " --set " + render::shell_word(s);
  return out;
}

// What the run's scenario is, for the terminal and the report.
std::string scenario_label(const std::string& path, const std::vector<std::string>& settings) {
  return (path.empty() ? std::string("built-in (paper)") : path) + set_flags(settings);
}

// A step count for the terminal: "1,234", "-" for none.
std::string thousands(double v) {
  return with_commas(v, "-");
}
std::string thousands(const std::optional<double>& v) {
  return v ? with_commas(*v, "-") : "-";
}

void print_table(std::ostream& o, const ExperimentResult& r) {
  char line[256];
  o << "Table 1: foraging time in steps, over the trials that found all food\n";
  std::snprintf(line, sizeof line, "  %-14s %10s %9s %9s   | paper: %5s %9s %9s\n", "condition",
                "found all", "mean", "sd", "found", "mean", "sd");
  o << line;
  for (const ConditionResult& cr : r.conditions) {
    const std::optional<PaperRow>& p = cr.condition.def().paper;
    const std::string found =
        std::to_string(cr.found_all) + "/" + std::to_string(cr.runs.size());
    std::snprintf(line, sizeof line, "  %-14s %10s %9s %9s   |        %5s %9s %9s\n",
                  std::string(cr.condition.name()).c_str(), found.c_str(),
                  cr.found_all > 0 ? thousands(cr.steps.mean).c_str() : "-",
                  cr.found_all > 1 ? thousands(cr.steps.sd).c_str() : "-",
                  p ? std::to_string(p->found_all).c_str() : "-",
                  thousands(p ? p->mean : std::nullopt).c_str(),
                  thousands(p ? p->sd : std::nullopt).c_str());
    o << line;
  }
  o << "\nTrials that did not find all food, by failure (stasis: stuck in place; cycle: looping)\n";
  for (const ConditionResult& cr : r.conditions) {
    std::map<Failure, int> count;
    for (const TrialResult& t : cr.runs) {
      if (t.failure != Failure::none) ++count[t.failure];
    }
    std::string text;
    for (const auto& [f, n] : count)
      text += (text.empty() ? "" : ", ") + std::to_string(n) + " " + std::string(failure_name(f));
    std::snprintf(line, sizeof line, "  %-14s %s\n",
                  std::string(cr.condition.name()).c_str(), text.empty() ? "none" : text.c_str());
    o << line;
  }
  o << "\nWelch's t-tests on the mean steps (two-sided; significant at alpha = 0.05)\n";
  std::snprintf(line, sizeof line, "  %-14s %-14s %9s %9s %11s\n", "a", "b", "t", "df", "p");
  o << line;
  for (const Comparison& c : r.comparisons) {
    const std::string a(c.a.name()), b(c.b.name());
    if (!c.test) {
      std::snprintf(line, sizeof line, "  %-14s %-14s %9s %9s %11s  (too few trials found all)\n",
                    a.c_str(), b.c_str(), "-", "-", "-");
    } else {
      std::snprintf(line, sizeof line, "  %-14s %-14s %9.3f %9.1f %11.3g  %s\n", a.c_str(),
                    b.c_str(), c.test->t, c.test->df, c.test->p,
                    c.test->p < 0.05 ? "significant" : "not significant");
    }
    o << line;
  }
}

// reproduce() once its journal exists: the run, the table and the results.
int finish_reproduce(const ReproduceOptions& opt, const ExperimentConfig& config,
                     const ForagerModel& model, const std::string& toml, JournaledRun& journal,
                     const std::string& resume_hint);

}  // namespace

int reproduce(const ReproduceOptions& options) {
  ReproduceOptions opt = options;
  std::optional<RunLock> lock;  // held until the journal is gone (declared first, freed last)
  std::optional<JournalContents> resumed;
  if (!opt.resume.empty()) resumed = adopt_journal_settings(opt, lock);
  const Scenario scenario = scenario_or_default(opt.scenario, opt.settings);
  const ForagerModel model(scenario);
  const ExperimentConfig config = experiment_config(
      {opt.trials, opt.seed, opt.threads, opt.lanes, opt.max_steps, opt.conditions, opt.starts},
      paper_conditions(), "--");
  check_conditions(model, config.conditions);
  make_output_directory(opt.out, "--out");
  check_run_outputs(opt.out, "--out", {"results.json", "report.html", "scenario.toml"},
                    {"figures"});
  if (!lock) lock.emplace(opt.out, "--out");
  const std::string toml = scenario_to_toml(scenario);
  JournaledRun journal(opt.out, journal_header(config, scenario_hash(toml)), std::move(resumed));
  const std::string resume_hint = "unstuck reproduce --resume " + opt.out +
                                  (opt.scenario.empty() ? "" : " --scenario " + opt.scenario) +
                                  set_flags(opt.settings);
  try {
    return finish_reproduce(opt, config, model, toml, journal, resume_hint);
  } catch (const std::exception& e) {
    // The journal keeps the finished trials: say so, and how to carry on.
    std::cerr << "unstuck: error: " << e.what() << "\n";
    journal.report_kept(std::cerr, resume_hint);
    return 1;
  }
}

namespace {

int finish_reproduce(const ReproduceOptions& opt, const ExperimentConfig& config,
                     const ForagerModel& model, const std::string& toml, JournaledRun& journal,
                     const std::string& resume_hint) {
  std::cout << "unstuck reproduce: " << config.conditions.size() << " conditions x "
            << config.trials << " trials, seed " << config.seed << ", step limit "
            << thousands(static_cast<double>(config.max_steps)) << ", scenario "
            << scenario_label(opt.scenario, opt.settings) << "\n";
  if (journal.finished_before() > 0)
    std::cout << "resuming: " << journal.finished_before() << " trials already journaled in "
              << journal.journal_path().string() << "\n";
  std::cout << "\n" << std::flush;
  const ExperimentResult result = journal.run(model, config);
  if (!result.complete) return journal.report_interrupted(std::cerr, resume_hint);
  print_table(std::cout, result);

  // The previous run's results go only now, and results.json comes last: DIR holds one run's
  // files, and holds results.json only when they are all there.
  journal.replace_previous_results();
  write_file_atomically(std::filesystem::path(opt.out) / "scenario.toml", toml);
  write_figures_and_report(model, result, opt.out, opt.command_line,
                           scenario_label(opt.scenario, opt.settings), config.threads);
  const auto doc = results_to_json(result, opt.command_line, scenario_hash(toml));
  const std::filesystem::path results = std::filesystem::path(opt.out) / "results.json";
  write_file_atomically(results, doc.dump(2) + "\n");
  journal.completed();
  // Steps simulated by this process (a resumed run took the others from its journal).
  const double simulated = static_cast<double>(journal.steps_now());
  std::cout << "\n"
            << thousands(simulated) << " steps in " << result.wall_seconds << " s: "
            << thousands(simulated / result.wall_seconds) << " steps per second";
  if (journal.finished_before() > 0)
    std::cout << " (" << journal.finished_before() << " trials came from the journal)";
  std::cout << "\nresults: " << results.string() << "\n";
  return 0;
}

}  // namespace

int run(const RunOptions& opt) {
  const Condition condition = condition_or_throw(opt.condition, "--condition");
  const NamedPath inputs[] = {{"--scenario", opt.scenario}};
  const NamedPath outputs[] = {{"--trace", opt.trace}, {"--figure", opt.figure}};
  refuse_overlapping_paths(inputs, outputs);
  if (!opt.figure.empty()) check_figure_path(opt.figure, "--figure");
  const Scenario scenario = scenario_or_default(opt.scenario, opt.settings);
  const ForagerModel model(scenario);
  const Starts starts = starts_or_throw(opt.starts, "--starts");
  const std::uint64_t seed = trial_seed(opt.seed, condition, opt.trial);
  ForagerState state = make_trial_state(model, opt.seed, condition, opt.trial, starts);
  const Vec2 start = state.position;
  const double start_heading = state.heading;
  const int food_patches = static_cast<int>(state.patches_left);  // decoys aside

  TrialResult result;
  // run_trial's steps, with the classifier kept, so that the summary can say what it saw.
  FailureClassifier classifier(scenario.classify);
  bool trace_on_stdout = false;  // then the summary goes to stderr, out of the trace's way
  if (opt.trace.empty()) {
    const int patches = state.patches_left;
    advance_trial(model, condition, state, opt.max_steps, classifier);
    result = trial_result(state, patches, classifier);
  } else {
    // Ctrl-C during a long traced run: stop, and leave no temporary behind (exit 130).
    InterruptGuard interrupt;
    struct Stopped {};
    AtomicFile trace(opt.trace);
    trace_on_stdout = trace.to_standard_output();
    // A FIFO whose reader goes away: the write fails with EPIPE and is reported, rather than
    // SIGPIPE ending the process without a word. (Standard output keeps the shell's convention.)
    if (trace.writes_through() && !trace_on_stdout) std::signal(SIGPIPE, SIG_IGN);
    std::ostream& o = trace.stream();
    o << trace_csv_header();
    const auto& w = model.wiring();
    auto row = [&](const ForagerState& s) {
      if ((s.step & 0x3FF) == 0 && interrupt.flag().load(std::memory_order_relaxed))
        throw Stopped{};
      if ((s.step & 0x3FF) == 0 && !o) trace.commit();  // a failed write: report it now
      write_trace_row(o, s, w);
    };
    row(state);
    try {
      const int patches = state.patches_left;
      advance_trial(model, condition, state, opt.max_steps, classifier, row);
      result = trial_result(state, patches, classifier);
    } catch (const Stopped&) {
      std::cerr << "unstuck: interrupted by " << signal_label(interrupt.signal()) << " at step "
                << state.step << "; "
                << (trace.writes_through()
                        ? "the trace written to " + opt.trace + " so far is incomplete\n"
                        : "no trace written (" + opt.trace + " is as it was)\n");
      return kInterruptedStatus;
    }
    trace.commit();
  }
  result.seed = seed;
  std::ostream& out = trace_on_stdout ? std::cerr : std::cout;
  out << "condition      " << condition.name() << "\n"
      << "trial          " << opt.trial << " (experiment seed " << opt.seed << ", trial seed "
      << seed << ")\n"
      << "start          x " << start.x << ", y " << start.y << ", heading " << start_heading
      << " rad (" << starts_name(starts) << " starts, start seed "
      << start_seed(opt.seed, condition, opt.trial, starts) << ")\n"
      << "found all      " << (result.found_all ? "yes" : "no") << "\n"
      << "steps          " << result.steps << "\n"
      << "patches eaten  " << result.patches_eaten << " of " << food_patches << "\n";
  if (!result.found_all) {
    out << "failure        " << failure_name(result.failure);
    if (classifier.samples() > 0) {
      out << " (last " << classifier.samples() << " steps: within a " << classifier.extent()
          << " u box, " << classifier.turns() << " net turns, " << classifier.returns()
          << " returns to their first pose)";
    }
    out << "\n";
  }
  if (result.failure == Failure::numerical) out << "fault step     " << result.fault_step << "\n";
  out << "end            x " << state.position.x << ", y " << state.position.y << ", stasis "
      << state.stasis.level() << ", cyclic " << state.cycle.level() << "\n";
  if (!opt.trace.empty()) out << "trace          " << opt.trace << "\n";
  if (!opt.figure.empty())
    write_trial_figure(model, condition, opt.seed, opt.trial, starts, opt.max_steps, opt.figure,
                       out);
  return 0;
}

namespace {

// "tau_s: expected ..." from a params validate() becomes "--tau-s: expected ...".
// `prefix` goes before the name: "recurrence-" makes "lag: ..." "--recurrence-lag: ...".
[[noreturn]] void rethrow_as_flag(const InvalidInput& e, const std::string& prefix = "") {
  std::string message = e.what();
  const std::size_t colon = message.find(':');
  std::string name = message.substr(0, colon);
  for (char& c : name) c = c == '_' ? '-' : c;
  throw InvalidInput("--" + (name == "dt" ? "" : prefix) + name + message.substr(colon));
}

// alpha_tau * dt <= 1 ties --alpha-tau to --dt: blame the flag that was given (both if both
// were), with the value the user wrote, rather than always --alpha-tau.
void check_step_products(const CycleParams& c, double dt, const DetectOptions& opt) {
  if (!(std::isfinite(dt) && dt > 0 && std::isfinite(c.alpha_tau) && c.alpha_tau >= 0) ||
      c.alpha_tau * dt <= 1.0)
    return;  // in range, or one of them is wrong alone: validate() names it
  if (opt.dt && !opt.alpha_tau)
    require(false, "--dt",
            "a step with alpha_tau*dt <= 1 (alpha_tau is " + format_double(c.alpha_tau) +
                " /s; --alpha-tau sets it)",
            dt);
  if (opt.dt && opt.alpha_tau)
    throw InvalidInput("--alpha-tau, --dt: expected alpha_tau*dt <= 1, got --alpha-tau " +
                       format_double(c.alpha_tau) + " and --dt " + format_double(dt));
}

// --fit: the detectors fitted to the normal-running log (the input's columns), the report on
// standard error, the fitted tables to --write-detectors (or to standard output when there is
// no input to run them on).
DetectorParams fit_for_detect(const DetectOptions& opt, double dt) {
  if (!opt.detection_time)
    throw InvalidInput(
        "--detection-time: expected a time in seconds with --fit (how soon a "
        "stream that stops changing must be flagged)");
  FitOptions fo;
  fo.detection_time = *opt.detection_time;
  fo.false_alarm_rate = opt.false_alarm_rate;
  try {
    fo.validate(dt);
  } catch (const InvalidInput& e) {
    std::string m = e.what();
    for (const auto& [key, flag] :
         {std::pair{"detection_time", "--detection-time"},
          std::pair{"false_alarm_rate", "--false-alarm-rate"}, std::pair{"dt", "--dt"}}) {
      if (m.rfind(std::string(key) + ":", 0) == 0)
        throw InvalidInput(flag + m.substr(std::string(key).size()));
    }
    throw;
  }
  // Checked before anything is written: the tables must not replace the logs or the levels.
  const NamedPath inputs[] = {{"--fit", opt.fit}, {"input", opt.input}};
  const NamedPath outputs[] = {{"--write-detectors", opt.write_detectors},
                               {"--output", opt.output}};
  refuse_overlapping_paths(inputs, outputs);
  SensorLog log;
  {
    InputFile in(opt.fit, "--fit file");
    log = read_sensor_log(in.stream(), in.name(), {opt.sensors, opt.reward}, std::cerr);
  }
  const std::size_t n = log.sensors.size();
  const Recording r{log.values, log.reward};
  FitResult f;
  try {
    f = fit_detectors({&r, 1}, n, dt, fo);
  } catch (const InvalidInput& e) {
    throw InvalidInput(opt.fit + ": " + e.what());
  }
  const FitReport& rep = f.report;
  auto pct = [](double share) {
    char b[32];
    std::snprintf(b, sizeof b, "%.3g %%", 100.0 * share);
    return std::string(b);
  };
  std::ostringstream summary;
  summary << "fitted to " << r.reward.size() << " steps of " << n << " sensors in " << opt.fit
          << " (dt " << format_double(dt) << " s, detection time "
          << format_double(fo.detection_time) << " s); held-out false alarms "
          << pct(rep.held_out.any.rate) << " (95 % interval " << pct(rep.held_out.any.low) << " to "
          << pct(rep.held_out.any.high) << ") of " << rep.held_out.any.steps << " steps, budget "
          << pct(rep.budget) << "; longest lap the interval detector "
          << "sees " << format_double(rep.longest_cycle) << " s";
  std::cerr << "unstuck: " << summary.str() << "\n";
  if (!rep.reached)
    std::cerr << "unstuck: warning: the fit misses its budget: " << rep.message << "\n";
  std::string table = "# unstuck detect --fit: " + summary.str() + "\n";
  if (!rep.reached) table += "# WARNING, the fit misses its budget: " + rep.message + "\n";
  table += "dt = " + format_double(dt) + "  # the stream's step [s] the constants fit\n\n";
  table += detectors_to_toml(f.params);
  if (!opt.write_detectors.empty()) {
    AtomicFile file(opt.write_detectors);
    file.stream() << table;
    file.commit();
  } else if (opt.input.empty()) {
    std::cout << table;
  }
  return f.params;
}

}  // namespace

int detect(const DetectOptions& opt) {
  DetectorParams p = paper_scenario().detectors;
  const double scenario_dt = paper_scenario().dt;
  p.dt = opt.dt.value_or(scenario_dt);
  auto set = [](double& field, const std::optional<double>& v) {
    if (v) field = *v;
  };
  if (!opt.fit.empty()) {
    p = fit_for_detect(opt, p.dt);
  } else {
    for (const auto& [given, flag] :
         {std::pair{opt.detection_time.has_value(), "--detection-time"},
          std::pair{!opt.write_detectors.empty(), "--write-detectors"}}) {
      if (given) throw InvalidInput(std::string(flag) + ": expected --fit NORMAL.csv with it");
    }
  }
  if (opt.input.empty() && opt.fit.empty())
    throw InvalidInput("input: expected a sensor log CSV (or --fit NORMAL.csv)");
  set(p.stasis.k1, opt.k1);
  set(p.stasis.k2, opt.k2);
  set(p.stasis.tau_s, opt.tau_s);
  set(p.cycle.alpha_tau, opt.alpha_tau);
  set(p.cycle.k3, opt.k3);
  set(p.cycle.k4, opt.k4);
  set(p.cycle.window, opt.window);
  set(p.gate.w_max, opt.w_max);
  set(p.gate.tau_sigma, opt.tau_sigma);
  set(p.gate.lambda, opt.lambda);
  check_step_products(p.cycle, p.dt, opt);
  if (opt.recurrence_slots) p.recurrence.slots = *opt.recurrence_slots;
  if (opt.recurrence_stride) p.recurrence.stride = *opt.recurrence_stride;
  set(p.recurrence.lag, opt.recurrence_lag);
  set(p.recurrence.tolerance, opt.recurrence_tolerance);
  set(p.recurrence.excursion, opt.recurrence_excursion);
  set(p.recurrence.growth, opt.recurrence_growth);
  set(p.recurrence.decay, opt.recurrence_decay);
  CycleDetectorKind cycle = CycleDetectorKind::interval;
  if (opt.cycle_detector == "recurrence")
    cycle = CycleDetectorKind::recurrence;
  else if (opt.cycle_detector != "interval")
    throw InvalidInput("--cycle-detector: expected interval or recurrence, got '" +
                       opt.cycle_detector + "'");
  try {
    p.stasis.validate(p.dt);
    p.cycle.validate(p.dt);
    p.gate.validate();
  } catch (const InvalidInput& e) {
    rethrow_as_flag(e);
  }
  // The recurrence constants are checked where they are used or given: the ring's memory
  // depends on --dt, and a log at 1 kHz is no reason to refuse the interval detector.
  const bool recurrence_given = opt.recurrence_slots || opt.recurrence_stride ||
                                opt.recurrence_lag || opt.recurrence_tolerance ||
                                opt.recurrence_excursion || opt.recurrence_growth ||
                                opt.recurrence_decay;
  if (cycle == CycleDetectorKind::recurrence || recurrence_given) {
    try {
      p.recurrence.validate(p.dt);
    } catch (const InvalidInput& e) {
      rethrow_as_flag(e, "recurrence-");
    }
  }

  if (opt.input.empty()) return 0;
  const NamedPath inputs[] = {{"input", opt.input}};
  const NamedPath outputs[] = {{"--output", opt.output}};
  refuse_overlapping_paths(inputs, outputs);
  InputFile in(opt.input, "input file");
  std::unique_ptr<AtomicFile> file;
  auto open_output = [&]() -> std::ostream& {
    if (opt.output.empty()) return std::cout;
    file = std::make_unique<AtomicFile>(opt.output);
    return file->stream();
  };
  // Ctrl-C on a long log: stop reading, and leave no temporary (nor a half-written OUT) behind.
  InterruptGuard interrupt;
  const long long rows = detect_log(in.stream(), in.name(), {opt.sensors, opt.reward}, p,
                                    open_output, std::cerr, cycle, &interrupt.flag());
  if (interrupt.flag().load()) {
    std::cerr << "unstuck: interrupted by " << signal_label(interrupt.signal()) << " after "
              << rows << " rows; "
              << (file ? (file->writes_through() ? opt.output + " is incomplete"
                                                 : opt.output + " is as it was")
                       : std::string("the output so far is incomplete"))
              << "\n";
    return kInterruptedStatus;
  }
  if (file) file->commit();
  return 0;
}

int scenario(const ScenarioOptions& opt) {
  if (!opt.write.empty()) {
    AtomicFile file(opt.write);
    file.stream() << scenario_to_toml(apply_settings(paper_scenario(), opt.settings));
    file.commit();
    (file.to_standard_output() ? std::cerr : std::cout)
        << "wrote the built-in paper scenario" << (opt.settings.empty() ? "" : " with")
        << set_flags(opt.settings) << " to " << opt.write << "\n";
    return 0;
  }
  std::vector<std::string> defaults;
  const Scenario s = load_scenario(opt.check, &defaults);
  warn_unreachable_patches(s, opt.check, std::cerr);
  try {
    ForagerModel(s).require_recurrence();
  } catch (const InvalidInput& e) {
    std::cerr << "unstuck: warning: " << opt.check << ": " << e.what()
              << "; the conditions gated by the recurrence detector will be refused\n";
  }
  if (!defaults.empty()) {
    // Not an error (a file may state only what it changes), but never silent: a file cut
    // short shows here as the sections it lost.
    std::cerr << "unstuck: note: " << opt.check << " leaves out " << defaults.size()
              << (defaults.size() == 1 ? " key" : " keys")
              << ", which keep the built-in paper scenario's values:";
    for (const std::string& k : defaults) std::cerr << " " << k;
    std::cerr << "\n";
  }
  std::cout << opt.check << ": valid scenario (" << s.arena.patches.size() << " patches, "
            << s.arena.barriers.size() << " barriers, " << s.network.neurons.size()
            << " neurons)\n";
  return 0;
}

int conditions(const ConditionsOptions& opt) {
  if (opt.json) {
    std::cout << conditions_to_json().dump(2) << "\n";
    return 0;
  }
  // One row of text cells per condition, under the header; the text columns are as wide as
  // their widest cell, the paper's columns (found all of trials, mean and sd of the steps)
  // right-aligned.
  std::vector<std::vector<std::string>> rows = {{"condition", "strategy", "gate", "inject", "noise",
                                                 "stream", "timeline", "paper", "mean", "sd"}};
  for (const ConditionDef& d : condition_table()) {
    const std::string gate = d.gate_fixed                             ? "fixed"
                             : d.gate_stasis && d.gate_cyclic         ? "stasis+cyclic"
                             : d.gate_stasis && d.gate_recurrence     ? "stasis+recurrence"
                             : d.gate_stasis                          ? "stasis"
                             : d.strategy == Strategy::reward_timeout ? "timeout"
                                                                      : "shut";
    const std::string found =
        d.paper ? std::to_string(d.paper->found_all) + "/" + std::to_string(d.paper->trials) : "-";
    rows.push_back({std::string(d.name), std::string(strategy_name(d.strategy)), gate,
                    d.inject ? "yes" : "no", d.motor_noise ? "yes" : "no",
                    std::to_string(d.stream), d.timeline ? "yes" : "no", found,
                    thousands(d.paper ? d.paper->mean : std::nullopt),
                    thousands(d.paper ? d.paper->sd : std::nullopt)});
  }
  // Left-aligned: the three names and the two yes/no columns; the rest right-aligned.
  constexpr std::array<int, 10> kMinWidth = {0, 0, 0, 6, 5, 6, 8, 7, 7, 7};
  constexpr std::array<bool, 10> kLeft = {true, true, true, true, true,
                                          false, false, false, false, false};
  std::array<std::size_t, 10> width{};
  for (std::size_t k = 0; k < width.size(); ++k) {
    width[k] = static_cast<std::size_t>(kMinWidth[k]);
    for (const auto& r : rows) width[k] = std::max(width[k], r[k].size());
  }
  for (const auto& r : rows) {
    std::string line;
    for (std::size_t k = 0; k < r.size(); ++k) {
      const std::string pad(width[k] - r[k].size(), ' ');
      line += (k == 0 ? "" : k == 7 ? " | " : " ") + (kLeft[k] ? r[k] + pad : pad + r[k]);
    }
    std::cout << line << "\n";
  }
  std::cout << "\ngate: what sets the weight of the injection synapses: fixed "
               "(conditions.random_weight),\ngate_weight() of the stasis level (and the cyclic "
               "or the recurrence\nlevel), or shut (0). stream: the trials' seed slot, "
               "derive_seed(seed, stream, trial).\npaper: the paper's Table 1, where it ran the "
               "condition.\n";
  return 0;
}

int arena(const ArenaOptions& opt) {
  const std::optional<ArenaFamily> family = parse_arena_family(opt.family);
  if (!family)
    throw InvalidInput("--family: unknown arena family '" + opt.family + "' (expected one of " +
                       arena_family_choices() + ")");
  // A failed check throws ArenaCheckFailed, a bug and not bad input: exit status 1.
  const Scenario s = generate_arena(*family, opt.seed);
  const std::string command = "unstuck arena --family " + opt.family +
                              (*family == ArenaFamily::paper
                                   ? std::string()
                                   : " --seed " + std::to_string(opt.seed));
  AtomicFile file(opt.write);
  file.stream() << "# Written by: " + command + "\n" + scenario_to_toml(s);
  file.commit();
  // With the scenario on standard output (--write -), the note goes to stderr, out of its way.
  (file.to_standard_output() ? std::cerr : std::cout)
      << "wrote arena family " << opt.family
      << (*family == ArenaFamily::paper ? std::string(" (the built-in arena)")
                                        : ", seed " + std::to_string(opt.seed))
      << " (" << s.arena.barriers.size() << " barriers, " << s.arena.patches.size()
      << " patches) to " << opt.write << "\n";
  return 0;
}

}  // namespace unstuck::cli
