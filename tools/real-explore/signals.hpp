#pragma once

#include <signal.h>

namespace real::tool {

/// [s] Signals within this time of the first count as the same request: `timeout`, for one,
/// signals its child and then the child's process group.
constexpr double kRepeatWindow = 1.0;

/// While alive, SIGINT and SIGTERM do not end the process at once: the first one is recorded
/// (interruptSignal()) so that a run can stop its simulation and write what it has; another
/// one, kRepeatWindow or more later, ends the process at once (the signal's default action).
/// Restores the previous handlers when destroyed. One at a time.
class InterruptCatcher {
 public:
  InterruptCatcher();
  ~InterruptCatcher();
  InterruptCatcher(const InterruptCatcher&) = delete;
  InterruptCatcher& operator=(const InterruptCatcher&) = delete;

 private:
  struct sigaction old_int_ {}, old_term_ {};
};

/// The first SIGINT or SIGTERM caught by the live InterruptCatcher, 0 when none (async-signal
/// safe to read).
int interruptSignal();

/// While alive, SIGINT, SIGTERM and SIGCHLD are blocked in the calling thread (held pending),
/// so a process that supervises children notices them with wait() without a race; children
/// started meanwhile get childMask(). Restores the previous mask when destroyed, after taking
/// any SIGINT or SIGTERM still pending (so it does not end the process then). Nestable.
class HeldSignals {
 public:
  HeldSignals();
  ~HeldSignals();
  HeldSignals(const HeldSignals&) = delete;
  HeldSignals& operator=(const HeldSignals&) = delete;

  /// Waits at most `timeout_s` for a held signal; returns its number, 0 when none came.
  int wait(double timeout_s) const;
  /// The previous mask without these three signals: what a child process should start with.
  const sigset_t& childMask() const { return child_mask_; }
  /// The first SIGINT or SIGTERM that wait() returned (or the destructor took), 0 when none.
  int interrupted() const { return interrupted_; }

 private:
  sigset_t held_{}, old_mask_{}, child_mask_{};
  mutable int interrupted_ = 0;
};

}  // namespace real::tool
