#include "interrupt.hpp"

#include <csignal>

namespace unstuck::cli {

namespace {

// Lock-free, so setting it is async-signal-safe.
std::atomic<bool> g_flag{false};
volatile std::sig_atomic_t g_signal = 0;
static_assert(std::atomic<bool>::is_always_lock_free);

struct sigaction g_old_int {};
struct sigaction g_old_term {};

extern "C" void on_signal(int sig) {
  g_signal = sig;
  g_flag.store(true);
}

}  // namespace

InterruptGuard::InterruptGuard() {
  g_flag.store(false);
  g_signal = 0;
  struct sigaction action {};
  action.sa_handler = on_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESETHAND;  // the second signal of a kind kills, as usual
  sigaction(SIGINT, &action, &g_old_int);
  sigaction(SIGTERM, &action, &g_old_term);
}

InterruptGuard::~InterruptGuard() {
  sigaction(SIGINT, &g_old_int, nullptr);
  sigaction(SIGTERM, &g_old_term, nullptr);
}

std::atomic<bool>& InterruptGuard::flag() { return g_flag; }

int InterruptGuard::signal() const { return g_signal; }

const char* signal_label(int signal) {
  switch (signal) {
    case SIGINT: return "SIGINT";
    case SIGTERM: return "SIGTERM";
    default: return "a stop request";
  }
}

}  // namespace unstuck::cli
