// The whole simulation loop (real::sim::simulate) with the REAL Explorer as the agent, on a
// small generated maze: determinism, metrics that agree with the run's own records, safety,
// and the errors a bad task gives.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "bits.hpp"
#include "small_maze.hpp"

#include "real/explorer.hpp"
#include "real/sim/agent.hpp"
#include "real/sim/builtin_worlds.hpp"
#include "real/sim/simulation.hpp"

using real::Vec3;
using namespace real::sim;
using real::test::bits;
using real::test::smallMaze;

namespace {

real::ExplorerOptions explorerOptions(const Scenario& scenario) {
  real::ExplorerOptions o = scenarioExplorerOptions(scenario);
  o.v_max = 1.5;
  return o;
}

SimulationTask taskFor(const BuiltinWorld& w) { return scenarioTask(w.scenario, w.world, 1.5); }

RunRecord run(std::uint64_t seed, double max_time = 40.0) {
  const BuiltinWorld& maze = smallMaze();
  const real::ExplorerOptions options = explorerOptions(maze.scenario);
  const auto agent = makeExplorerAgent(options);
  SimulationOptions sim = plannerSimulationOptions(options);
  sim.max_time = max_time;
  sim.seed = seed;
  return simulate(taskFor(maze), *agent, sim);
}

}  // namespace

TEST_CASE("The same seed gives the same run, bit for bit", "[sim][simulation]") {
  const RunRecord a = run(7);
  const RunRecord b = run(7);
  REQUIRE(a.trajectory_gt.size() == b.trajectory_gt.size());
  REQUIRE(a.trajectory_gt.size() > 100);  // 40 s at the sensor rate: the loop really ran
  for (std::size_t k = 0; k < a.trajectory_gt.size(); ++k) {
    for (int i = 0; i < 3; ++i) {
      REQUIRE(bits(a.trajectory_gt[k].p_W[i]) == bits(b.trajectory_gt[k].p_W[i]));
      REQUIRE(bits(a.trajectory_est[k].p_W[i]) == bits(b.trajectory_est[k].p_W[i]));
    }
    REQUIRE(bits(a.trajectory_gt[k].yaw) == bits(b.trajectory_gt[k].yaw));
  }
  REQUIRE(a.events.size() == b.events.size());
  for (std::size_t k = 0; k < a.events.size(); ++k) {
    REQUIRE(a.events[k].kind == b.events[k].kind);
    REQUIRE(a.events[k].detail == b.events[k].detail);
    REQUIRE(bits(a.events[k].t) == bits(b.events[k].t));
  }
  REQUIRE(bits(a.coverage) == bits(b.coverage));
  REQUIRE(bits(a.path_length_m) == bits(b.path_length_m));
  REQUIRE(a.pose_rmse_m.has_value());
  REQUIRE(bits(*a.pose_rmse_m) == bits(*b.pose_rmse_m));
  REQUIRE(a.loop_closures == b.loop_closures);
  REQUIRE(a.outcome == b.outcome);
  REQUIRE(bits(a.rest_time_s) == bits(b.rest_time_s));
  REQUIRE(a.stops == b.stops);
  REQUIRE(bits(a.turn_in_place_rad) == bits(b.turn_in_place_rad));
  REQUIRE(bits(a.max_speed_ratio) == bits(b.max_speed_ratio));
  REQUIRE(bits(a.max_yaw_rate) == bits(b.max_yaw_rate));
  REQUIRE(bits(a.max_accel) == bits(b.max_accel));
  REQUIRE(a.global_plans == b.global_plans);
  REQUIRE(a.global_arrivals == b.global_arrivals);
}

TEST_CASE("A different seed changes the drift, not the world", "[sim][simulation]") {
  const RunRecord a = run(7, 20.0);
  const RunRecord b = run(8, 20.0);
  REQUIRE(a.explorable_volume_m3 == b.explorable_volume_m3);
  // The estimator's random walk is seeded: the estimated tracks must part somewhere.
  bool differs = false;
  const std::size_t n = std::min(a.trajectory_est.size(), b.trajectory_est.size());
  for (std::size_t k = 0; k < n && !differs; ++k) {
    differs = (a.trajectory_est[k].p_W - b.trajectory_est[k].p_W).norm() > 1e-9;
  }
  REQUIRE(differs);
}

TEST_CASE("The run's metrics agree with its own records and nothing collides", "[sim][simulation]") {
  const RunRecord r = run(1);
  INFO("outcome " << toString(r.outcome) << ", coverage " << r.coverage);
  REQUIRE(r.collisions == 0);
  REQUIRE(r.outcome != RunRecord::Outcome::Collision);
  REQUIRE(r.sim_time_s > 0.0);
  // The exploration made progress: the maze's first corridor is seen in 40 s.
  REQUIRE(r.coverage > 0.2);
  REQUIRE(r.coverage == r.timeline.back().coverage);
  REQUIRE(r.explored_volume_m3 == Approx(r.coverage * r.explorable_volume_m3).epsilon(1e-9));

  // Mean speed is the path length over the simulated time, and the path is at least as long
  // as the polyline through the recorded true positions (a chord never exceeds its arc).
  REQUIRE(r.mean_speed_mps == Approx(r.path_length_m / r.sim_time_s));
  double chords = 0.0;
  for (std::size_t k = 1; k < r.trajectory_gt.size(); ++k) {
    chords += (r.trajectory_gt[k].p_W - r.trajectory_gt[k - 1].p_W).norm();
  }
  REQUIRE(r.path_length_m >= chords - 1e-9);
  REQUIRE(r.mean_speed_mps <= 1.5 * 1.1);  // the Explorer's speed bound (tests/explorer)

  // The pose RMSE is the root mean square of the recorded estimate errors.
  double sq = 0.0;
  for (std::size_t k = 0; k < r.trajectory_gt.size(); ++k) {
    sq += (r.trajectory_est[k].p_W - r.trajectory_gt[k].p_W).squaredNorm();
  }
  REQUIRE(r.pose_rmse_m.has_value());
  REQUIRE(*r.pose_rmse_m == Approx(std::sqrt(sq / static_cast<double>(r.trajectory_gt.size()))).epsilon(1e-9));

  // Coverage times are the first timeline samples at or above each level.
  const auto firstAt = [&](double level) -> std::optional<double> {
    for (const TimelineSample& s : r.timeline) {
      if (s.coverage >= level) return s.t;
    }
    return std::nullopt;
  };
  REQUIRE(r.t90_s == firstAt(0.90));
  REQUIRE(r.t95_s == firstAt(0.95));
  // A voxel labelled right is labelled: the known fraction is never below the coverage, and
  // the run knows some of the world by its end.
  for (const TimelineSample& s : r.timeline) CHECK(s.known >= s.coverage);
  CHECK(r.timeline.back().known > 0.0);
  // The end map's error classes are those of the last sample and account for every voxel
  // (GroundTruth's own test counts them voxel by voxel).
  CHECK(r.known_fraction == r.timeline.back().known);
  CHECK(r.coverage + (1.0 - r.known_fraction) + r.free_as_occupied + r.occupied_as_free == Approx(1.0).epsilon(1e-12));
  CHECK(r.free_as_occupied >= 0.0);
  CHECK(r.occupied_as_free >= 0.0);

  // Every planning call was timed, local or global.
  REQUIRE(!r.local_planning_ms.empty());
  std::size_t loops = 0;
  for (const RunEvent& e : r.events) loops += e.kind == "loop_closure" ? 1u : 0u;
  REQUIRE(static_cast<std::size_t>(r.loop_closures) == loops);

  // One global plan per global_path event of a global flight; no more arrivals than flights.
  int global_paths = 0;
  for (const RunEvent& e : r.events) global_paths += e.kind == "global_path" && e.detail == "global" ? 1 : 0;
  CHECK(r.global_plans == global_paths);
  CHECK(r.global_arrivals <= r.global_plans);
  // The motion, measured without the drift's step noise, keeps the Explorer's bounds: its
  // speed bound (1.02 v_max, tests/explorer; 1.1 leaves room) and the scenario's yaw rate
  // (the yaw of every trajectory is rate-limited; 1e-9: rounding of the differences).
  CHECK(r.max_speed_ratio > 0.0);
  CHECK(r.max_speed_ratio <= 1.1);
  CHECK(r.max_yaw_rate <= smallMaze().scenario.yaw_rate_max * (1 + 1e-9));
  CHECK(r.rest_time_s > 0.0);  // the start-up turn in place
  CHECK(r.rest_time_s < r.sim_time_s);
  CHECK(r.turn_in_place_rad > 0.0);
}

TEST_CASE("A bad task is refused with a message naming it", "[sim][simulation]") {
  const BuiltinWorld& maze = smallMaze();
  const real::ExplorerOptions options = explorerOptions(maze.scenario);
  const auto agent = makeExplorerAgent(options);
  const SimulationOptions sim = plannerSimulationOptions(options);

  SimulationTask outside = taskFor(maze);
  outside.start_W = Vec3(-5.0, 1.0, 1.0);
  REQUIRE_THROWS_WITH(simulate(outside, *agent, sim), Catch::Contains("outside the bounds"));

  SimulationTask in_wall = taskFor(maze);
  in_wall.start_W = Vec3(0.1, 2.0, 1.0);  // inside the outer wall at x = 0 (0.4 m thick), within V
  REQUIRE_THROWS_WITH(simulate(in_wall, *agent, sim), Catch::Contains("inside an obstacle"));

  SimulationTask no_world = taskFor(maze);
  no_world.world = nullptr;
  REQUIRE_THROWS_WITH(simulate(no_world, *agent, sim), Catch::Contains("SimulationTask.world"));

  SimulationOptions bad = sim;
  bad.max_time = 0.0;
  REQUIRE_THROWS_WITH(simulate(taskFor(maze), *agent, bad), Catch::Contains("SimulationOptions.max_time"));
}

TEST_CASE("REAL under ChargeCompute joins each new trajectory without a jump", "[sim][simulation]") {
  const BuiltinWorld& maze = smallMaze();
  real::ExplorerOptions options = explorerOptions(maze.scenario);
  // Leaving at once makes the run meet a plan, mid-flight, from which nothing was clear (a
  // wall mapped within the check's margin), which once handed out a hover at the plan-time
  // position: the vehicle jumped back 6 cm (docs/architecture.md, `unchecked_stops`).
  options.flight.turn_before_departure = GENERATE(true, false);
  INFO("turn_before_departure " << options.flight.turn_before_departure);
  const auto agent = makeExplorerAgent(options);
  SimulationOptions sim = plannerSimulationOptions(options);
  sim.max_time = 40.0;
  sim.time_mode = TimeMode::ChargeCompute;
  sim.compute_time = [](const AgentStep&, double) { return 0.05; };  // reproducible latency
  sim.sensor_rate = 50.0;                                            // a true pose every step
  sim.estimator.perfect_odometry = true;  // no estimator noise in the true track
  const RunRecord r = simulate(taskFor(maze), *agent, sim);
  INFO("outcome " << toString(r.outcome) << ", coverage " << r.coverage);
  REQUIRE(r.collisions == 0);
  REQUIRE(r.coverage > 0.2);
  for (double ms : r.local_planning_ms) REQUIRE(ms == Approx(50.0));
  // The vehicle flies the old trajectory for 0.05 s after every plan, then the new one, which
  // started from the state at plan time: the switch is within O(c^4) of the old path, so no
  // step of the true track is longer than v_max per step (10 % margin for the planner's own
  // speed bound, tests/explorer). A new trajectory that did not start from the plan-time state
  // would jump by ~v c = 7.5 cm, over twice a step's 3 cm.
  double longest = 0.0;
  for (std::size_t k = 1; k < r.trajectory_gt.size(); ++k) {
    const double dt = r.trajectory_gt[k].t - r.trajectory_gt[k - 1].t;
    longest = std::max(longest, (r.trajectory_gt[k].p_W - r.trajectory_gt[k - 1].p_W).norm() / dt);
  }
  CHECK(longest <= 1.5 * 1.1);
}

TEST_CASE("The planner's diagnostic lines reach SimulationOptions::log with the simulated time, and change nothing",
          "[sim][simulation][log]") {
  const BuiltinWorld& maze = smallMaze();
  const real::ExplorerOptions options = explorerOptions(maze.scenario);
  const auto agent = makeExplorerAgent(options);
  SimulationOptions sim = plannerSimulationOptions(options);
  sim.max_time = 20.0;
  std::vector<std::string> lines;
  sim.log = [&lines](const std::string& line) { lines.push_back(line); };
  const RunRecord logged = simulate(taskFor(maze), *agent, sim);
  REQUIRE(!lines.empty());
  CHECK(lines.front().rfind("t 0.00 [explorer] start-up", 0) == 0);  // the first plan is at t = 0
  double last = -1.0;
  for (const std::string& line : lines) {
    INFO(line);
    REQUIRE(line.rfind("t ", 0) == 0);
    const double t = std::stod(line.substr(2));
    CHECK(t >= last);  // in simulated order
    CHECK(t <= sim.max_time);
    last = t;
    CHECK(line.find("[explorer] ") != std::string::npos);
  }
  // Logging observes: the same run without it is bit for bit the same.
  const RunRecord quiet = run(1, 20.0);
  REQUIRE(quiet.trajectory_gt.size() == logged.trajectory_gt.size());
  for (std::size_t k = 0; k < quiet.trajectory_gt.size(); ++k) {
    REQUIRE(bits(quiet.trajectory_gt[k].p_W.x()) == bits(logged.trajectory_gt[k].p_W.x()));
  }
}
