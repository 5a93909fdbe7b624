#include "real-explore/output_folder.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

#include "real/core/error.hpp"

namespace real::tool {
namespace {

namespace fs = std::filesystem;

std::string quoted(const fs::path& p) { return "'" + p.string() + "'"; }

std::string systemMessage(int error) { return std::strerror(error); }

}  // namespace

void refuseSystemFolder(const std::string& flag, const fs::path& dir) {
  std::error_code ec;
  const fs::path p = fs::weakly_canonical(fs::absolute(dir), ec);
  const fs::path full = ec ? fs::absolute(dir).lexically_normal() : p;
  // Folders whose contents belong to the system: neither they nor anything under them.
  static const std::vector<fs::path> system_trees{"/bin", "/boot", "/dev",  "/etc",  "/lib",  "/lib32", "/lib64",
                                                  "/libx32", "/proc", "/run", "/sbin", "/sys", "/usr"};
  // Folders that hold other folders: not themselves (a run of one's own inside them is fine).
  std::vector<fs::path> containers{"/", "/home", "/media", "/mnt", "/opt", "/root", "/srv", "/tmp", "/var"};
  if (const char* home = std::getenv("HOME"); home != nullptr && *home != '\0') {
    containers.push_back(fs::weakly_canonical(home, ec));
  }
  const auto refuse = [&](const std::string& why) {
    throw Error(flag + " '" + dir.string() + "' is " + why +
                ": real-explore writes only into a folder of its own (a new one, e.g. " + flag +
                " my-run); --force does not change that");
  };
  for (const fs::path& c : containers) {
    if (full == c) refuse(c == "/" ? "the root folder" : "a folder that holds other folders (" + c.string() + ")");
  }
  for (const fs::path& s : system_trees) {
    const auto [end_s, end_p] = std::mismatch(s.begin(), s.end(), full.begin(), full.end());
    if (end_s == s.end()) refuse("a system folder (" + s.string() + ")");
  }
}

std::string describeContents(const fs::path& dir, std::size_t max) {
  std::vector<std::string> names;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    names.push_back(it->path().filename().string() + (it->is_directory(ec) ? "/" : ""));
  }
  std::sort(names.begin(), names.end());
  std::string text;
  for (std::size_t i = 0; i < names.size() && i < max; ++i) text += (i ? ", " : "") + names[i];
  if (names.size() > max) text += " and " + std::to_string(names.size() - max) + " more";
  return text;
}

void requireWritable(const std::string& flag, const fs::path& dir) {
  const std::string what = flag + " " + quoted(dir);
  std::error_code ec;
  if (fs::exists(dir, ec)) {
    if (!fs::is_directory(dir, ec)) throw Error(what + " exists and is not a folder");
    const fs::path probe = dir / (".real-explore-write-test-" + std::to_string(getpid()));
    const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0600);
    if (fd < 0) throw Error(what + " is not writable: " + systemMessage(errno));
    ::close(fd);
    ::unlink(probe.c_str());
    return;
  }
  // The first missing folder of the path: creating it is the test.
  fs::path missing = fs::absolute(dir).lexically_normal();
  if (missing.filename().empty()) missing = missing.parent_path();
  fs::path parent = missing.parent_path();
  while (!fs::exists(parent, ec) && parent != parent.parent_path()) {
    missing = parent;
    parent = parent.parent_path();
  }
  if (!fs::is_directory(parent, ec)) {
    throw Error(what + " cannot be created: " + quoted(parent) + " is not a folder");
  }
  if (::mkdir(missing.c_str(), 0755) != 0) {
    throw Error(what + " cannot be created: making " + quoted(missing) + " failed: " + systemMessage(errno));
  }
  ::rmdir(missing.c_str());
}

void writeAtomically(const fs::path& file, const std::function<void(const fs::path&)>& write) {
  const fs::path partial = fs::path(file.string() + ".partial");
  try {
    write(partial);
  } catch (...) {
    std::error_code ec;
    fs::remove(partial, ec);
    throw;
  }
  if (std::rename(partial.c_str(), file.c_str()) != 0) {
    const int error = errno;
    std::error_code ec;
    fs::remove(partial, ec);
    throw Error("cannot write " + quoted(file) + ": renaming " + quoted(partial) + " failed: " + systemMessage(error));
  }
}

void writeTextAtomically(const fs::path& file, const std::string& text) {
  writeAtomically(file, [&](const fs::path& tmp) {
    std::ofstream out(tmp);
    if (!out) throw Error("cannot write " + quoted(file) + ": " + systemMessage(errno));
    out << text;
    out.flush();
    if (!out) throw Error("writing " + quoted(file) + " failed: " + systemMessage(errno));
  });
}

std::optional<std::string> readText(const fs::path& file) {
  std::ifstream in(file);
  if (!in) return std::nullopt;
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace real::tool
