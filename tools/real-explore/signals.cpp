#include "real-explore/signals.hpp"

#include <cerrno>
#include <csignal>
#include <ctime>

namespace real::tool {
namespace {

volatile std::sig_atomic_t g_interrupt = 0;
volatile double g_first_at = 0.0;  // [s] monotonic; written and read by the handler alone

double now() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);  // async-signal-safe
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

extern "C" void onInterrupt(int sig) {
  if (g_interrupt == 0) {
    g_interrupt = sig;
    g_first_at = now();
    return;
  }
  // A second one ends the process at once, unless it is the same request delivered twice
  // (`timeout` signals its child and then the child's process group, within microseconds).
  if (now() - g_first_at < kRepeatWindow) return;
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

}  // namespace

InterruptCatcher::InterruptCatcher() {
  g_interrupt = 0;
  struct sigaction action {};
  action.sa_handler = onInterrupt;
  sigemptyset(&action.sa_mask);
  sigaddset(&action.sa_mask, SIGINT);  // one handler at a time
  sigaddset(&action.sa_mask, SIGTERM);
  action.sa_flags = SA_RESTART;  // file writes go on; the simulation polls interruptSignal()
  sigaction(SIGINT, &action, &old_int_);
  sigaction(SIGTERM, &action, &old_term_);
}

InterruptCatcher::~InterruptCatcher() {
  sigaction(SIGINT, &old_int_, nullptr);
  sigaction(SIGTERM, &old_term_, nullptr);
}

int interruptSignal() { return g_interrupt; }

HeldSignals::HeldSignals() {
  sigemptyset(&held_);
  sigaddset(&held_, SIGINT);
  sigaddset(&held_, SIGTERM);
  sigaddset(&held_, SIGCHLD);
  pthread_sigmask(SIG_BLOCK, &held_, &old_mask_);
  child_mask_ = old_mask_;
  sigdelset(&child_mask_, SIGINT);
  sigdelset(&child_mask_, SIGTERM);
  sigdelset(&child_mask_, SIGCHLD);
}

HeldSignals::~HeldSignals() {
  // A SIGINT or SIGTERM still pending would end the process as soon as the mask lets it
  // through; an outer HeldSignals (still blocking them) takes them itself.
  if (!sigismember(&old_mask_, SIGINT) || !sigismember(&old_mask_, SIGTERM)) {
    while (wait(0.0) != 0) {
    }
  }
  pthread_sigmask(SIG_SETMASK, &old_mask_, nullptr);
}

int HeldSignals::wait(double timeout_s) const {
  timespec timeout{};
  timeout.tv_sec = static_cast<time_t>(timeout_s);
  timeout.tv_nsec = static_cast<long>((timeout_s - static_cast<double>(timeout.tv_sec)) * 1e9);
  for (;;) {
    const int sig = sigtimedwait(&held_, nullptr, &timeout);
    if (sig < 0 && errno == EINTR) continue;
    if (sig < 0) return 0;  // EAGAIN: none came
    if ((sig == SIGINT || sig == SIGTERM) && interrupted_ == 0) interrupted_ = sig;
    return sig;
  }
}

}  // namespace real::tool
