#include "progress.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace unstuck::cli {

namespace {

std::string duration_text(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const long long s = std::llround(seconds);
  char text[32];
  if (s >= 3600)
    std::snprintf(text, sizeof text, "%lld:%02lld:%02lld", s / 3600, s / 60 % 60, s % 60);
  else
    std::snprintf(text, sizeof text, "%lld:%02lld", s / 60, s % 60);
  return text;
}

}  // namespace

bool stderr_is_terminal() { return ::isatty(STDERR_FILENO) == 1; }

ProgressLine::ProgressLine(std::ostream& out, bool enabled, long long total, long long already)
    : out_(out), enabled_(enabled), total_(total), already_(already) {
  // UNSTUCK_PROGRESS_AFTER (seconds, default 1) lets tests see the line without a slow run.
  if (const char* after = std::getenv("UNSTUCK_PROGRESS_AFTER")) {
    char* end = nullptr;
    const double v = std::strtod(after, &end);
    if (end != after && *end == '\0' && std::isfinite(v) && v >= 0) show_after_ = v;
  }
}

ProgressLine::~ProgressLine() { clear(); }

std::string ProgressLine::text(double elapsed) const {
  const double rate = elapsed > 0 ? static_cast<double>(session_steps_) / elapsed : 0.0;
  const long long left = total_ - done();
  // Time left from this session's pace in trials; trials differ in length, so it is a guide.
  const double eta = session_trials_ > 0
                         ? elapsed / static_cast<double>(session_trials_) * static_cast<double>(left)
                         : NAN;
  char line[160];
  std::snprintf(line, sizeof line, "%lld/%lld trials, %.3g steps/s, %s left", done(), total_,
                rate, session_trials_ > 0 ? duration_text(eta).c_str() : "?");
  return line;
}

void ProgressLine::trial_done(long long steps) {
  ++session_trials_;
  session_steps_ += steps;
  if (!enabled_) return;
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  if (elapsed < show_after_ || (last_draw_ >= 0 && elapsed - last_draw_ < 0.25)) return;
  last_draw_ = elapsed;
  std::string t = text(elapsed);
  const std::size_t width = t.size();
  if (width < drawn_width_) t.append(drawn_width_ - width, ' ');
  out_ << '\r' << t << std::flush;
  drawn_width_ = width;
}

void ProgressLine::clear() {
  if (drawn_width_ == 0) return;
  out_ << '\r' << std::string(drawn_width_, ' ') << '\r' << std::flush;
  drawn_width_ = 0;
}

}  // namespace unstuck::cli
