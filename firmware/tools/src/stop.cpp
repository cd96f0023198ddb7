#include "arcpilot/tools/stop.hpp"

#include <signal.h>

namespace arcpilot::tools {

namespace {

std::atomic<int> g_signal{0};
std::atomic<bool> g_requested{false};
static_assert(std::atomic<int>::is_always_lock_free && std::atomic<bool>::is_always_lock_free,
              "set from a signal handler");

extern "C" void on_stop_signal(int sig) {
  g_signal.store(sig);
  g_requested.store(true);
}

}  // namespace

void install_stop_signals() {
  for (const int sig : {SIGINT, SIGTERM, SIGHUP}) {
    struct sigaction old {};
    sigaction(sig, nullptr, &old);
    if (old.sa_handler == SIG_IGN) continue;  // started with it ignored (nohup, a background job): keep that
    struct sigaction sa {};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    // Restart interrupted reads and writes (poll and sleeps still return early);
    // back to the default action after the first signal.
    sa.sa_flags = static_cast<int>(static_cast<unsigned>(SA_RESTART) | static_cast<unsigned>(SA_RESETHAND));
    sigaction(sig, &sa, nullptr);
  }
}

const std::atomic<int>& stop_signal() { return g_signal; }
const std::atomic<bool>& stop_requested() { return g_requested; }

std::string signal_name(int sig) {
  switch (sig) {
    case SIGINT: return "SIGINT";
    case SIGTERM: return "SIGTERM";
    case SIGHUP: return "SIGHUP";
    default: return "signal " + std::to_string(sig);
  }
}

void throw_if_stopped() {
  if (const int s = g_signal.load()) throw Stopped(s);
}

}  // namespace arcpilot::tools
