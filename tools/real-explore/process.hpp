#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace real::tool {

/// One child process: its arguments after the program name, and the file that receives its
/// standard output and error.
struct ChildSpec {
  std::vector<std::string> args;
  std::filesystem::path log_file;
};

/// Status of a spec runChildren() did not start because it was interrupted first.
constexpr int kNotStarted = -1;

/// What runChildren() ended with.
struct ChildrenResult {
  /// Per spec, in spec order: the exit code, 128 + signal number when a signal ended it, 127
  /// when it could not be started, kNotStarted when an interruption came first.
  std::vector<int> status;
  int signal = 0;  ///< the SIGINT or SIGTERM that interrupted the batch, 0 when none came
};

/// Runs `executable` once per spec with at most `jobs` children at a time. Each child runs in
/// its own process group with SIGINT and SIGTERM at their defaults, so that a terminal's Ctrl-C
/// or `timeout` reaches only this process: when SIGINT or SIGTERM comes, no further child is
/// started, the signal is forwarded to every running child (once per signal received), and
/// runChildren waits for them all before it returns. `on_done(index, status)` is called as
/// each child ends.
ChildrenResult runChildren(const std::string& executable, const std::vector<ChildSpec>& specs, int jobs,
                           const std::function<void(std::size_t, int)>& on_done);

/// The running executable's path (/proc/self/exe).
std::string selfExecutable();

}  // namespace real::tool
