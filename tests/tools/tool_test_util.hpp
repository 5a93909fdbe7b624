#pragma once

#include <filesystem>
#include <string>

namespace real::tool::test {

/// A fresh, empty folder under the build tree for one test's files.
inline std::filesystem::path freshDir(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::path(REAL_TOOL_TEST_DIR) / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace real::tool::test
