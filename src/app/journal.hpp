// The run journal of `unstuck reproduce`: DIR/journal.jsonl, one JSON object per line. The first
// line is a header naming the experiment (seed, trials, step limit, conditions, scenario hash,
// starts);
// each further line is one finished trial. Lines are appended with a single write(2) each, so a
// killed run loses at most the trial being written, and that torn last line is ignored on resume.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "unstuck/experiment.hpp"

namespace unstuck {

/// What identifies an experiment: a journal may only be resumed by the same one.
struct JournalHeader {
  std::uint64_t seed = 0;
  int trials = 0;
  long long max_steps = 0;
  std::vector<Condition> conditions;
  std::uint64_t scenario_hash = 0;
  Starts starts = Starts::independent;
  friend bool operator==(const JournalHeader&, const JournalHeader&) = default;
};

JournalHeader journal_header(const ExperimentConfig& config, std::uint64_t scenario_hash);

/// A journal as read back: its header and the trials it records.
struct JournalContents {
  JournalHeader header;
  /// results[ci * trials + trial]: the finished trial, or nullopt if it is not journaled.
  std::vector<std::optional<TrialResult>> results;
  std::size_t finished = 0;       ///< number of journaled trials
  std::uintmax_t valid_bytes = 0; ///< length of the file up to the last complete line
  bool torn_tail = false;         ///< the last line was incomplete (a kill mid-write); ignored

  const std::optional<TrialResult>& at(std::size_t condition_index, int trial) const {
    return results[condition_index * static_cast<std::size_t>(header.trials) +
                   static_cast<std::size_t>(trial)];
  }
};

/// Reads and checks a journal. A malformed line (other than a torn last one), a trial outside
/// the header's experiment, a seed that is not the trial's derived seed, or a trial recorded
/// twice with different results throws InvalidInput "path:line: what". A trial recorded twice
/// with the same result is read once.
JournalContents read_journal(const std::filesystem::path& path);

/// Whether the journal at `path` records a run: it has a complete header line. An empty file,
/// or a header cut short (the disk was full, or the run was killed, as it started), records
/// none, and a fresh run may replace it.
bool journal_records_a_run(const std::filesystem::path& path);

/// Throws InvalidInput naming the first setting in which `journal` and `run` differ, with the
/// flag that sets it (e.g. "--seed: the journal path was written with seed 1, this run has 2").
void require_same_experiment(const JournalHeader& journal, const JournalHeader& run,
                             const std::string& journal_path);

/// Appends trials to a journal. Not thread-safe: the experiment calls on_trial serialised.
class JournalWriter {
 public:
  /// Creates (or truncates) the journal at `path` and writes the header line; if that fails,
  /// the file is removed and std::runtime_error says why.
  static JournalWriter create(const std::filesystem::path& path, const JournalHeader& header);
  /// Opens an existing journal for appending, first cutting it to `valid_bytes` (dropping a
  /// torn last line, so that appended lines start on a line of their own).
  static JournalWriter append_to(const std::filesystem::path& path, const JournalHeader& header,
                                 std::uintmax_t valid_bytes);

  JournalWriter(JournalWriter&& other) noexcept;
  JournalWriter& operator=(JournalWriter&&) = delete;
  JournalWriter(const JournalWriter&) = delete;
  ~JournalWriter();

  /// Appends one finished trial as one line; throws std::runtime_error if the write fails.
  /// Every append survives a killed process; an append also fsyncs when the last fsync is at
  /// least sync_interval() old, so a power cut loses at most that much finished work.
  void append(std::size_t condition_index, int trial, const TrialResult& result);
  /// fsync: what was appended reaches the disk; throws std::runtime_error if it cannot.
  void sync();

  /// Longest time between fsyncs while trials are appended [s] (default 1 s; 0: every append).
  double sync_interval() const { return sync_interval_; }
  void set_sync_interval(double seconds) { sync_interval_ = seconds; }
  /// fsyncs done so far.
  long long syncs() const { return syncs_; }

  const std::filesystem::path& path() const { return path_; }

 private:
  JournalWriter(std::filesystem::path path, JournalHeader header, int fd);
  void write_line(const std::string& line);

  std::filesystem::path path_;
  JournalHeader header_;
  int fd_ = -1;
  double sync_interval_ = 1.0;
  std::chrono::steady_clock::time_point last_sync_ = std::chrono::steady_clock::now();
  long long syncs_ = 0;
};

/// One experiment's journal while the experiment runs, for `unstuck reproduce` and each arena of
/// `unstuck benchmark`: started afresh or continued from what it holds, and the experiment's
/// hooks that skip the journaled trials and journal the others.
class ExperimentJournal {
 public:
  /// A new journal at `path` (created, or truncated) for `header`. Throws std::runtime_error if
  /// it cannot be written.
  static ExperimentJournal start(const std::filesystem::path& path, const JournalHeader& header);
  /// Continues the journal `contents` read from `path` (read_journal): throws InvalidInput
  /// naming the flag if it records another experiment than `header` (require_same_experiment),
  /// else appends after its last complete line.
  static ExperimentJournal resume(const std::filesystem::path& path, const JournalHeader& header,
                                  JournalContents contents);

  /// The hooks of the experiment: known() gives the journaled trials, on_trial journals each
  /// finished one and then calls `after` (if set); if a write fails, the error is kept (error())
  /// and `stop` is set, since finished work could otherwise be lost, and no later trial is
  /// journaled. hooks.stop is &stop. The journal must outlive the hooks.
  ExperimentHooks hooks(std::atomic<bool>& stop,
                        std::function<void(const TrialResult&)> after = {});

  /// Writes what was appended to the disk (JournalWriter::sync).
  void sync() { writer_->sync(); }
  /// Closes the file (the journal stays on disk).
  void close() { writer_.reset(); }

  /// Why a write failed, or empty.
  const std::string& error() const { return error_; }
  const std::filesystem::path& path() const { return path_; }
  const JournalHeader& header() const { return header_; }
  long long finished_before() const { return finished_before_; }  ///< trials journaled before
  long long finished_now() const { return finished_now_; }        ///< trials journaled since
  long long steps_now() const { return steps_now_; }  ///< steps of the trials finished since

 private:
  ExperimentJournal(std::filesystem::path path, JournalHeader header,
                    std::optional<JournalContents> resumed, JournalWriter writer);
  std::filesystem::path path_;
  JournalHeader header_;
  std::optional<JournalContents> resumed_;
  std::optional<JournalWriter> writer_;
  std::string error_;
  long long finished_before_ = 0, finished_now_ = 0, steps_now_ = 0;
};

/// The journal's name inside a reproduce output directory.
inline constexpr const char* kJournalName = "journal.jsonl";

}  // namespace unstuck
