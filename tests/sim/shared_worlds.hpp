#pragma once
// Test helper: the worlds of ../shared/worlds (REAL_SHARED_DIR), which a checkout may lack.
// Each test asks for the files of the one world it reads, so a missing world skips only the
// tests that need it, with a message naming the file that is absent.

#include <filesystem>
#include <initializer_list>
#include <string>

#include <catch2/catch.hpp>

namespace real::sim::test {

inline std::filesystem::path sharedWorlds() { return std::filesystem::path(REAL_SHARED_DIR) / "worlds"; }

/// True when every one of `files` (relative to ../shared/worlds/<world>/) exists; otherwise
/// WARNs "skipped: <first missing file> is absent" and returns false.
inline bool haveWorld(const std::string& world, std::initializer_list<const char*> files) {
  for (const char* file : files) {
    const std::filesystem::path path = sharedWorlds() / world / file;
    if (!std::filesystem::exists(path)) {
      WARN("skipped: " << path.string() << " is absent");
      return false;
    }
  }
  return true;
}

}  // namespace real::sim::test
