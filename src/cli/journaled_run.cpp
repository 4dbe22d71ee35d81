#include "journaled_run.hpp"

#include <iostream>
#include <mutex>
#include <stdexcept>
#include <string_view>
#include <vector>

#include "interrupt.hpp"
#include "progress.hpp"
#include "unstuck/error.hpp"

namespace unstuck::cli {

namespace {

bool given(const ReproduceOptions& o, const std::string& flag) {
  for (const std::string& f : o.given_flags) {
    if (f == flag) return true;
  }
  return false;
}

}  // namespace

JournalContents adopt_journal_settings(ReproduceOptions& o, std::optional<RunLock>& lock) {
  const std::filesystem::path dir = o.resume;
  if (given(o, "--out") && std::filesystem::path(o.out) != dir)
    throw InvalidInput("--out: conflicts with --resume " + o.resume +
                       " (a resumed run writes its results to the journal's directory)");
  const std::filesystem::path path = dir / kJournalName;
  auto no_journal = [&] {
    throw InvalidInput("--resume: no journal " + path.string() +
                       (std::filesystem::exists(dir / "results.json")
                            ? " (the run in that directory is complete)"
                            : " (expected the output directory of an interrupted reproduce)"));
  };
  if (!std::filesystem::is_directory(dir)) no_journal();
  lock.emplace(dir, "--resume");
  if (!std::filesystem::exists(path)) no_journal();
  if (!journal_records_a_run(path))
    throw InvalidInput("--resume: the journal " + path.string() +
                       " records no run (it is empty: the run stopped as it started, e.g. on a "
                       "full disk); start the run again without --resume");
  JournalContents journal = read_journal(path);
  const JournalHeader& h = journal.header;
  if (!given(o, "--seed")) o.seed = h.seed;
  if (!given(o, "--trials")) o.trials = h.trials;
  if (!given(o, "--max-steps")) o.max_steps = h.max_steps;
  if (!given(o, "--starts")) o.starts = std::string(starts_name(h.starts));
  if (!given(o, "--conditions")) {
    o.conditions.clear();
    for (Condition c : h.conditions) o.conditions.emplace_back(c.name());
  }
  o.out = o.resume;
  return journal;
}

JournaledRun::JournaledRun(const std::filesystem::path& dir, const JournalHeader& header,
                           std::optional<JournalContents> resumed)
    : dir_(dir), path_(dir / kJournalName), header_(header), resumed_(std::move(resumed)) {
  if (resumed_) {
    require_same_experiment(resumed_->header, header_, path_.string());
    finished_before_ = static_cast<long long>(resumed_->finished);
    writer_.emplace(JournalWriter::append_to(path_, header_, resumed_->valid_bytes));
    return;
  }
  if (std::filesystem::exists(path_) && journal_records_a_run(path_)) {
    throw InvalidInput("--out: " + dir.string() + " holds the journal of an unfinished run (" +
                       path_.string() + "); finish it with --resume " + dir.string() +
                       ", or delete the journal to start over");
  }
  writer_.emplace(JournalWriter::create(path_, header_));
}

void make_output_directory(const std::filesystem::path& dir, const std::string& flag) {
  std::error_code ec;
  if (std::filesystem::is_symlink(dir, ec) && !std::filesystem::exists(dir, ec))
    throw InvalidInput(flag + ": " + dir.string() + " is a symbolic link to " +
                       std::filesystem::read_symlink(dir, ec).string() +
                       ", which does not exist: expected an output directory (make its target, "
                       "or name another)");
  if (std::filesystem::exists(dir, ec) && !std::filesystem::is_directory(dir, ec))
    throw InvalidInput(flag + ": " + dir.string() +
                       " exists and is not a directory (expected an output directory)");
  std::filesystem::create_directories(dir, ec);
  if (ec)
    throw InvalidInput(flag + ": cannot make the output directory " + dir.string() + ": " +
                       ec.message());
}

void check_run_outputs(const std::filesystem::path& dir, const std::string& flag,
                       std::initializer_list<const char*> files,
                       std::initializer_list<const char*> dirs) {
  std::error_code ec;
  for (const char* name : files) {
    if (std::filesystem::is_directory(dir / name, ec))
      throw InvalidInput(flag + ": " + (dir / name).string() +
                         " is a directory: expected the file the run writes there, or nothing "
                         "(checked before the trials run)");
  }
  for (const char* name : dirs) {
    if (std::filesystem::exists(dir / name, ec) && !std::filesystem::is_directory(dir / name, ec))
      throw InvalidInput(flag + ": " + (dir / name).string() +
                         " is not a directory: expected the directory the run writes its "
                         "figures in, or nothing (checked before the trials run)");
  }
}

ExperimentResult JournaledRun::run(const ForagerModel& model, const ExperimentConfig& config) {
  InterruptGuard interrupt;
  const long long total =
      static_cast<long long>(config.conditions.size()) * static_cast<long long>(config.trials);
  ProgressLine progress(std::cerr, stderr_is_terminal(), total, finished_before_);
  std::string write_error;
  ExperimentHooks hooks;
  if (resumed_) {
    hooks.known = [this](std::size_t ci, int trial) { return resumed_->at(ci, trial); };
  }
  hooks.on_trial = [&](std::size_t ci, int trial, const TrialResult& r) {
    steps_now_ += r.steps;
    if (!write_error.empty()) return;
    try {
      writer_->append(ci, trial, r);
      ++finished_now_;
    } catch (const std::exception& e) {
      // Without a journal, finished work could be lost: stop as if interrupted, then fail.
      write_error = e.what();
      interrupt.flag().store(true);
    }
    progress.trial_done(r.steps);
  };
  hooks.stop = &interrupt.flag();
  ExperimentResult result = run_experiment(model, config, hooks);
  progress.clear();
  writer_->sync();
  signal_ = interrupt.signal();
  if (!write_error.empty()) throw std::runtime_error(write_error);
  return result;
}

int JournaledRun::report_interrupted(std::ostream& err, const std::string& command_hint) const {
  const long long total =
      static_cast<long long>(header_.conditions.size()) * static_cast<long long>(header_.trials);
  err << "unstuck: interrupted by " << signal_label(signal_) << ": "
      << finished_before_ + finished_now_ << " of " << total << " trials done (" << finished_now_
      << " in this session), journaled in " << path_.string() << "\nunstuck: "
      << (std::filesystem::exists(dir_ / "results.json")
              ? "the results of the run before it in " + dir_.string() + " are as they were"
              : std::string("no results.json was written"))
      << "; finish the run with: " << command_hint << "\n";
  return kInterruptedStatus;
}

void JournaledRun::report_kept(std::ostream& err, const std::string& command_hint) const {
  const long long total =
      static_cast<long long>(header_.conditions.size()) * static_cast<long long>(header_.trials);
  err << "unstuck: the journal " << path_.string() << " was kept ("
      << finished_before_ + finished_now_ << " of " << total
      << " trials done); once the cause is fixed, finish the run with: " << command_hint << "\n";
}

void JournaledRun::replace_previous_results() {
  // results.json first: without it, DIR claims no complete run while the rest goes.
  for (const char* name : {"results.json", "report.html", "scenario.toml"})
    std::filesystem::remove(dir_ / name);
  // Only the files a run writes: in figures/, times, path-CONDITION[-failure] and
  // timeline-CONDITION as .svg and .png; in replays/, path-CONDITION[-failure].html (the
  // replays of the figures' trials, docs/viewer.md). Anything else there is the user's, and stays.
  std::vector<std::filesystem::path> drawn;
  for (const char* folder : {"figures", "replays"}) {
    const std::filesystem::path sub = dir_ / folder;
    const bool replays = std::string_view(folder) == "replays";
    std::error_code ec;
    if (!std::filesystem::is_directory(sub, ec)) continue;
    for (const auto& entry : std::filesystem::directory_iterator(sub)) {
      const std::filesystem::path ext = entry.path().extension();
      const std::string stem = entry.path().stem().string();
      const bool path_stem = stem.rfind("path-", 0) == 0 && stem.size() > 5;
      const bool ours = replays ? ext == ".html" && path_stem
                                : (ext == ".svg" || ext == ".png") &&
                                      (stem == "times" || path_stem ||
                                       (stem.rfind("timeline-", 0) == 0 && stem.size() > 9));
      if (ours && !entry.is_directory()) drawn.push_back(entry.path());
    }
  }
  for (const std::filesystem::path& p : drawn) std::filesystem::remove(p);
}

void JournaledRun::completed() {
  writer_.reset();
  std::error_code ignored;
  std::filesystem::remove(path_, ignored);
}

}  // namespace unstuck::cli
