#include "real-explore/process.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>

#include <cerrno>
#include <map>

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

/// Starts one child; returns its pid, or -1 when it could not be started.
pid_t spawn(const std::string& executable, const ChildSpec& spec) {
  std::vector<std::string> argv_strings{executable};
  argv_strings.insert(argv_strings.end(), spec.args.begin(), spec.args.end());
  std::vector<char*> argv;
  for (std::string& s : argv_strings) argv.push_back(s.data());
  argv.push_back(nullptr);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, spec.log_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, executable.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  return rc == 0 ? pid : -1;
}

}  // namespace

std::vector<int> runChildren(const std::string& executable, const std::vector<ChildSpec>& specs, int jobs,
                             const std::function<void(std::size_t, int)>& on_done) {
  detail::require(jobs >= 1, "runChildren jobs must be >= 1, got " + std::to_string(jobs));
  std::vector<int> status(specs.size(), kSpawnFailed);
  std::map<pid_t, std::size_t> running;
  std::size_t next = 0;
  const auto done = [&](std::size_t i, int s) {
    status[i] = s;
    if (on_done) on_done(i, s);
  };
  while (next < specs.size() || !running.empty()) {
    while (next < specs.size() && static_cast<int>(running.size()) < jobs) {
      const pid_t pid = spawn(executable, specs[next]);
      if (pid < 0) {
        done(next, kSpawnFailed);
      } else {
        running[pid] = next;
      }
      ++next;
    }
    if (running.empty()) continue;
    int ws = 0;
    pid_t pid = -1;
    // Any child: real-explore starts no other processes; a stranger's pid is skipped below.
    for (;;) {
      pid = waitpid(-1, &ws, 0);
      if (pid < 0 && errno == EINTR) continue;
      break;
    }
    if (pid < 0) throw Error("waitpid failed while running bench children");
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    const std::size_t i = it->second;
    running.erase(it);
    done(i, statusOf(ws));
  }
  return status;
}

std::string selfExecutable() {
  std::error_code ec;
  const auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) throw Error("cannot find the running executable (/proc/self/exe): " + ec.message());
  return p.string();
}

}  // namespace real::tool
