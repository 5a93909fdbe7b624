// bench as a sweep that survives interruption (signals, --resume) and scales out on another
// engine (--list-jobs, --collect): end to end through child processes.
#include <catch2/catch.hpp>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <algorithm>
#include <map>
#include <thread>

#include "real-explore/bench.hpp"
#include "real-explore/process.hpp"
#include "real-explore/report.hpp"
#include "real-explore/sweep.hpp"
#include "tool_test_util.hpp"

using namespace real;
using namespace real::tool;
namespace fs = std::filesystem;

namespace {

/// results.csv's rows by run_dir, without the wall-clock columns (the only ones that may differ
/// between two runs of the same seed).
std::map<std::string, std::vector<std::string>> resultsWithoutWallClock(const fs::path& file) {
  std::istringstream in(test::fileText(file));
  std::string line;
  std::getline(in, line);
  const auto header = splitCsvLine(line);
  std::map<std::string, std::vector<std::string>> rows;
  while (std::getline(in, line)) {
    const auto f = splitCsvLine(line);
    std::vector<std::string> kept;
    std::string run_dir;
    for (std::size_t i = 0; i < header.size() && i < f.size(); ++i) {
      if (header[i] == "run_dir") run_dir = f[i];
      if (header[i] == "wall_time_s" || header[i].rfind("planning_ms_", 0) == 0) continue;
      kept.push_back(header[i] + "=" + f[i]);
    }
    rows[run_dir] = kept;
  }
  return rows;
}

std::map<std::string, std::string> statuses(const fs::path& results) {
  std::map<std::string, std::string> s;
  for (const auto& [run, fields] : resultsWithoutWallClock(results)) s[run] = fields.front().substr(7);  // "status="
  return s;
}

/// Runs `exe args` to the end (output to `log`) and returns its status.
int runTool(const std::string& exe, const std::vector<std::string>& args, const fs::path& log) {
  return runChildren(exe, {ChildSpec{args, log}}, 1, nullptr).status.front();
}

}  // namespace

TEST_CASE("SIGTERM stops a sweep cleanly, --resume finishes it as if never stopped", "[tool][sweep]") {
  const auto dir = test::freshDir("sweep_resume");
  const std::string sweep = (dir / "sweep").string();
  const std::vector<std::string> args{"bench", "--planners", "real,nbvp", "--vmax", "1", "--runs", "3",
                                      "--jobs", "2", "--out", sweep};
  // Paced: each synthetic run flies for at least 5 s of wall time.
  setenv("REAL_SYNTHETIC_PACE", "0.03", 1);
  const pid_t bench = test::startProcess(REAL_EXPLORE_SYNTHETIC, args, dir / "interrupted.log");
  unsetenv("REAL_SYNTHETIC_PACE");
  REQUIRE(bench > 0);
  // Signal once the first two runs fly (each says so in its log.txt), however slow the machine.
  const auto flying = [&](const char* run) {
    return test::fileText(dir / "sweep" / "runs" / run / "log.txt").find("synthetic loop: flying") != std::string::npos;
  };
  for (int i = 0; i < 600 && !(flying("real-v1-s1") && flying("real-v1-s2")); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  REQUIRE(flying("real-v1-s1"));
  REQUIRE(flying("real-v1-s2"));
  kill(bench, SIGTERM);
  const int status = test::waitProcess(bench);
  INFO(test::fileText(dir / "interrupted.log"));
  CHECK(status == 128 + SIGTERM);
  CHECK(test::processesMentioning(sweep).empty());  // every child was told and waited for
  CHECK_THAT(test::fileText(dir / "interrupted.log"), Catch::Contains("--resume " + sweep));

  const auto marked = statuses(dir / "sweep" / "results.csv");
  REQUIRE(marked.size() == 6);
  CHECK(marked.at("runs/real-v1-s1") == "interrupted");
  CHECK(marked.at("runs/real-v1-s2") == "interrupted");
  for (const char* run : {"runs/real-v1-s3", "runs/nbvp-v1-s1", "runs/nbvp-v1-s2", "runs/nbvp-v1-s3"}) {
    CHECK(marked.at(run) == "not run");
  }
  CHECK(readMetrics(dir / "sweep" / "runs" / "real-v1-s1" / "metrics.json").status == "interrupted");
  CHECK_THAT(test::fileText(dir / "sweep" / "table.md"), Catch::Contains("**Incomplete sweep**: 0 of 6 runs"));

  // A rerun into the folder is refused (it would redo or mix the sweep); --resume finishes it.
  CHECK(runTool(REAL_EXPLORE_SYNTHETIC, args, dir / "rerun.log") == 2);
  CHECK_THAT(test::fileText(dir / "rerun.log"), Catch::Contains("holds this sweep already") && Catch::Contains("--resume"));
  REQUIRE(runTool(REAL_EXPLORE_SYNTHETIC, {"bench", "--resume", sweep, "--jobs", "2"}, dir / "resume.log") == 0);
  const auto resumed = statuses(dir / "sweep" / "results.csv");
  CHECK(resumed.at("runs/real-v1-s1") == "complete");
  CHECK(resumed.at("runs/nbvp-v1-s2") == "stuck");  // the synthetic loop's designed failure

  // The same sweep never interrupted gives the same files (but for wall-clock times).
  std::vector<std::string> straight = args;
  straight.back() = (dir / "straight").string();
  REQUIRE(runTool(REAL_EXPLORE_SYNTHETIC, straight, dir / "straight.log") == 0);
  CHECK(resultsWithoutWallClock(dir / "sweep" / "results.csv") == resultsWithoutWallClock(dir / "straight" / "results.csv"));
  CHECK(test::fileText(dir / "sweep" / "table.md") == test::fileText(dir / "straight" / "table.md"));

  // A second --resume has nothing left to run: every run is skipped as done.
  const auto t_before = fs::last_write_time(dir / "sweep" / "runs" / "real-v1-s1" / "metrics.json");
  REQUIRE(runTool(REAL_EXPLORE_SYNTHETIC, {"bench", "--resume", sweep}, dir / "resume2.log") == 0);
  CHECK(fs::last_write_time(dir / "sweep" / "runs" / "real-v1-s1" / "metrics.json") == t_before);
  CHECK(resultsWithoutWallClock(dir / "sweep" / "results.csv") == resultsWithoutWallClock(dir / "straight" / "results.csv"));
}

TEST_CASE("bench refuses a folder it did not write, and --force overrides", "[tool][sweep]") {
  const auto dir = test::freshDir("sweep_refuse");
  std::ofstream(dir / "results.csv") << "precious\n";
  const std::vector<std::string> args{"bench", "--planners", "real", "--vmax", "1", "--runs", "1", "--out", dir.string()};
  CHECK(runTool(REAL_EXPLORE_SYNTHETIC, args, dir / "../sweep_refuse.log") == 2);
  CHECK_THAT(test::fileText(dir / "../sweep_refuse.log"),
             Catch::Contains("is not empty and holds no sweep") && Catch::Contains("results.csv") && Catch::Contains("--force"));
  CHECK(test::fileText(dir / "results.csv") == "precious\n");
  std::vector<std::string> forced = args;
  forced.push_back("--force");
  CHECK(runTool(REAL_EXPLORE_SYNTHETIC, forced, dir / "../sweep_refuse.log") == 0);
  CHECK(statuses(dir / "results.csv").at("runs/real-v1-s1") == "complete");
}

TEST_CASE("bench --list-jobs prints self-contained run commands, and --collect builds the table from their folders", "[tool][sweep]") {
  const auto dir = test::freshDir("sweep_list");
  const std::string sweep = (dir / "sweep").string();
  REQUIRE(runTool(REAL_EXPLORE_SYNTHETIC,
                  {"bench", "--planners", "real,nbvp", "--vmax", "1,2", "--runs", "2", "--list-jobs", "--out", sweep},
                  dir / "jobs.txt") == 0);
  std::istringstream jobs(test::fileText(dir / "jobs.txt"));
  std::vector<std::string> lines;
  for (std::string line; std::getline(jobs, line);) lines.push_back(line);
  REQUIRE(lines.size() == 8);
  CHECK(lines.front().rfind(std::string(REAL_EXPLORE_SYNTHETIC) + " run ", 0) == 0);  // the absolute executable
  CHECK_THAT(lines.front(), Catch::Contains("--out " + sweep + "/runs/real-v1-s1") && Catch::Contains("--quiet"));
  CHECK(fs::exists(dir / "sweep" / "bench.json"));
  CHECK_FALSE(fs::exists(dir / "sweep" / "runs"));  // nothing was run
  // Any engine runs the lines (here a shell, from another folder: nothing is relative), then
  // --collect writes what bench would have.
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (i == 3) continue;  // one job "lost" by the engine
    const bool stuck = i == 5 || i == 7;  // nbvp seed 2 (the synthetic loop's designed failure)
    CHECK(runTool("/bin/sh", {"-c", "cd / && " + lines[i]}, dir / "job.log") == (stuck ? 4 : 0));
  }
  REQUIRE(runTool(REAL_EXPLORE_SYNTHETIC, {"bench", "--collect", sweep}, dir / "collect.log") == 0);
  const auto s = statuses(dir / "sweep" / "results.csv");
  REQUIRE(s.size() == 8);
  CHECK(s.at("runs/real-v2-s2") == "not run");
  CHECK(s.at("runs/nbvp-v1-s2") == "stuck");
  CHECK_THAT(test::fileText(dir / "sweep" / "table.md"), Catch::Contains("7 of 8 runs have results"));
  // With --resume, --list-jobs lists only what is left.
  REQUIRE(runTool(REAL_EXPLORE_SYNTHETIC, {"bench", "--resume", sweep, "--list-jobs"}, dir / "left.txt") == 0);
  const std::string left = test::fileText(dir / "left.txt");
  CHECK(std::count(left.begin(), left.end(), '\n') == 1);
  CHECK_THAT(left, Catch::Contains("runs/real-v2-s2 --force --quiet"));
}

#ifdef REAL_EXPLORE_EXE
TEST_CASE("timeout -s TERM on real-explore bench --jobs 2 leaves no process and marks the runs", "[tool][sweep][sim]") {
  const auto dir = test::freshDir("sweep_timeout");
  const std::string sweep = (dir / "sweep").string();
  // Three full built-in maze runs (each well over 5 s of wall time), two at a time.
  const int status = runTool("/usr/bin/timeout", {"-s", "TERM", "5", REAL_EXPLORE_EXE, "bench", "--world", "builtin:maze",
                                                  "--planners", "real", "--vmax", "1.5", "--runs", "3", "--jobs", "2",
                                                  "--max-time", "1200", "--out", sweep},
                             dir / "bench.log");
  INFO(test::fileText(dir / "bench.log"));
  CHECK(status == 124);  // timeout's own status: it had to stop the command
  CHECK(test::processesMentioning(sweep).empty());
  const auto s = statuses(dir / "sweep" / "results.csv");
  REQUIRE(s.size() == 3);
  CHECK(s.at("runs/real-v1.5-s1") == "interrupted");
  CHECK(s.at("runs/real-v1.5-s2") == "interrupted");
  CHECK(s.at("runs/real-v1.5-s3") == "not run");
  const RunMetrics m = readMetrics(dir / "sweep" / "runs" / "real-v1.5-s1" / "metrics.json");
  CHECK(m.status == "interrupted");
  CHECK(m.sim_time_s < 1200.0);
}
#endif

#if defined(REAL_EXPLORE_EXE) && defined(REAL_PARALLEL_EXE)
TEST_CASE("bench --list-jobs piped to GNU parallel, then --collect, gives the table of bench --jobs 2", "[tool][sweep][sim]") {
  const auto dir = test::freshDir("sweep_parallel");
  const std::vector<std::string> sweep{"bench", "--world", "builtin:maze", "--bounds", "0,0,0,8,8,3", "--planners", "real",
                                       "--vmax", "1.5", "--runs", "2", "--max-time", "300"};
  std::vector<std::string> here = sweep, listed = sweep;
  here.insert(here.end(), {"--jobs", "2", "--out", (dir / "bench").string()});
  listed.insert(listed.end(), {"--list-jobs", "--out", (dir / "listed").string()});
  REQUIRE(runTool(REAL_EXPLORE_EXE, here, dir / "bench.log") == 0);
  REQUIRE(runTool(REAL_EXPLORE_EXE, listed, dir / "jobs.txt") == 0);
  const std::string pipeline = std::string(REAL_PARALLEL_EXE) + " --will-cite -j2 < '" + (dir / "jobs.txt").string() + "'";
  // parallel's status is the number of runs that did not exit 0: both complete (75 s and 47 s).
  CHECK(runTool("/bin/sh", {"-c", pipeline}, dir / "parallel.log") == 0);
  INFO(test::fileText(dir / "parallel.log"));
  REQUIRE(runTool(REAL_EXPLORE_EXE, {"bench", "--collect", (dir / "listed").string()}, dir / "collect.log") == 0);
  const auto a = resultsWithoutWallClock(dir / "bench" / "results.csv");
  CHECK(a.size() == 2);
  CHECK(a == resultsWithoutWallClock(dir / "listed" / "results.csv"));
  CHECK(test::fileText(dir / "bench" / "table.md") == test::fileText(dir / "listed" / "table.md"));
  CHECK(test::fileText(dir / "bench" / "ape.png") == test::fileText(dir / "listed" / "ape.png"));
}
#endif
