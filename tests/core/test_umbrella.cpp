// <real/real.hpp> is what a host includes (README, examples/consumer): it must list every
// public header of real::real, except the documented exclusions.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

namespace {

namespace fs = std::filesystem;

bool excluded(const std::string& relative) {
  // Not part of the core's embedding API (real.hpp says why), or private.
  for (const char* prefix : {"real/sim/", "real/io/", "real/baselines/"})
    if (relative.rfind(prefix, 0) == 0) return true;
  return relative.find("/detail/") != std::string::npos || relative == "real/real.hpp";
}

}  // namespace

TEST_CASE("The umbrella header includes every public header of the core", "[core]") {
  const fs::path include_dir = fs::path(REAL_SOURCE_DIR) / "include";
  std::ifstream umbrella(include_dir / "real" / "real.hpp");
  REQUIRE(umbrella.good());
  std::stringstream text;
  text << umbrella.rdbuf();

  std::set<std::string> expected;
  for (const auto& entry : fs::recursive_directory_iterator(include_dir / "real")) {
    if (!entry.is_regular_file() || entry.path().extension() != ".hpp") continue;
    const std::string relative = fs::relative(entry.path(), include_dir).generic_string();
    if (!excluded(relative)) expected.insert(relative);
  }
  REQUIRE(expected.size() >= 20);  // the scan found the headers at all
  for (const std::string& header : expected) {
    INFO(header);
    CHECK(text.str().find("#include \"" + header + "\"") != std::string::npos);
  }
}
