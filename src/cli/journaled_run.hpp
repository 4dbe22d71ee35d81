// `unstuck reproduce` with a journal: every finished trial is appended to DIR/journal.jsonl,
// SIGINT/SIGTERM stop the run between trials (or inside a long one) with exit status 130, and
// `--resume DIR` runs only what the journal lacks. Whole results appear only on completion.
#pragma once

#include <filesystem>
#include <initializer_list>
#include <optional>
#include <ostream>

#include "commands.hpp"
#include "journal.hpp"
#include "run_lock.hpp"
#include "unstuck/experiment.hpp"

namespace unstuck::cli {

/// For `--resume DIR`: takes DIR's lock into `lock` (so that no other process runs there while
/// this one reads the journal and resumes), then reads DIR/journal.jsonl; settings the command
/// line left unset (seed, trials, max steps, conditions) are taken from its header, and the
/// output directory becomes DIR. Throws InvalidInput if another process holds the lock, there
/// is no journal, it records no run (it is empty), it is malformed, or --out names another
/// directory. Settings given on the command line are checked later, by JournaledRun.
JournalContents adopt_journal_settings(ReproduceOptions& options, std::optional<RunLock>& lock);

/// Makes the output directory `dir` of `flag` (and its parents). Exit 2 (InvalidInput) if it
/// names an existing file or cannot be made, with the system's reason.
/// Refuses, before any trial, a DIR/FILE of `files` that is a directory or a DIR/SUB of `dirs`
/// that is not one: a run could not write its outputs there once its trials are done.
void check_run_outputs(const std::filesystem::path& dir, const std::string& flag,
                       std::initializer_list<const char*> files,
                       std::initializer_list<const char*> dirs);

void make_output_directory(const std::filesystem::path& dir, const std::string& flag);

class JournaledRun {
 public:
  /// A fresh run (resumed == nullopt) refuses a directory that holds an unfinished run's journal
  /// (an empty journal records no run and is replaced) and starts a new journal; an earlier
  /// finished run's results stay as they are until this run replaces them
  /// (replace_previous_results). A resumed run checks that the journal's experiment is this one
  /// (exit 2 otherwise, naming the flag) and appends to it. The caller holds DIR's RunLock.
  JournaledRun(const std::filesystem::path& dir, const JournalHeader& header,
               std::optional<JournalContents> resumed);

  /// Runs the experiment: skips journaled trials, journals the others, shows the progress line
  /// on a terminal, and stops early on SIGINT/SIGTERM (result.complete is then false).
  /// Throws std::runtime_error if the journal cannot be written.
  ExperimentResult run(const ForagerModel& model, const ExperimentConfig& config);

  /// After an incomplete run: says what was done and how to resume, on `err`. Returns 130.
  int report_interrupted(std::ostream& err, const std::string& command_hint) const;

  /// After a failure once the journal exists: says that the journal was kept, with how many
  /// trials, and how to finish the run once the cause is fixed.
  void report_kept(std::ostream& err, const std::string& command_hint) const;

  /// Before a complete run writes its results: removes the results of the run DIR held before
  /// (results.json first, then report.html, scenario.toml and every .svg and .png of
  /// DIR/figures), so that DIR never shows two runs' files side by side. Until results.json is
  /// written again the journal stays, and --resume finishes the writing.
  void replace_previous_results();

  /// After results.json is written: the journal has served its purpose and is removed.
  void completed();

  const std::filesystem::path& journal_path() const { return path_; }
  long long finished_before() const { return finished_before_; }
  long long finished_now() const { return finished_now_; }
  /// Steps simulated by the trials finished in this session.
  long long steps_now() const { return steps_now_; }

 private:
  std::filesystem::path dir_;
  std::filesystem::path path_;
  JournalHeader header_;
  std::optional<JournalContents> resumed_;
  std::optional<JournalWriter> writer_;
  long long finished_before_ = 0;
  long long finished_now_ = 0;
  long long steps_now_ = 0;
  int signal_ = 0;
};

}  // namespace unstuck::cli
