// `unstuck benchmark`: every condition on arenas drawn from families (docs/benchmark.md).
//
// Each arena is an ordinary reproduce experiment: the trials of (arena, condition) are exactly
// those of `unstuck reproduce --scenario DIR/arenas/FILE --seed S --trials T --max-steps M
// --conditions C`. Its journal is an ordinary reproduce journal, DIR/journal/arena-K.jsonl,
// beside DIR/journal/benchmark.json, the benchmark's settings; arenas run in parallel, one per
// worker thread. Whole results (DIR/arenas/*.toml, DIR/benchmark.html, DIR/benchmark.json last)
// appear only on completion, and the journal directory then goes.
#include "unstuck/benchmark.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <thread>

#include "atomic_file.hpp"
#include "benchmark_json.hpp"
#include "benchmark_report.hpp"
#include "commands.hpp"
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

using json = nlohmann::ordered_json;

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

std::vector<ArenaFamily> families_or_throw(const std::vector<std::string>& names) {
  std::vector<ArenaFamily> out;
  for (const std::string& name : names) {
    const std::optional<ArenaFamily> f = parse_arena_family(name);
    if (!f)
      throw InvalidInput("--families: unknown arena family '" + name + "' (expected " +
                         arena_family_choices() + ")");
    if (std::find(out.begin(), out.end(), *f) != out.end())
      throw InvalidInput("--families: expected each family once, got '" + name + "' twice");
    out.push_back(*f);
  }
  if (out.empty()) throw InvalidInput("--families: expected at least one arena family");
  return out;
}

// The benchmark's settings as DIR/journal/benchmark.json records them.
json header_json(const BenchmarkOptions& o) {
  return {{"unstuck_benchmark_journal", 1},
          {"seed", o.seed},
          {"families", o.families},
          {"arenas", o.arenas},
          {"trials", o.trials},
          {"max_steps", o.max_steps},
          {"conditions", o.conditions},
          {"settings", o.settings}};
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
  json h;
  try {
    h = json::parse(read_input_file(path.string(), "benchmark journal header", 1 << 20));
  } catch (const json::exception& e) {
    throw InvalidInput(path.string() + ": malformed benchmark journal header (" + e.what() + ")");
  }
  const std::string where = path.string();
  auto field = [&](const char* key) -> const json& {
    if (!h.is_object() || !h.contains(key))
      throw InvalidInput(where + ": missing key '" + std::string(key) + "'");
    return h[key];
  };
  if (field("unstuck_benchmark_journal") != 1)
    throw InvalidInput(where + ": 'unstuck_benchmark_journal': expected 1");
  try {
    BenchmarkOptions j;
    j.seed = field("seed").get<std::uint64_t>();
    j.families = field("families").get<std::vector<std::string>>();
    j.arenas = field("arenas").get<int>();
    j.trials = field("trials").get<int>();
    j.max_steps = field("max_steps").get<long long>();
    j.conditions = field("conditions").get<std::vector<std::string>>();
    j.settings = field("settings").get<std::vector<std::string>>();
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
  } catch (const json::exception& e) {
    throw InvalidInput(where + ": malformed benchmark journal header (" + e.what() + ")");
  }
  o.out = o.resume;
}

// One arena, ready to run.
struct PreparedArena {
  BenchmarkArena arena;
  std::string file;  ///< name in DIR/arenas
  std::string toml;  ///< the file's text
  std::optional<ForagerModel> model;
  std::uint64_t hash = 0;
};

std::string shell_list(const std::vector<std::string>& settings) {
  std::string out;
  for (const std::string& s : settings) out += " --set '" + s + "'";
  return out;
}

PreparedArena prepare_arena(const BenchmarkArena& a, const Scenario& base,
                            const std::vector<std::string>& settings) {
  PreparedArena p;
  p.arena = a;
  p.file = benchmark_arena_file(a);
  // A failed check throws ArenaCheckFailed, naming family and seed: a bug, exit status 1, unless
  // --set changed the scenario the family draws from (a body too large for its corridors, say):
  // then it is the settings' doing, exit 2.
  Scenario drawn;
  try {
    drawn = generate_arena(a.family, a.seed, base);
  } catch (const ArenaCheckFailed& e) {
    if (settings.empty()) throw;
    // The check's own reason, without its "a bug in the generator" (it is not one here).
    std::string why = e.what();
    const std::string marker = "validation: ";
    if (const std::size_t at = why.find(marker); at != std::string::npos)
      why = why.substr(at + marker.size());
    throw InvalidInput(shell_list(settings).substr(1) + ": the " +
                       std::string(arena_family_name(a.family)) + " family cannot draw arena " +
                       std::to_string(a.seed) + " from the scenario these settings make (" + why +
                       "); expected settings its layouts fit (docs/arenas.md)");
  }
  const std::string family(arena_family_name(a.family));
  const std::string command =
      "unstuck arena --family " + family +
      (a.family == ArenaFamily::paper ? std::string() : " --seed " + std::to_string(a.seed));
  // Without --set, the very file `unstuck arena` writes.
  p.toml = (settings.empty() ? "# Written by: " + command + "\n"
                             : "# Written by: unstuck benchmark: " + command +
                                   " from the paper scenario with" + shell_list(settings) + "\n") +
           scenario_to_toml(drawn);
  // The trials run on the file as read back, as `reproduce --scenario FILE` reads it.
  const Scenario read = scenario_from_toml(p.toml, p.file);
  p.model.emplace(read);
  p.hash = scenario_hash(scenario_to_toml(read));
  return p;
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
    const render::PathRecord record = render::record_trial(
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
  const std::vector<ArenaFamily> families = families_or_throw(opt.families);
  if (opt.arenas < 1) require(false, "--arenas", "at least 1", opt.arenas);
  ExperimentConfig config;
  config.trials = opt.trials;
  config.seed = opt.seed;
  config.threads = 1;
  config.lanes = opt.lanes;
  config.max_steps = opt.max_steps;
  config.conditions = all_conditions();  // a benchmark compares every row unless told which
  if (!opt.conditions.empty()) {
    config.conditions.clear();
    for (const std::string& name : opt.conditions)
      config.conditions.push_back(condition_or_throw(name, "--conditions"));
  }
  opt.conditions.clear();
  for (Condition c : config.conditions) opt.conditions.emplace_back(c.name());
  config.validate();
  const Scenario base = apply_settings(paper_scenario(), opt.settings);
  const std::vector<BenchmarkArena> drawn = benchmark_arenas(opt.seed, families, opt.arenas);
  std::vector<PreparedArena> arenas;
  for (const BenchmarkArena& a : drawn) arenas.push_back(prepare_arena(a, base, opt.settings));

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
    write_file_atomically(header_path, header_json(opt).dump(2) + "\n");
  }
  const std::string resume_hint = "unstuck benchmark --resume " + opt.out;

  // Each arena's journal: read back on resume (and checked against this arena's experiment),
  // else started afresh.
  std::vector<std::optional<JournalContents>> known(arenas.size());
  std::vector<std::optional<JournalWriter>> writers(arenas.size());
  long long before = 0;
  for (std::size_t k = 0; k < arenas.size(); ++k) {
    const std::filesystem::path path = journal_dir / ("arena-" + std::to_string(k) + ".jsonl");
    const JournalHeader header = journal_header(config, arenas[k].hash);
    if (resumed && std::filesystem::exists(path) && journal_records_a_run(path)) {
      known[k] = read_journal(path);
      require_same_experiment(known[k]->header, header, path.string());
      before += static_cast<long long>(known[k]->finished);
      writers[k].emplace(JournalWriter::append_to(path, header, known[k]->valid_bytes));
    } else {
      writers[k].emplace(JournalWriter::create(path, header));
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

  // The arenas in parallel, one per worker; with fewer arenas than workers, each arena's own
  // experiment gets the spare threads. Which thread runs a trial changes none of its bits.
  const int hardware = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int workers_wanted = opt.threads > 0 ? opt.threads : hardware;
  const int workers = std::max(1, std::min<int>(workers_wanted, static_cast<int>(arenas.size())));
  config.threads = std::max(1, workers_wanted / workers);
  std::vector<ExperimentResult> results(arenas.size());
  long long finished_now = 0, steps_now = 0;
  std::string failure;
  const auto started = std::chrono::steady_clock::now();
  int signal = 0;
  {
    InterruptGuard interrupt;
    ProgressLine progress(std::cerr, stderr_is_terminal(), total, before);
    std::mutex mutex;  // the progress line, the counters and `failure`
    std::atomic<std::size_t> next{0};
    auto work = [&] {
      for (;;) {
        const std::size_t k = next.fetch_add(1);
        if (k >= arenas.size() || interrupt.flag().load()) return;
        ExperimentHooks hooks;
        if (known[k]) hooks.known = [&, k](std::size_t ci, int t) { return known[k]->at(ci, t); };
        hooks.on_trial = [&, k](std::size_t ci, int t, const TrialResult& r) {
          std::lock_guard<std::mutex> hold(mutex);
          steps_now += r.steps;
          if (!failure.empty()) return;
          try {
            writers[k]->append(ci, t, r);
            ++finished_now;
          } catch (const std::exception& e) {
            failure = e.what();  // without a journal, work could be lost: stop, then fail
            interrupt.flag().store(true);
          }
          progress.trial_done(r.steps);
        };
        hooks.stop = &interrupt.flag();
        try {
          results[k] = run_experiment(*arenas[k].model, config, hooks);
        } catch (const std::exception& e) {
          std::lock_guard<std::mutex> hold(mutex);
          if (failure.empty()) failure = e.what();
          interrupt.flag().store(true);
          return;
        }
      }
    };
    std::vector<std::thread> pool;
    for (int w = 1; w < workers; ++w) pool.emplace_back(work);
    work();
    for (std::thread& t : pool) t.join();
    progress.clear();
    for (auto& w : writers) w->sync();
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
  bool complete = true;
  for (const ExperimentResult& r : results)
    complete = complete && r.complete && !r.conditions.empty();
  if (!complete) {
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

  BenchmarkOutcome b;
  b.seed = opt.seed;
  b.families = families;
  b.arenas_per_family = opt.arenas;
  b.trials = opt.trials;
  b.max_steps = opt.max_steps;
  b.conditions = config.conditions;
  b.wall_seconds = wall;
  for (std::size_t k = 0; k < arenas.size(); ++k) {
    b.arenas.push_back(arenas[k].arena);
    b.arena_files.push_back(std::string("arenas/") + arenas[k].file);
    b.scenario_hashes.push_back(arenas[k].hash);
    std::vector<BenchmarkRow> rows;
    for (const ConditionResult& cr : results[k].conditions)
      rows.push_back(benchmark_row(arenas[k].arena, cr));
    b.rows.push_back(std::move(rows));
    b.total_steps += results[k].total_steps;
  }
  b.summary = summarize_benchmark(b.rows, b.seed);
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
  for (auto& w : writers) w.reset();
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
