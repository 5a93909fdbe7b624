// What `run` checks and decides before it simulates (the speed's source, the start), and what
// a stopped or killed run leaves behind.
#include <catch2/catch.hpp>

#include <chrono>
#include <csignal>
#include <fstream>
#include <sstream>
#include <thread>

#include "real-explore/app.hpp"
#include "real-explore/report.hpp"
#include "real-explore/scenario_request.hpp"
#include "synthetic_run.hpp"
#include "tool_test_util.hpp"

using namespace real;
using namespace real::tool;
namespace fs = std::filesystem;

namespace {

int app(std::vector<std::string> args) {
  args.insert(args.begin(), "real-explore");
  std::ostringstream out, err;
  const int status = runApp(args, &test::syntheticRun, out, err, false);
  INFO(err.str());
  return status;
}

/// A scenario folder `dir/NAME` whose scenario.yaml lists `speeds` (the world file is a stub:
/// the synthetic loop never reads it).
fs::path scenarioWithSpeeds(const fs::path& dir, const std::string& name, const std::string& speeds) {
  fs::create_directories(dir / name);
  std::ofstream(dir / name / "w.world") << "<sdf version='1.6'><world name='w'/></sdf>\n";
  std::ofstream(dir / name / "scenario.yaml") << "world: w.world\nv_max: " << speeds << "\n";
  return dir / name / "scenario.yaml";
}

}  // namespace

TEST_CASE("v_max comes from the scenario, then the config file, then --vmax when given", "[tool][run]") {
  const auto dir = test::freshDir("run_vmax");
  const std::string one = scenarioWithSpeeds(dir, "one", "2.0").string();
  const std::string list = scenarioWithSpeeds(dir, "list", "[0.75, 1.5, 2.5]").string();
  std::ofstream(dir / "fast.yaml") << "v_max: 0.9\n";
  std::ofstream(dir / "radius.yaml") << "vehicle_radius: 0.45\n";
  const std::string fast = (dir / "fast.yaml").string(), radius = (dir / "radius.yaml").string();
  int n = 0;
  const auto speedOf = [&](std::vector<std::string> args) {
    const fs::path out = dir / "runs" / std::to_string(++n);
    args.insert(args.begin(), "run");
    args.insert(args.end(), {"--quiet", "--out", out.string()});
    REQUIRE(app(args) == kExitComplete);
    return readMetrics(out / "metrics.json").v_max;
  };
  CHECK(speedOf({"--scenario", one}) == 2.0);                             // the scenario's single speed
  CHECK(speedOf({"--scenario", list}) == 1.5);                            // a list: ExplorerOptions' default
  CHECK(speedOf({"--scenario", one, "--config", fast}) == 0.9);           // the file over the scenario
  CHECK(speedOf({"--scenario", one, "--config", radius}) == 2.0);         // a file without v_max keeps it
  CHECK(speedOf({"--scenario", one, "--config", fast, "--vmax", "1.2"}) == 1.2);  // --vmax last

  // Which source decided is what an invalid speed's message names.
  RunRequest r;
  r.scenario_path = one;
  r.config_path = fast;
  CHECK(plannerOptions(r, resolveScenario(r)).v_max_from == "--config '" + fast + "'");
  // Within --vmax's range, beyond what the paper's velocity-following yaw can turn at.
  std::ofstream(dir / "paper.yaml") << "v_max: 0.9\nheading: follow-velocity\n";
  r.config_path = (dir / "paper.yaml").string();
  r.v_max = 15.0;
  REQUIRE_THROWS_WITH(plannerOptions(r, resolveScenario(r)),
                      Catch::StartsWith("planner options at v_max 15 m/s (from --vmax): PeacockOptions"));

  // bench sweeps the same way: --vmax, else the file's v_max, else the scenario's list.
  BenchRequest b;
  b.base.scenario_path = list;
  CHECK(benchSpeeds(b) == std::vector<double>{0.75, 1.5, 2.5});
  b.base.config_path = radius;
  CHECK(benchSpeeds(b) == std::vector<double>{0.75, 1.5, 2.5});
  b.base.config_path = fast;
  CHECK(benchSpeeds(b) == std::vector<double>{0.9});
  std::ofstream(dir / "first.yaml") << "v_max: 0.75\n";  // equal to the scenario's first speed, still set
  b.base.config_path = (dir / "first.yaml").string();
  CHECK(benchSpeeds(b) == std::vector<double>{0.75});
  b.v_max_list = {1.0, 2.0};
  CHECK(benchSpeeds(b) == std::vector<double>{1.0, 2.0});
}

#ifdef REAL_EXPLORE_EXE
TEST_CASE("real-explore run flies the config file's v_max without --vmax", "[tool][run][sim]") {
  const auto dir = test::freshDir("run_vmax_exe");
  std::ofstream(dir / "slow.yaml") << "v_max: 1.0\n";
  const auto log = dir / "run.log";
  REQUIRE(test::waitProcess(test::startProcess(REAL_EXPLORE_EXE,
                                               {"run", "--config", (dir / "slow.yaml").string(), "--max-time", "2",
                                                "--quiet", "--out", (dir / "run").string()},
                                               log)) == kExitStuckOrTimeout);
  INFO(test::fileText(log));
  CHECK(readMetrics(dir / "run" / "metrics.json").v_max == 1.0);
}

TEST_CASE("A start inside a thick solid is rejected before simulating, naming the position", "[tool][run][sim]") {
  const auto dir = test::freshDir("run_inside_solid");
  std::ofstream(dir / "block.world") << R"(<?xml version="1.0"?>
<sdf version="1.6">
  <world name="block">
    <model name="block">
      <static>true</static>
      <pose>6 6 1.4 0 0 0</pose>
      <link name="link">
        <collision name="collision"><geometry><box><size>4 4 2.8</size></box></geometry></collision>
      </link>
    </model>
  </world>
</sdf>
)";
  const auto log = dir / "run.log";
  const int status = test::waitProcess(test::startProcess(
      REAL_EXPLORE_EXE,
      {"run", "--world", (dir / "block.world").string(), "--bounds", "0,0,0,12,12,3", "--start", "6,6,1.4,0",
       "--max-time", "30", "--quiet", "--out", (dir / "run").string()},
      log));
  const std::string err = test::fileText(log);
  INFO(err);
  CHECK(status == kExitBadInput);
  CHECK_THAT(err, Catch::Contains("start_W (6, 6, 1.4) is inside an obstacle") && Catch::Contains("block"));
  CHECK_FALSE(fs::exists(dir / "run"));
}

TEST_CASE("SIGTERM stops a real run, which writes what it has, and SIGKILL leaves no folder", "[tool][run][sim]") {
  const auto dir = test::freshDir("run_signals");
  const std::vector<std::string> args{"run", "--max-time", "1200", "--quiet", "--out"};
  std::vector<std::string> term_args = args, kill_args = args;
  term_args.push_back((dir / "term").string());
  kill_args.push_back((dir / "kill").string());
  const pid_t term = test::startProcess(REAL_EXPLORE_EXE, term_args, dir / "term.log");
  const pid_t killed = test::startProcess(REAL_EXPLORE_EXE, kill_args, dir / "kill.log");
  REQUIRE(term > 0);
  REQUIRE(killed > 0);
  std::this_thread::sleep_for(std::chrono::seconds(2));
  kill(term, SIGTERM);
  kill(killed, SIGKILL);
  CHECK(test::waitProcess(killed) == 128 + SIGKILL);
  CHECK(test::waitProcess(term) == 128 + SIGTERM);
  INFO(test::fileText(dir / "term.log"));
  CHECK_FALSE(fs::exists(dir / "kill"));  // the folder is made when there is something to put in it
  const RunMetrics m = readMetrics(dir / "term" / "metrics.json");
  CHECK(m.status == "interrupted");
  CHECK(m.sim_time_s < 1200.0);
  CHECK(fs::exists(dir / "term" / "map.bt"));
  CHECK_THAT(test::fileText(dir / "term" / "events.csv"), Catch::Contains(",interrupted,"));
}
#endif
