// What `run --out` may write into, checked before any simulation, and how it writes.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <csignal>
#include <fstream>
#include <sstream>

#include "real-explore/app.hpp"
#include "real-explore/output_folder.hpp"
#include "real-explore/report.hpp"
#include "real/core/error.hpp"
#include "synthetic_run.hpp"
#include "tool_test_util.hpp"

using namespace real;
using namespace real::tool;
namespace fs = std::filesystem;

namespace {

struct Result {
  int status;
  std::string out, err;
};

/// runApp with the synthetic loop, counting how often the loop ran.
Result app(std::vector<std::string> args, int* loops = nullptr) {
  args.insert(args.begin(), "real-explore");
  std::ostringstream out, err;
  const RunOneFn counted = [loops](const RunRequest& r, const ProgressCallback& p) {
    if (loops) ++*loops;
    return test::syntheticRun(r, p);
  };
  const int status = runApp(args, counted, out, err, false);
  return {status, out.str(), err.str()};
}

}  // namespace

TEST_CASE("run --out refuses a non-empty folder that holds no run of the command, unless --force", "[tool][output]") {
  const auto dir = test::freshDir("out_refuse");
  std::ofstream(dir / "events.csv") << "precious\n";
  std::ofstream(dir / "notes.txt") << "mine\n";
  int loops = 0;
  const Result refused = app({"run", "--quiet", "--out", dir.string()}, &loops);
  CHECK(refused.status == kExitBadInput);
  CHECK_THAT(refused.err, Catch::Contains("--out '" + dir.string() + "' is not empty") &&
                              Catch::Contains("events.csv, notes.txt") && Catch::Contains("--force"));
  CHECK(loops == 0);  // refused before simulating
  CHECK(test::fileText(dir / "events.csv") == "precious\n");

  const Result forced = app({"run", "--quiet", "--force", "--out", dir.string()}, &loops);
  CHECK(forced.status == kExitComplete);
  CHECK(test::fileText(dir / "events.csv").rfind("t,kind,detail", 0) == 0);  // a run's own name: replaced
  CHECK(test::fileText(dir / "notes.txt") == "mine\n");                     // anything else: kept

  // The same command again may replace its own earlier run; another command may not.
  CHECK(app({"run", "--quiet", "--out", dir.string()}, &loops).status == kExitComplete);
  const Result other = app({"run", "--quiet", "--seed", "2", "--out", dir.string()}, &loops);
  CHECK(other.status == kExitBadInput);
  CHECK_THAT(other.err, Catch::Contains("holds a run of another command") && Catch::Contains("--seed 1"));
  CHECK(loops == 2);
  CHECK(readMetrics(dir / "metrics.json").seed == 1);
  // command.txt holds the canonical command: --vmax resolved, no --out or --quiet.
  const std::string command = test::fileText(dir / "command.txt");
  CHECK(command.rfind("real-explore run --max-time 1200 ", 0) == 0);
  CHECK_THAT(command, Catch::Contains(" --vmax 1.5 --planner real --seed 1"));
  CHECK(command.find("--out") == std::string::npos);
}

TEST_CASE("run --out refuses the root and system folders, even with --force", "[tool][output]") {
  for (const std::string folder : {"/", "/usr", "/usr/share/real-explore-test", "/etc/x", "/tmp", "/home", "/proc/self"}) {
    for (const bool force : {false, true}) {
      INFO(folder << (force ? " --force" : ""));
      int loops = 0;
      std::vector<std::string> args{"run", "--quiet", "--out", folder};
      if (force) args.push_back("--force");
      const Result r = app(args, &loops);
      CHECK(r.status == kExitBadInput);
      CHECK_THAT(r.err, Catch::Contains("--out '" + folder + "' is "));
      CHECK(loops == 0);
    }
  }
  CHECK_FALSE(fs::exists("/metrics.json.partial"));
  CHECK_NOTHROW(refuseSystemFolder("--out", "/tmp/real-explore-run"));  // one's own folder in /tmp is fine
  CHECK_NOTHROW(refuseSystemFolder("--out", "/var/tmp/x"));
}

TEST_CASE("An unwritable --out is found before the simulation, with the reason", "[tool][output]") {
  const auto dir = test::freshDir("out_unwritable");
  std::ofstream(dir / "plain_file") << "x\n";
  int loops = 0;
  const Result under_file = app({"run", "--quiet", "--out", (dir / "plain_file" / "run").string()}, &loops);
  CHECK(under_file.status == kExitBadInput);
  CHECK_THAT(under_file.err, Catch::Contains("cannot be created") && Catch::Contains("plain_file' is not a folder"));
  // The system's own reason, whoever runs the test (root included): a name longer than 255 bytes.
  const Result too_long = app({"run", "--quiet", "--out", (dir / std::string(300, 'x')).string()}, &loops);
  CHECK(too_long.status == kExitBadInput);
  CHECK_THAT(too_long.err, Catch::Contains("cannot be created: making '") && Catch::Contains("failed: File name too long"));
  const Result is_file = app({"run", "--quiet", "--out", (dir / "plain_file").string()}, &loops);
  CHECK(is_file.status == kExitBadInput);
  CHECK_THAT(is_file.err, Catch::Contains("exists and is not a folder"));
  if (geteuid() != 0) {
    fs::create_directories(dir / "locked");
    fs::permissions(dir / "locked", fs::perms::owner_read | fs::perms::owner_exec);
    const Result locked = app({"run", "--quiet", "--out", (dir / "locked" / "run").string()}, &loops);
    fs::permissions(dir / "locked", fs::perms::owner_all);
    CHECK(locked.status == kExitBadInput);
    CHECK_THAT(locked.err, Catch::Contains("Permission denied"));
  } else {
    WARN("running as root: the permission case is not testable (root writes anywhere)");
  }
  CHECK(loops == 0);
}

TEST_CASE("A rejected run leaves no folder behind", "[tool][output]") {
  const auto dir = test::freshDir("out_rejected");
  std::ostringstream out, err;
  const RunOneFn refuses = [](const RunRequest&, const ProgressCallback&) -> sim::RunRecord {
    throw Error("SimulationTask.start_W (6, 6, 1.4) is inside an obstacle");
  };
  const int status = runApp({"real-explore", "run", "--quiet", "--out", (dir / "a" / "b").string()}, refuses, out, err, false);
  CHECK(status == kExitBadInput);
  CHECK(fs::is_empty(dir));  // neither a nor a/b: the writability test removed what it made
}

TEST_CASE("Files are renamed into place once complete", "[tool][output]") {
  const auto dir = test::freshDir("out_atomic");
  std::ofstream(dir / "table.md") << "old\n";
  REQUIRE_THROWS_WITH(writeAtomically(dir / "table.md",
                                      [](const fs::path& tmp) {
                                        std::ofstream(tmp) << "half";
                                        throw Error("disk full");
                                      }),
                      "disk full");
  CHECK(test::fileText(dir / "table.md") == "old\n");  // the old file stands, whole
  CHECK_FALSE(fs::exists(dir / "table.md.partial"));
  writeTextAtomically(dir / "table.md", "new\n");
  CHECK(test::fileText(dir / "table.md") == "new\n");

  // A whole run leaves only final names, metrics.json among them.
  REQUIRE(app({"run", "--quiet", "--out", (dir / "run").string()}).status == kExitComplete);
  for (const auto& e : fs::directory_iterator(dir / "run")) CHECK(e.path().extension() != ".partial");
  CHECK(fs::exists(dir / "run" / "metrics.json"));
}

TEST_CASE("An interrupted run writes what it has, says so, and exits 128 + the signal", "[tool][output]") {
  const auto dir = test::freshDir("out_interrupted");
  // The loop is told of SIGTERM at t = 20 s, as the real loop is by a kill: the run stops there.
  const RunOneFn interrupted_at_20s = [](const RunRequest& r, const ProgressCallback& p) {
    return test::syntheticRun(r, [&p](const Progress& progress) {
      if (progress.sim_time_s == 20.0) std::raise(SIGTERM);
      if (p) p(progress);
    });
  };
  std::ostringstream out, err;
  const int status = runApp({"real-explore", "run", "--out", (dir / "run").string()}, interrupted_at_20s, out, err, false);
  CHECK(status == 128 + SIGTERM);
  CHECK_THAT(err.str(), Catch::Contains("interrupted by SIGTERM") && Catch::Contains("status interrupted"));
  const RunMetrics m = readMetrics(dir / "run" / "metrics.json");
  CHECK(m.status == "interrupted");
  CHECK_FALSE(m.exploration_time_s);
  CHECK(m.sim_time_s == Approx(20.0));
  for (const char* f : {"events.csv", "timeline.csv", "coverage.png", "topdown.png", "map.bt", "command.txt"}) {
    CHECK(fs::exists(dir / "run" / f));
  }
}
