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
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <thread>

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
  adopt("--seed", o.settings.seed, j.seed, number);
  adopt("--families", o.settings.families, j.families, joined);
  adopt("--arenas", o.settings.arenas, j.arenas, number);
  adopt("--trials", o.settings.trials, j.trials, number);
  adopt("--max-steps", o.settings.max_steps, j.max_steps, number);
  adopt("--conditions", o.settings.conditions, j.conditions, joined);
  adopt("--starts", o.settings.starts, j.starts, [](const std::string& v) { return v; });
  adopt("--settings", o.settings.settings_file, j.settings_file, [](const std::string& v) {
    return v.empty() ? std::string("no --settings") : "--settings " + v;
  });
  adopt("--set", o.settings.settings, j.settings, [](const std::vector<std::string>& v) {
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
  char line[512];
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
  std::snprintf(line, sizeof line, "  %-20s %9s %21s %9s\n", "condition", "found all", "interval",
                "rank");
  o << line;
  for (const BenchmarkConditionSummary& s : b.summary.overall) {
    const std::string interval = percent(s.interval.low) + " - " + percent(s.interval.high);
    std::snprintf(line, sizeof line, "  %-20s %9s %21s %9.2f\n",
                  std::string(s.condition.name()).c_str(), percent(s.found_all_rate).c_str(),
                  interval.c_str(), s.mean_rank);
    o << line;
  }
  for (const BenchmarkFamilySummary& f : b.summary.families) {
    o << "\n  " << arena_family_name(f.family) << " (" << f.conditions.front().arenas
      << (f.conditions.front().arenas == 1 ? " arena)\n" : " arenas)\n");
    for (const BenchmarkConditionSummary& s : f.conditions) {
      const std::string interval = percent(s.interval.low) + " - " + percent(s.interval.high);
      std::snprintf(line, sizeof line, "  %-20s %9s %21s %9.2f\n",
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
    std::snprintf(line, sizeof line, "  %-20s %-20s %4s %9s %9s %11s %11s\n", "a", "b", "n", "W+",
                  "W-", "p", "p (Holm)");
    o << line;
    for (const BenchmarkPairTest& t : b.summary.pairs) {
      std::snprintf(line, sizeof line, "  %-20s %-20s %4d %9.1f %9.1f %11.3g %11.3g\n",
                    std::string(t.a.name()).c_str(), std::string(t.b.name()).c_str(), t.test.n,
                    t.test.w_plus, t.test.w_minus, t.test.p, t.p_holm);
      o << line;
    }
  }
  for (std::size_t c = 0; c < b.conditions.size(); ++c) {
    std::array<long long, 4> rungs{};
    long long failures = 0, gave_up = 0, trials = 0;
    for (const auto& arena_rows : b.rows) {
      const BenchmarkRow& r = arena_rows[c];
      if (!r.has_rungs) continue;
      for (std::size_t i = 0; i < 4; ++i) rungs[i] += r.rungs[i];
      failures += r.rung_failures;
      gave_up += r.gave_up;
      trials += r.trials;
    }
    if (trials == 0) continue;
    const double n = static_cast<double>(trials);
    std::snprintf(line, sizeof line,
                  "%s: rungs started over %lld trials (per trial): clear %lld (%.2f), spin %lld "
                  "(%.2f), wait %lld (%.2f), back up %lld (%.2f); failed %lld (%.2f); retries "
                  "ran out %lld (%.2f)\n",
                  std::string(b.conditions[c].name()).c_str(), trials, rungs[0], rungs[0] / n,
                  rungs[1], rungs[1] / n, rungs[2], rungs[2] / n, rungs[3], rungs[3] / n,
                  failures, failures / n, gave_up, gave_up / n);
    o << line;
  }
  if (!b.summary.speed.empty()) {
    o << "Speed: median over arenas of the ratio of Kaplan-Meier medians a/b (below 1: a "
         "faster; over the arenas where both are defined) with its 95 % bootstrap interval; "
         "log-rank test stratified by arena (Holm-adjusted)\n";
    std::snprintf(line, sizeof line, "  %-20s %-20s %6s %8s %19s %8s %11s %11s\n", "a", "b",
                  "arenas", "ratio", "interval", "z", "p", "p (Holm)");
    o << line;
    for (const BenchmarkSpeedPair& t : b.summary.speed) {
      char ratio[32] = "-", interval[48] = "-";
      if (t.ratio) std::snprintf(ratio, sizeof ratio, "%.3f", *t.ratio);
      if (t.interval)
        std::snprintf(interval, sizeof interval, "%.3f - %.3f", t.interval->low,
                      t.interval->high);
      std::snprintf(line, sizeof line, "  %-20s %-20s %6d %8s %19s %8.2f %11.3g %11.3g\n",
                    std::string(t.a.name()).c_str(), std::string(t.b.name()).c_str(), t.arenas,
                    ratio, interval, t.log_rank.z, t.log_rank.p, t.p_holm);
      o << line;
    }
  }
}

// Why trials failed, from their traces (--failures): every trial that did not find all food is
// run again, the same bits, watching its last classify.window_steps steps. Its motion there is
// pinned (the classifier's stasis: within a box of classify.stuck_extent), orbiting (its
// cycle), sliding (neither, and touching a barrier or a patch, within kTouch of it, at half
// the steps or more) or roaming (the rest); where it ended, touching or in the open; and the
// rungs progress+recovery started in it (TrialResult::rungs).
constexpr double kTouch = 0.25;  // [u] beyond the body's radius

struct FailureCauses {
  long long failed = 0, pinned = 0, sliding = 0, orbiting = 0, roaming = 0, ended_touching = 0;
  std::array<long long, 4> rungs{};
  long long rung_failures = 0, gave_up = 0;
};

// One failed trial's cause, run again from its start.
void add_failure_cause(const ForagerModel& model, Condition condition, std::uint64_t seed,
                       int trial, Starts starts, long long max_steps, const TrialResult& original,
                       FailureCauses& causes) {
  const long long window = model.scenario().classify.window_steps;
  ForagerState state = make_trial_state(model, seed, condition, trial, starts);
  long long touching = 0, seen = 0;
  const long long from = std::max<long long>(0, original.steps - window);
  bool last_touching = false;
  auto watch = [&](const ForagerState& s) {
    if (s.step <= from) return;
    last_touching = !model.is_free(s.position, kTouch);
    touching += last_touching ? 1 : 0;
    ++seen;
  };
  const TrialResult again = run_trial(model, condition, state, max_steps, watch);
  if (again.steps != original.steps || again.failure != original.failure)
    throw std::logic_error("--failures: trial " + std::to_string(trial) + " of " +
                           std::string(condition.name()) + " ran otherwise the second time");
  ++causes.failed;
  if (again.failure == Failure::stasis)
    ++causes.pinned;
  else if (again.failure == Failure::cycle)
    ++causes.orbiting;
  else if (seen > 0 && 2 * touching >= seen)
    ++causes.sliding;
  else
    ++causes.roaming;
  causes.ended_touching += last_touching ? 1 : 0;
  for (std::size_t i = 0; i < 4; ++i) causes.rungs[i] += again.rungs[i];
  causes.rung_failures += again.rung_failures;
  causes.gave_up += again.gave_up;
}

// Per condition, over every arena: the causes of its failed trials (numerical faults left out).
// The re-runs share `threads` threads (0: every core), each trial's causes kept apart and
// summed in the trials' order afterwards, so the counts are the same at any thread count. A
// progress line on a terminal counts them.
std::vector<FailureCauses> failure_causes(const BenchmarkOutcome& b,
                                          const std::vector<PreparedArena>& arenas,
                                          const std::vector<ExperimentResult>& results,
                                          int threads) {
  struct Failed {
    std::size_t arena, condition;
    int trial;
  };
  std::vector<Failed> failed;
  for (std::size_t k = 0; k < arenas.size(); ++k) {
    for (std::size_t c = 0; c < results[k].conditions.size(); ++c) {
      const ConditionResult& cr = results[k].conditions[c];
      for (std::size_t t = 0; t < cr.runs.size(); ++t) {
        const TrialResult& r = cr.runs[t];
        if (r.found_all || r.failure == Failure::numerical) continue;
        failed.push_back({k, c, static_cast<int>(t)});
      }
    }
  }
  std::vector<FailureCauses> each(failed.size());
  std::atomic<std::size_t> next{0};
  std::mutex mutex;  // guards the progress line and the first error
  std::exception_ptr error;
  ProgressLine progress(std::cerr, stderr_is_terminal(), static_cast<long long>(failed.size()), 0);
  auto work = [&] {
    for (std::size_t i; (i = next.fetch_add(1)) < failed.size();) {
      const Failed& f = failed[i];
      const ConditionResult& cr = results[f.arena].conditions[f.condition];
      const TrialResult& r = cr.runs[static_cast<std::size_t>(f.trial)];
      try {
        add_failure_cause(arenas[f.arena].model_of(f.condition), cr.condition, b.seed, f.trial,
                          b.starts, b.max_steps, r, each[i]);
        const std::lock_guard lock(mutex);
        progress.trial_done(r.steps);
      } catch (...) {
        const std::lock_guard lock(mutex);
        if (!error) error = std::current_exception();
        next.store(failed.size());  // the others stop after their trial
      }
    }
  };
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  const std::size_t asked = threads > 0 ? static_cast<std::size_t>(threads) : cores;
  const std::size_t workers = std::min<std::size_t>(asked, std::max<std::size_t>(failed.size(), 1));
  {
    std::vector<std::jthread> pool;
    for (std::size_t i = 1; i < workers; ++i) pool.emplace_back(work);
    work();
  }
  progress.clear();
  if (error) std::rethrow_exception(error);
  std::vector<FailureCauses> out(b.conditions.size());
  for (std::size_t i = 0; i < failed.size(); ++i) {
    FailureCauses& to = out[failed[i].condition];
    const FailureCauses& from = each[i];
    to.failed += from.failed;
    to.pinned += from.pinned;
    to.sliding += from.sliding;
    to.orbiting += from.orbiting;
    to.roaming += from.roaming;
    to.ended_touching += from.ended_touching;
    for (std::size_t r = 0; r < to.rungs.size(); ++r) to.rungs[r] += from.rungs[r];
    to.rung_failures += from.rung_failures;
    to.gave_up += from.gave_up;
  }
  return out;
}

nlohmann::ordered_json failures_json(const BenchmarkOutcome& b,
                                     const std::vector<FailureCauses>& causes,
                                     long long window_steps) {
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (std::size_t c = 0; c < causes.size(); ++c) {
    const FailureCauses& f = causes[c];
    const double n = f.failed > 0 ? static_cast<double>(f.failed) : 1.0;
    rows.push_back({{"condition", std::string(b.conditions[c].name())},
                    {"failed", f.failed},
                    {"pinned", f.pinned},
                    {"sliding", f.sliding},
                    {"orbiting", f.orbiting},
                    {"roaming", f.roaming},
                    {"ended_touching", f.ended_touching},
                    {"rungs_per_failed_trial",
                     {{"clear", f.rungs[0] / n},
                      {"spin", f.rungs[1] / n},
                      {"wait", f.rungs[2] / n},
                      {"back_up", f.rungs[3] / n},
                      {"failed", f.rung_failures / n},
                      {"gave_up", f.gave_up / n}}}});
  }
  return {{"unstuck_benchmark_failures", 1},
          {"touch", kTouch},
          {"window_steps", window_steps},
          {"conditions", rows}};
}

void print_failures(std::ostream& o, const BenchmarkOutcome& b,
                    const std::vector<FailureCauses>& causes) {
  o << "\nWhy trials failed (from their traces, the last classify.window_steps steps): "
       "pinned / sliding along a barrier / orbiting / roaming; ended touching a barrier or "
       "patch; progress+recovery's rungs per failed trial\n";
  char line[512];
  std::snprintf(line, sizeof line, "  %-20s %6s %6s %7s %8s %7s %8s  %s\n", "condition",
                "failed", "pinned", "sliding", "orbiting", "roaming", "touching",
                "rungs: clear spin wait back-up failed gave-up");
  o << line;
  for (std::size_t c = 0; c < causes.size(); ++c) {
    const FailureCauses& f = causes[c];
    const double n = f.failed > 0 ? static_cast<double>(f.failed) : 1.0;
    char rungs[160] = "-";
    if (b.conditions[c].def().strategy == Strategy::progress_recovery && f.failed > 0)
      std::snprintf(rungs, sizeof rungs, "%.1f %.1f %.1f %.1f %.1f %.2f", f.rungs[0] / n,
                    f.rungs[1] / n, f.rungs[2] / n, f.rungs[3] / n, f.rung_failures / n,
                    f.gave_up / n);
    std::snprintf(line, sizeof line, "  %-20s %6lld %6lld %7lld %8lld %7lld %8lld  %s\n",
                  std::string(b.conditions[c].name()).c_str(), f.failed, f.pinned, f.sliding,
                  f.orbiting, f.roaming, f.ended_touching, rungs);
    o << line;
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
    const ForagerModel& model = arenas[k].model_of(shown);
    std::string sets;  // the condition's own settings, as its row's command gives them
    for (const std::string& setting : b.condition_settings[shown])
      sets += " --set " + render::shell_word(setting);
    // One run records both the figure's path and the replay (linked under the figure).
    const std::string flags = " --scenario " + render::shell_word(b.arena_files[k]) + sets;
    RecordedPathAndReplay recorded = record_path_and_replay(
        model, cr.condition, b.seed, trial, b.starts, b.max_steps, flags, t.steps);
    const render::PathRecord& record = recorded.path;
    const std::string family(arena_family_name(f));
    const std::string name(cr.condition.def().label);
    const std::string caption =
        name + " trial " + std::to_string(trial) + " in " + b.arena_files[k] +
        " (its typical trial there), benchmark seed " + std::to_string(b.seed) + ", trial seed " +
        std::to_string(t.seed) + ". " + render::outcome_text(record, t, b.max_steps) +
        " Replay: unstuck run --scenario " + b.arena_files[k] + " --condition " +
        std::string(cr.condition.name()) + " --seed " + std::to_string(b.seed) + " --trial " +
        std::to_string(trial) + " --max-steps " + std::to_string(b.max_steps) + sets +
        (b.starts == Starts::shared ? " --starts shared" : "") + ".";
    figures.push_back(write_benchmark_figure(
        render::path_figure(model, record, "path-" + family,
                            "Path of " + name + " in a " + family + " arena", caption),
        dir));
    // Its replay (docs/viewer.md).
    const std::string page = "replays/path-" + family + ".html";
    figures.back().replay_command = render::view_command(
        cr.condition, b.seed, trial, b.starts, b.max_steps, flags, page);
    write_replay_page(model, std::move(recorded.replay), b.arena_files[k],
                      figures.back().replay_command, dir / page);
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
  BenchmarkSettings settings = opt.settings;
  const PreparedBenchmark prepared = prepare_benchmark(settings, "--");
  // A resumed benchmark runs each condition with the settings its journal recorded: a settings
  // file changed since then is refused.
  if (!opt.resume.empty()) {
    const std::filesystem::path header = std::filesystem::path(opt.resume) / kJournalDir / kHeaderName;
    if (journal_condition_settings(header) != named_condition_settings(prepared))
      throw InvalidInput("--settings: " + settings.settings_file +
                         " gives the conditions other settings than the journal " +
                         header.string() +
                         " recorded (a journal is only resumed by the same benchmark)");
  }
  const ExperimentConfig& config = prepared.config;
  settings.conditions.clear();
  for (Condition c : config.conditions) settings.conditions.emplace_back(c.name());
  const std::vector<PreparedArena>& arenas = prepared.arenas;

  make_output_directory(opt.out, "--out");
  check_run_outputs(opt.out, "--out", {"benchmark.json", "benchmark.html", "failures.json"},
                    {"figures", "arenas"});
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
    write_file_atomically(header_path, benchmark_journal_header(settings, prepared).dump(2) + "\n");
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
  std::cout << "unstuck benchmark: " << arenas.size() << " arenas (" << joined(settings.families)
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

  BenchmarkOutcome b = benchmark_outcome(prepared.run_arenas(), results, config,
                                         prepared.families, settings.arenas, wall);
  b.condition_settings = prepared.condition_settings;
  print_summary(std::cout, b);
  std::optional<nlohmann::ordered_json> failures;
  if (opt.failures) {
    const std::vector<FailureCauses> causes = failure_causes(b, arenas, results, opt.threads);
    print_failures(std::cout, b, causes);
    failures =
        failures_json(b, causes, arenas.front().model->scenario().classify.window_steps);
  }

  // The previous benchmark's results go only now, benchmark.json first and last back: DIR
  // holds one benchmark's files, and benchmark.json only when they are all there.
  try {
    for (const char* name : {"benchmark.json", "benchmark.html", "failures.json"})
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
    if (failures) write_file_atomically(dir / "failures.json", failures->dump(2) + "\n");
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
