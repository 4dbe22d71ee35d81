// The progress line of long commands: trials done of total, steps per second, time left. Shown
// only on a terminal and only once the command has run for a second; redrawn in place with \r.
#pragma once

#include <chrono>
#include <ostream>
#include <string>

namespace unstuck::cli {

class ProgressLine {
 public:
  /// `total` trials, of which `already_done` were done before (e.g. journaled). Draws on `out`
  /// only if `enabled` (callers pass isatty(stderr)).
  ProgressLine(std::ostream& out, bool enabled, long long total, long long already_done);
  ~ProgressLine();  ///< clears the line if one was drawn

  /// Records one finished trial of `steps` steps; redraws at most every 0.25 s.
  void trial_done(long long steps);
  /// The text of the line after `elapsed` seconds of this session (no \r).
  std::string text(double elapsed) const;
  /// Erases the line (the next output starts on a clean line). Idempotent.
  void clear();

  long long done() const { return already_ + session_trials_; }

 private:
  std::ostream& out_;
  bool enabled_;
  long long total_;
  long long already_;
  long long session_trials_ = 0;
  long long session_steps_ = 0;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  double last_draw_ = -1.0;
  double show_after_ = 1.0;  ///< [s]; the line appears only in runs longer than this
  std::size_t drawn_width_ = 0;
};

/// Whether standard error is a terminal.
bool stderr_is_terminal();

}  // namespace unstuck::cli
