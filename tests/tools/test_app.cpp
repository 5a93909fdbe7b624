#include <catch2/catch.hpp>

#include <sstream>

#include "real-explore/app.hpp"
#include "real-explore/report.hpp"
#include "synthetic_run.hpp"
#include "tool_test_util.hpp"

using namespace real;
using namespace real::tool;

namespace {

struct Result {
  int status;
  std::string out, err;
};

Result app(std::vector<std::string> args, const RunOneFn& run_one, bool terminal = false) {
  args.insert(args.begin(), "real-explore");
  std::ostringstream out, err;
  const int status = runApp(args, run_one, out, err, terminal);
  return {status, out.str(), err.str()};
}

}  // namespace

TEST_CASE("A loop that refuses its input is reported with exit status 2 and its message", "[tool][app]") {
  // What the simulation loop does with a malformed world file or a start inside a wall.
  const auto dir = test::freshDir("app_bad_input");
  const RunOneFn refuses = [](const RunRequest&, const ProgressCallback&) -> sim::RunRecord {
    throw real::Error("world file 'maze.world' is malformed: no <world> element");
  };
  const Result r = app({"run", "--out", (dir / "x").string()}, refuses);
  CHECK(r.status == kExitBadInput);
  CHECK(r.err.find("world file 'maze.world' is malformed: no <world> element") != std::string::npos);
}

TEST_CASE("run exit statuses follow the outcome", "[tool][app]") {
  const auto dir = test::freshDir("app_status");
  const auto run = [&](std::vector<std::string> extra) {
    std::vector<std::string> a{"run", "--quiet", "--out", (dir / std::to_string(extra.size())).string()};
    a.insert(a.end(), extra.begin(), extra.end());
    return app(a, &test::syntheticRun).status;
  };
  CHECK(run({}) == 0);
  CHECK(run({"--planner", "nearest-frontier", "--seed", "3"}) == 3);   // collision
  CHECK(run({"--planner", "nbvp", "--seed", "2", "--vmax", "1"}) == 4);  // stuck
  CHECK(run({"--max-time", "10"}) == 4);                                 // timeout
  CHECK(readMetrics(dir / "2" / "metrics.json").status == "timeout");
  CHECK(app({"run", "--vmax", "-2"}, &test::syntheticRun).status == 2);
  CHECK(app({"run", "--help"}, &test::syntheticRun).status == 0);
}

TEST_CASE("Progress: live line on a terminal, summary otherwise, nothing when quiet", "[tool][app]") {
  const auto dir = test::freshDir("app_progress");
  const Result quiet = app({"run", "--quiet", "--out", (dir / "q").string()}, &test::syntheticRun, true);
  CHECK(quiet.out.empty());
  CHECK(quiet.err.empty());
  const Result piped = app({"run", "--out", (dir / "p").string()}, &test::syntheticRun, false);
  CHECK(piped.out.find('\r') == std::string::npos);
  CHECK(std::count(piped.out.begin(), piped.out.end(), '\n') == 1);
  CHECK(piped.out.find("complete") != std::string::npos);
  CHECK(piped.out.find((dir / "p").string()) != std::string::npos);
  const Result live = app({"run", "--out", (dir / "l").string()}, &test::syntheticRun, true);
  CHECK(live.out.find("\rt ") != std::string::npos);
  CHECK(live.out.find("coverage") != std::string::npos);
  CHECK(live.out.find("mode local") != std::string::npos);
}
