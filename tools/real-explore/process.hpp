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

/// Runs `executable` once per spec with at most `jobs` children at a time, and returns their
/// exit statuses in spec order: the exit code, 128 + signal number when a signal ended it, 127
/// when it could not be started. `on_done(index, status)` is called as each child ends.
std::vector<int> runChildren(const std::string& executable, const std::vector<ChildSpec>& specs, int jobs,
                             const std::function<void(std::size_t, int)>& on_done);

/// The running executable's path (/proc/self/exe).
std::string selfExecutable();

}  // namespace real::tool
