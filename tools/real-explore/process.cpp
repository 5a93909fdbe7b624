#include "real-explore/process.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <map>

#include "real-explore/signals.hpp"
#include "real/core/error.hpp"

extern char** environ;

namespace real::tool {
namespace {

constexpr int kSpawnFailed = 127;

int statusOf(int wait_status) {
  if (WIFEXITED(wait_status)) return WEXITSTATUS(wait_status);
  if (WIFSIGNALED(wait_status)) return 128 + WTERMSIG(wait_status);
  return kSpawnFailed;
}

/// Starts one child in its own process group with `mask`; returns its pid, or -1 when it
/// could not be started.
pid_t spawn(const std::string& executable, const ChildSpec& spec, const sigset_t& mask) {
  std::vector<std::string> argv_strings{executable};
  argv_strings.insert(argv_strings.end(), spec.args.begin(), spec.args.end());
  std::vector<char*> argv;
  for (std::string& s : argv_strings) argv.push_back(s.data());
  argv.push_back(nullptr);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, spec.log_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  sigset_t defaults;
  sigemptyset(&defaults);
  sigaddset(&defaults, SIGINT);
  sigaddset(&defaults, SIGTERM);
  posix_spawnattr_setsigdefault(&attr, &defaults);
  posix_spawnattr_setsigmask(&attr, &mask);
  posix_spawnattr_setpgroup(&attr, 0);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGDEF | POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETPGROUP);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, executable.c_str(), &actions, &attr, argv.data(), environ);
  posix_spawnattr_destroy(&attr);
  posix_spawn_file_actions_destroy(&actions);
  return rc == 0 ? pid : -1;
}

}  // namespace

ChildrenResult runChildren(const std::string& executable, const std::vector<ChildSpec>& specs, int jobs,
                           const std::function<void(std::size_t, int)>& on_done) {
  detail::require(jobs >= 1, "runChildren jobs must be >= 1, got " + std::to_string(jobs));
  const HeldSignals held;
  ChildrenResult result;
  result.status.assign(specs.size(), kNotStarted);
  std::map<pid_t, std::size_t> running;
  std::size_t next = 0;
  std::chrono::steady_clock::time_point last_forward{};
  const auto done = [&](std::size_t i, int s) {
    result.status[i] = s;
    if (on_done) on_done(i, s);
  };
  // An interruption already held back (by the caller's HeldSignals) stops the batch before it starts.
  for (int sig = held.wait(0.0); sig != 0; sig = held.wait(0.0)) {
    if ((sig == SIGINT || sig == SIGTERM) && result.signal == 0) result.signal = sig;
  }
  for (;;) {
    while (result.signal == 0 && next < specs.size() && static_cast<int>(running.size()) < jobs) {
      const pid_t pid = spawn(executable, specs[next], held.childMask());
      if (pid < 0) {
        done(next, kSpawnFailed);
      } else {
        running[pid] = next;
      }
      ++next;
    }
    // Reap every child that has ended (one SIGCHLD may stand for several).
    for (;;) {
      int ws = 0;
      const pid_t pid = waitpid(-1, &ws, WNOHANG);
      if (pid < 0 && errno == EINTR) continue;
      if (pid <= 0) break;
      const auto it = running.find(pid);
      if (it == running.end()) continue;  // not one of ours
      const std::size_t i = it->second;
      running.erase(it);
      done(i, statusOf(ws));
    }
    if (running.empty() && (result.signal != 0 || next == specs.size())) break;
    if (running.empty()) continue;  // room for the next child
    // Sleep until a child ends or an interruption comes (the timeout is only a safety net).
    const int sig = held.wait(1.0);
    if (sig == SIGINT || sig == SIGTERM) {
      // Told once per request: a repeat within kRepeatWindow is the same one delivered twice; a
      // later one makes the children stop at once (InterruptCatcher).
      const auto now = std::chrono::steady_clock::now();
      if (result.signal == 0 || now - last_forward >= std::chrono::duration<double>(kRepeatWindow)) {
        if (result.signal == 0) result.signal = sig;
        last_forward = now;
        for (const auto& [pid, index] : running) kill(pid, sig);
      }
    }
  }
  return result;
}

std::string selfExecutable() {
  std::error_code ec;
  const auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) throw Error("cannot find the running executable (/proc/self/exe): " + ec.message());
  return p.string();
}

}  // namespace real::tool
