// SIGINT / SIGTERM during a long command: the handler only raises a flag, which the experiment
// checks between trials and every 4,096 steps inside a trial; the command then stops cleanly.
#pragma once

#include <atomic>

namespace unstuck::cli {

/// Installs handlers for SIGINT and SIGTERM while alive, and restores the previous ones on
/// destruction. A second signal of the same kind gets the default action (the process dies), so
/// a user can always force an exit.
class InterruptGuard {
 public:
  InterruptGuard();
  ~InterruptGuard();
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;

  /// Set by the handler; the command may also set it itself (e.g. on a write error).
  std::atomic<bool>& flag();
  /// The signal received (SIGINT or SIGTERM), or 0.
  int signal() const;
};

/// "SIGINT", "SIGTERM" or "signal N".
const char* signal_label(int signal);

/// Exit status of a command stopped by a signal, as the shells report it for SIGINT.
inline constexpr int kInterruptedStatus = 130;

}  // namespace unstuck::cli
