// SIGINT, SIGTERM and SIGHUP as a request to stop: the host CLI installs this
// once, and the long loops (eval episodes, sil ticks, training ticks) poll the
// flag and end the command in order, so that their temporary outputs are
// removed (or a run's logs so far are kept) and no child process is left. The
// handler then resets itself: a second signal ends the process at once.
#pragma once

#include <atomic>
#include <stdexcept>
#include <string>

namespace arcpilot::tools {

void install_stop_signals();
// The signal that asked to stop, 0 while none has.
const std::atomic<int>& stop_signal();
// The same as a flag, for loops that take an atomic<bool> (the trainer's).
const std::atomic<bool>& stop_requested();
// "SIGINT", "SIGTERM", "SIGHUP", or "signal N".
std::string signal_name(int sig);
// The exit status of a command stopped by `sig`: 128 + sig, as the shell reports it.
inline int stopped_exit_code(int sig) { return 128 + sig; }

// Thrown by code that notices the request between steps. Not a tools::Error:
// a stop is what the user asked for, and commands report it with its own exit code.
struct Stopped : std::runtime_error {
  explicit Stopped(int s) : std::runtime_error("stopped by " + signal_name(s)), sig(s) {}
  int sig;
};
// Throws Stopped when a stop was requested.
void throw_if_stopped();

}  // namespace arcpilot::tools
