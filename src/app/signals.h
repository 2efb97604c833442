#pragma once
/// SIGINT and SIGTERM during a batch render: the first one asks the frame loop to stop
/// (it is polled between tiles and between frames: the current frame's temporaries are
/// removed by their owners and completed frames stay); a second one removes the registered
/// temporaries at once and exits. Exit status 128 + signal: 130 for SIGINT, 143 for SIGTERM.

#include <stdexcept>
#include <string>

namespace dermis {

/// Thrown from a polling point once a stop was requested; caught by the frame loop.
class Interrupted : public std::runtime_error {
 public:
  explicit Interrupted(int signal) : std::runtime_error("interrupted"), signal_(signal) {}
  int signal() const { return signal_; }

 private:
  int signal_;
};

/// Installs the handlers for its lifetime (restores the previous ones on destruction).
class SignalGuard {
 public:
  SignalGuard();
  ~SignalGuard();
  SignalGuard(const SignalGuard&) = delete;
  SignalGuard& operator=(const SignalGuard&) = delete;
};

/// The first signal received since the guard was installed, or 0.
int pending_signal();
/// Throws Interrupted when a signal is pending. Safe from any thread.
void throw_if_interrupted();
/// The exit status for a signal (128 + number).
int exit_status_for(int signal);
/// "SIGINT", "SIGTERM".
std::string signal_name(int signal);

}  // namespace dermis
