// `unstuck benchmark`: every condition on arenas drawn from families (docs/benchmark.md).
//
// Each arena is an ordinary reproduce experiment: the trials of (arena, condition) are exactly
// those of `unstuck reproduce --scenario DIR/arenas/FILE --seed S --trials T --max-steps M
// --conditions C`. Its journal is an ordinary reproduce journal, DIR/journal/arena-K.jsonl,
// beside DIR/journal/benchmark.json, the benchmark's settings; arenas run in parallel, one per
// worker thread (run_benchmark_arenas, in the core). Whole results (DIR/arenas/*.toml,
// DIR/benchmark.html, DIR/benchmark.json last) appear only on completion, and the journal
// directory then goes. This file holds the command's flags, terminal and files; the settings'
// checks and the arenas are src/app/benchmark_setup.hpp's.
#include "unstuck/benchmark.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <stdexcept>

#include "atomic_file.hpp"
#include "benchmark_json.hpp"
#include "benchmark_report.hpp"
#include "benchmark_setup.hpp"
#include "commands.hpp"
#include "figures.hpp"
#include "input_file.hpp"
#include "interrupt.hpp"
#include "journal.hpp"
#include "journaled_run.hpp"
#include "progress.hpp"
#include "replay.hpp"
#include "view.hpp"
#include "results_json.hpp"
#include "run_lock.hpp"
#include "scenario_toml.hpp"
#include "unstuck/arena_families.hpp"
#include "unstuck/error.hpp"

namespace unstuck::cli {

namespace {

constexpr const char* kJournalDir = "journal";
constexpr const char* kHeaderName = "benchmark.json";

bool given(const BenchmarkOptions& o, const std::string& flag) {
  return std::find(o.given_flags.begin(), o.given_flags.end(), flag) != o.given_flags.end();
}

std::string joined(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& s : items) out += (out.empty() ? "" : ",") + s;
  return out;
}

// --resume DIR: takes DIR's lock, reads the header and takes from it what the command line
// left unset; what it set must be the journal's.
void adopt_benchmark_journal(BenchmarkOptions& o, std::optional<RunLock>& lock) {
  const std::filesystem::path dir = o.resume;
  if (given(o, "--out") && std::filesystem::path(o.out) != dir)
    throw InvalidInput("--out: conflicts with --resume " + o.resume +
                       " (a resumed benchmark writes its results to the journal's directory)");
  const std::filesystem::path path = dir / kJournalDir / kHeaderName;
  auto no_journal = [&] {
    throw InvalidInput("--resume: no benchmark journal " + path.string() +
                       (std::filesystem::exists(dir / "benchmark.json")
                            ? " (the benchmark in that directory is complete)"
                            : " (expected the output directory of an interrupted benchmark)"));
  };
  if (!std::filesystem::is_directory(dir)) no_journal();
  lock.emplace(dir, "--resume");
  if (!std::filesystem::exists(path)) no_journal();
  const std::string where = path.string();
  const BenchmarkSettings j = read_benchmark_journal_header(path);
  auto adopt = [&](const char* flag, auto& mine, const auto& theirs, auto text) {
    if (!given(o, flag)) {
      mine = theirs;
    } else if (mine != theirs) {
      throw InvalidInput(std::string(flag) + ": the journal " + where + " was written with " +
                         text(theirs) + ", this run has " + text(mine) +
                         " (a journal is only resumed by the same benchmark)");
    }
  };
  auto number = [](const auto& v) { return std::to_string(v); };
  adopt("--seed", o.seed, j.seed, number);
  adopt("--families", o.families, j.families, joined);
  adopt("--arenas", o.arenas, j.arenas, number);
  adopt("--trials", o.trials, j.trials, number);
  adopt("--max-steps", o.max_steps, j.max_steps, number);
  adopt("--conditions", o.conditions, j.conditions, joined);
  adopt("--set", o.settings, j.settings, [](const std::vector<std::string>& v) {
    return v.empty() ? std::string("no --set") : "--set " + joined(v);
  });
  o.out = o.resume;
}

std::string percent(double rate) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f %%", 100.0 * rate);
  return text;
}

void print_summary(std::ostream& o, const BenchmarkOutcome& b) {
  char line[256];
  // Numerical faults first: a diverging scenario must not pass for one where nothing was found.
  for (const auto& arena_rows : b.rows) {
    for (const BenchmarkRow& r : arena_rows) {
      if (r.numerical == 0) continue;
      o << "warning: " << r.numerical << " of " << r.trials << " trials of " << r.condition.name()
        << " on " << arena_family_name(r.arena.family) << " arena " << r.arena.seed
        << " ended in a numerical fault (a non-finite state; 'numerical' in "
        << "benchmark.json's rows)\n";
    }
  }
  o << "Found all food, mean over arenas of found/trials (95 % bootstrap interval over arenas); "
       "mean rank (1 = best)\n";
  std::snprintf(line, sizeof line, "  %-16s %9s %21s %9s\n", "condition", "found all", "interval",
                "rank");
  o << line;
  for (const BenchmarkConditionSummary& s : b.summary.overall) {
    const std::string interval = percent(s.interval.low) + " - " + percent(s.interval.high);
    std::snprintf(line, sizeof line, "  %-16s %9s %21s %9.2f\n",
                  std::string(s.condition.name()).c_str(), percent(s.found_all_rate).c_str(),
                  interval.c_str(), s.mean_rank);
    o << line;
  }
  for (const BenchmarkFamilySummary& f : b.summary.families) {
    o << "\n  " << arena_family_name(f.family) << " (" << f.conditions.front().arenas
      << (f.conditions.front().arenas == 1 ? " arena)\n" : " arenas)\n");
    for (const BenchmarkConditionSummary& s : f.conditions) {
      const std::string interval = percent(s.interval.low) + " - " + percent(s.interval.high);
      std::snprintf(line, sizeof line, "  %-16s %9s %21s %9.2f\n",
                    std::string(s.condition.name()).c_str(), percent(s.found_all_rate).c_str(),
                    interval.c_str(), s.mean_rank);
      o << line;
    }
  }
  if (b.summary.friedman) {
    const FriedmanResult& f = *b.summary.friedman;
    std::snprintf(line, sizeof line,
                  "\nFriedman test over %d arenas, %d conditions: chi-squared %.3f, df %.0f, p "
                  "%.3g\n",
                  f.blocks, f.treatments, f.statistic, f.df, f.p);
    o << line;
  }
  if (!b.summary.pairs.empty()) {
    o << "Wilcoxon signed-rank tests on the arenas' found-all rates (two-sided, Holm-adjusted)\n";
    std::snprintf(line, sizeof line, "  %-16s %-16s %4s %9s %9s %11s %11s\n", "a", "b", "n", "W+",
                  "W-", "p", "p (Holm)");
    o << line;
    for (const BenchmarkPairTest& t : b.summary.pairs) {
      std::snprintf(line, sizeof line, "  %-16s %-16s %4d %9.1f %9.1f %11.3g %11.3g\n",
                    std::string(t.a.name()).c_str(), std::string(t.b.name()).c_str(), t.test.n,
                    t.test.w_plus, t.test.w_minus, t.test.p, t.p_holm);
      o << line;
    }
  }
}

// DIR/figures/ID.svg and .png, and the PNG for the page.
render::ReportFigure write_benchmark_figure(const render::FigureSpec& f,
                                            const std::filesystem::path& dir) {
  constexpr double kPngScale = 2.0;  // as the reproduce figures: sharp on HiDPI screens
  render::ReportFigure out{f.id, f.title, f.caption, {}, f.width, {}, {}};
  write_file_atomically(dir / "figures" / (f.id + ".svg"),
                        render::render_svg(f.draw, f.width, f.height));
  out.png = render::render_png(f.draw, f.width, f.height, kPngScale);
  write_file_atomically(dir / "figures" / (f.id + ".png"), out.png);
  std::cout << "figure " << (dir / "figures" / (f.id + ".svg")).string() << "\n";
  return out;
}

// The figures and benchmark.html. A family's path figure is the typical trial (typical_trial)
// of the paper's stasis+cyclic, or of the last condition run without it, in its first arena.
void write_benchmark_report(const BenchmarkOutcome& b, const std::vector<PreparedArena>& arenas,
                            const std::vector<ExperimentResult>& results,
                            const std::filesystem::path& dir, const std::string& command) {
  std::filesystem::create_directories(dir / "figures");
  std::vector<render::ReportFigure> figures;
  figures.push_back(write_benchmark_figure(render::benchmark_rates_figure(b), dir));
  std::size_t shown = b.conditions.size() - 1;
  for (std::size_t c = 0; c < b.conditions.size(); ++c) {
    if (b.conditions[c].name() == "stasis+cyclic") shown = c;
  }
  for (ArenaFamily f : b.families) {
    figures.push_back(write_benchmark_figure(render::benchmark_survival_figure(b, f), dir));
    std::size_t k = 0;
    while (b.arenas[k].family != f) ++k;
    const ConditionResult& cr = results[k].conditions[shown];
    const int trial = render::typical_trial(cr);
    const TrialResult& t = cr.runs[static_cast<std::size_t>(trial)];
    const ForagerModel& model = *arenas[k].model;
    const render::PathRecord record = record_trial(
        model, cr.condition,
        make_trial_state(model, b.seed, cr.condition, trial, Starts::independent), b.max_steps,
        t.steps);
    const std::string family(arena_family_name(f));
    const std::string name(cr.condition.def().label);
    const std::string caption =
        name + " trial " + std::to_string(trial) + " in " + b.arena_files[k] +
        " (its typical trial there), benchmark seed " + std::to_string(b.seed) + ", trial seed " +
        std::to_string(t.seed) + ". " + render::outcome_text(record, t, b.max_steps) +
        " Replay: unstuck run --scenario " + b.arena_files[k] + " --condition " +
        std::string(cr.condition.name()) + " --seed " + std::to_string(b.seed) + " --trial " +
        std::to_string(trial) + " --max-steps " + std::to_string(b.max_steps) + ".";
    figures.push_back(write_benchmark_figure(
        render::path_figure(model, record, "path-" + family,
                            "Path of " + name + " in a " + family + " arena", caption),
        dir));
    // Its replay (docs/viewer.md), linked under the figure.
    const std::string flags = " --scenario " + render::shell_word(b.arena_files[k]);
    const std::string page = "replays/path-" + family + ".html";
    figures.back().replay_command = render::view_command(
        cr.condition, b.seed, trial, Starts::independent, b.max_steps, flags, page);
    write_replay_page(model,
                      render::record_replay(model, cr.condition, b.seed, trial, Starts::independent,
                                            b.max_steps, flags),
                      b.arena_files[k], figures.back().replay_command, dir / page);
    figures.back().replay = page;
  }
  write_file_atomically(dir / "benchmark.html", render::benchmark_html(b, command, figures));
}

}  // namespace

int benchmark(const BenchmarkOptions& options) {
  BenchmarkOptions opt = options;
  std::optional<RunLock> lock;  // held until the journal is gone (declared first, freed last)
  if (!opt.resume.empty()) adopt_benchmark_journal(opt, lock);

  // Everything is checked, and every arena drawn, before anything is written.
  BenchmarkSettings settings;
  settings.families = opt.families;
  settings.arenas = opt.arenas;
  settings.trials = opt.trials;
  settings.max_steps = opt.max_steps;
  settings.seed = opt.seed;
  settings.conditions = opt.conditions;
  settings.settings = opt.settings;
  settings.lanes = opt.lanes;
  const PreparedBenchmark prepared = prepare_benchmark(settings, "--");
  const ExperimentConfig& config = prepared.config;
  settings.conditions.clear();
  for (Condition c : config.conditions) settings.conditions.emplace_back(c.name());
  const std::vector<PreparedArena>& arenas = prepared.arenas;

  make_output_directory(opt.out, "--out");
  check_run_outputs(opt.out, "--out", {"benchmark.json", "benchmark.html"}, {"figures", "arenas"});
  if (!lock) lock.emplace(opt.out, "--out");
  const std::filesystem::path dir = opt.out, journal_dir = dir / kJournalDir;
  const std::filesystem::path header_path = journal_dir / kHeaderName;
  const bool resumed = !opt.resume.empty();
  if (!resumed) {
    if (std::filesystem::exists(header_path))
      throw InvalidInput("--out: " + dir.string() +
                         " holds the journal of an unfinished benchmark (" + journal_dir.string() +
                         "); finish it with --resume " + dir.string() + ", or delete " +
                         journal_dir.string() + " to start over");
    std::filesystem::remove_all(journal_dir);  // arena journals of no benchmark
    std::filesystem::create_directories(journal_dir);
    write_file_atomically(header_path, benchmark_journal_header(settings).dump(2) + "\n");
  }
  const std::string resume_hint = "unstuck benchmark --resume " + opt.out;

  // Each arena's journal: read back on resume (and checked against this arena's experiment),
  // else started afresh.
  std::vector<std::optional<ExperimentJournal>> journals(arenas.size());
  long long before = 0;
  for (std::size_t k = 0; k < arenas.size(); ++k) {
    const std::filesystem::path path = journal_dir / ("arena-" + std::to_string(k) + ".jsonl");
    const JournalHeader header = journal_header(config, arenas[k].hash);
    if (resumed && std::filesystem::exists(path) && journal_records_a_run(path)) {
      journals[k].emplace(ExperimentJournal::resume(path, header, read_journal(path)));
      before += journals[k]->finished_before();
    } else {
      journals[k].emplace(ExperimentJournal::start(path, header));
    }
  }

  const long long per_arena =
      static_cast<long long>(config.conditions.size()) * static_cast<long long>(config.trials);
  const long long total = per_arena * static_cast<long long>(arenas.size());
  std::cout << "unstuck benchmark: " << arenas.size() << " arenas (" << joined(opt.families)
            << "), " << config.conditions.size() << " conditions x " << config.trials
            << " trials, seed " << config.seed << ", step limit " << config.max_steps << "\n";
  if (before > 0)
    std::cout << "resuming: " << before << " trials already journaled in " << journal_dir.string()
              << "\n";
  std::cout << "\n" << std::flush;

  std::vector<ExperimentResult> results;
  long long finished_now = 0, steps_now = 0;
  std::string failure;
  const auto started = std::chrono::steady_clock::now();
  int signal = 0;
  {
    InterruptGuard interrupt;
    ProgressLine progress(std::cerr, stderr_is_terminal(), total, before);
    BenchmarkHooks hooks;
    hooks.stop = &interrupt.flag();
    // The core calls every arena's on_trial serialised: the progress line needs no lock.
    hooks.arena = [&](std::size_t k) {
      return journals[k]->hooks(
          interrupt.flag(), [&progress](const TrialResult& r) { progress.trial_done(r.steps); });
    };
    try {
      results = run_benchmark_arenas(prepared.run_arenas(), config, opt.threads, hooks);
    } catch (const std::exception& e) {
      failure = e.what();
    }
    progress.clear();
    for (auto& j : journals) {
      if (failure.empty() && !j->error().empty()) failure = j->error();
      j->sync();
      finished_now += j->finished_now();
      steps_now += j->steps_now();
    }
    signal = interrupt.signal();
  }
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  const long long done = before + finished_now;
  if (!failure.empty()) {
    std::cerr << "unstuck: error: " << failure << "\nunstuck: the journal " << journal_dir.string()
              << " was kept (" << done << " of " << total
              << " trials done); once the cause is fixed, finish the benchmark with: "
              << resume_hint << "\n";
    return 1;
  }
  if (!benchmark_complete(results)) {
    std::cerr << "unstuck: interrupted by " << signal_label(signal) << ": " << done << " of "
              << total << " trials done (" << finished_now << " in this session), journaled in "
              << journal_dir.string() << "\nunstuck: "
              << (std::filesystem::exists(dir / "benchmark.json")
                      ? "the results of the benchmark before it in " + dir.string() +
                            " are as they were"
                      : std::string("no benchmark.json was written"))
              << "; finish the benchmark with: " << resume_hint << "\n";
    return kInterruptedStatus;
  }

  const BenchmarkOutcome b = benchmark_outcome(prepared.run_arenas(), results, config,
                                               prepared.families, opt.arenas, wall);
  print_summary(std::cout, b);

  // The previous benchmark's results go only now, benchmark.json first and last back: DIR
  // holds one benchmark's files, and benchmark.json only when they are all there.
  try {
    for (const char* name : {"benchmark.json", "benchmark.html"})
      std::filesystem::remove(dir / name);
    for (const char* sub : {"arenas", "figures"}) {
      std::error_code ec;
      if (!std::filesystem::is_directory(dir / sub, ec)) continue;
      std::vector<std::filesystem::path> old;
      for (const auto& entry : std::filesystem::directory_iterator(dir / sub)) {
        const std::filesystem::path ext = entry.path().extension();
        if ((ext == ".toml" || ext == ".svg" || ext == ".png") && !entry.is_directory())
          old.push_back(entry.path());
      }
      for (const std::filesystem::path& p : old) std::filesystem::remove(p);
    }
    std::filesystem::create_directories(dir / "arenas");
    for (const PreparedArena& a : arenas) write_file_atomically(dir / "arenas" / a.file, a.toml);
    write_benchmark_report(b, arenas, results, dir, opt.command_line);
    write_file_atomically(dir / "benchmark.json",
                          benchmark_to_json(b, opt.command_line).dump(2) + "\n");
  } catch (const std::exception& e) {
    // Every trial is journaled: once the cause is fixed, --resume writes the outputs.
    std::cerr << "unstuck: error: " << e.what() << "\nunstuck: the journal " << journal_dir.string()
              << " was kept (" << done << " of " << total
              << " trials done); once the cause is fixed, finish the benchmark with: "
              << resume_hint << "\n";
    return 1;
  }
  for (auto& j : journals) j->close();
  std::error_code ignored;
  std::filesystem::remove_all(journal_dir, ignored);
  std::cout << "\n"
            << b.total_steps << " steps (" << steps_now << " simulated in this session) in " << wall
            << " s";
  if (before > 0) std::cout << " (" << before << " trials came from the journal)";
  std::cout << "\nresults: " << (dir / "benchmark.json").string() << ", "
            << (dir / "benchmark.html").string() << "\n";
  return 0;
}

}  // namespace unstuck::cli
