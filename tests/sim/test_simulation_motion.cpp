// The motion metrics of whole simulate() runs with scripted agents: rest, stops, turning in
// place and the maxima from the flown motion, with and without drift, and global flights
// counted by what the agent reports rather than by its triggers (docs/simulation.md, Metrics).
#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "real/sim/metrics.hpp"
#include "scripted_agent.hpp"

using real::FlatState;
using real::Trajectory;
using real::Vec3;
using namespace real::sim;
using namespace real::sim::test;

namespace {

constexpr double kPi = 3.14159265358979323846;

/// Hover 1 s, fly 2 m at 1 m/s along +x, stop 2 s turning pi/2 in place, fly on at 1 m/s
/// along +y until the run ends at 6 s. Each piece is handed out at the plan call that starts
/// it, so speed changes fall on simulation steps.
ScriptedAgent::Script moveStopTurnMove() {
  return [](const FlatState& s, Trajectory& t) {
    if (s.time < 0.5) {
      t = polynomialFlight(s.time, 1.0, s.p_W, Vec3::Zero(), Vec3::Zero(), s.yaw);
      return flyOn(1.0);
    }
    if (s.time < 2.0) {
      t = polynomialFlight(s.time, 2.0, s.p_W, Vec3(1, 0, 0), Vec3::Zero(), s.yaw);
      return flyOn(3.0);
    }
    if (s.time < 4.0) {
      t = polynomialFlight(s.time, 2.0, s.p_W, Vec3::Zero(), Vec3::Zero(), s.yaw, kPi / 4);
      return flyOn(5.0);
    }
    t = polynomialFlight(s.time, 10.0, s.p_W, Vec3(0, 1, 0), Vec3::Zero(), s.yaw);
    return flyOn();
  };
}

RunRecord runMoveStopTurnMove(bool perfect_odometry) {
  const real::Aabb interior{Vec3(0, 0, 0), Vec3(8, 8, 3)};
  const World world = room(interior);
  ScriptedAgent agent(interior, 0.3, moveStopTurnMove());
  SimulationOptions options = scriptedOptions(6.0);
  options.estimator.perfect_odometry = perfect_odometry;
  return simulate(roomTask(world, interior, Vec3(2, 2, 1.5)), agent, options);
}

/// One plan call of a scripted flight: what the agent reports and flies from then on.
struct Call {
  std::string mode;
  std::string trigger;
  bool graph_path = false;    ///< a graph path starts being flown now
  bool goal_reached = false;  ///< the flight of the previous call's mode arrived now
  Vec3 v_W = Vec3::Zero();    ///< [m/s] flown until the next call, 0.5 s later
};

}  // namespace

TEST_CASE("simulate() measures rest, stops and turning in place from the flown motion", "[sim][simulation][motion]") {
  const RunRecord r = runMoveStopTurnMove(true);
  REQUIRE(r.outcome == RunRecord::Outcome::Timeout);
  // The run ends on the first step at or after 6 s (t is a sum of 0.02 s steps).
  REQUIRE(r.sim_time_s == Approx(6.0).margin(0.02 + 1e-9));
  // Rest: the first second and the 2 s turn. The plans fall on steps, so every 0.02 s interval
  // is wholly rest or wholly flight; 1e-9 covers the rounding of t over 300 steps.
  CHECK(r.rest_time_s == Approx(3.0).margin(1e-9));
  CHECK(r.stops == 1);  // the start at rest is not a stop
  CHECK(r.turn_in_place_rad == Approx(kPi / 2).margin(1e-9));
  CHECK(r.max_speed_ratio == Approx(1.0 / 2.0).margin(1e-9));  // 1 m/s, roomTask's v_max 2 m/s
  CHECK(r.max_yaw_rate == Approx(kPi / 4).margin(1e-9));
  // The setpoint's speed jumps by 1 m/s between two steps: 1 m/s over the 0.02 s between the
  // midpoints of the two intervals, the largest acceleration a step can show.
  CHECK(r.max_accel == Approx(1.0 / 0.02).epsilon(1e-6));
  CHECK(r.global_plans == 0);
  CHECK(r.global_arrivals == 0);
}

TEST_CASE("The estimator's step noise is not motion: drift leaves the motion metrics as they are", "[sim][simulation][motion]") {
  const RunRecord exact = runMoveStopTurnMove(true);
  const RunRecord drift = runMoveStopTurnMove(false);
  // The true body absorbs each step's odometry noise (docs/simulation.md, Planner frame), so
  // with drift its speed between frames is well above rest while it only turns in place
  // (sigma = 0.04 m/sqrt(rad) x sqrt(pi/4 rad/s x 0.1 s) = 11 mm per axis per frame, seeded):
  double turning_speed = 0.0;
  for (std::size_t k = 1; k < drift.trajectory_gt.size(); ++k) {
    const TimedPose& a = drift.trajectory_gt[k - 1];
    const TimedPose& b = drift.trajectory_gt[k];
    if (a.t > 3.05 && b.t < 4.95) turning_speed = std::max(turning_speed, (b.p_W - a.p_W).norm() / (b.t - a.t));
  }
  CHECK(turning_speed > MetricsOptions{}.rest_speed);
  // but the motion flown in each step is the same as without drift: the turn is still rest.
  // No loop closes in 4 m of flight, so the setpoints are those of the run without drift;
  // only the rounding of the frame changes between the runs.
  CHECK(drift.rest_time_s == Approx(exact.rest_time_s).margin(1e-9));
  CHECK(drift.stops == exact.stops);
  CHECK(drift.turn_in_place_rad == Approx(exact.turn_in_place_rad).margin(1e-9));
  CHECK(drift.max_speed_ratio == Approx(exact.max_speed_ratio).margin(1e-9));
  CHECK(drift.max_yaw_rate == Approx(exact.max_yaw_rate).margin(1e-9));
  CHECK(drift.max_accel == Approx(exact.max_accel).epsilon(1e-6));
}

TEST_CASE("Global flights are counted as handed out and as arrived, whatever the trigger says", "[sim][simulation][motion]") {
  // A plan call every 0.5 s; what each reports, and what the metrics must make of it.
  const std::vector<Call> calls{
      {"global", "dead-end", true, false, Vec3(1, 0, 0)},      // plan 1
      {"local", "goal-reached", false, true},                  // it arrived: arrival 1
      {"global", "blocked", true, false, Vec3(0, 1, 0)},       // plan 2
      {"local", "new-frontier", false, false},                 // aborted: no arrival
      {"global", "dead-end", true, false, Vec3(-1, 0, 0)},     // plan 3
      {"global", "dead-end", true, true, Vec3(0, -1, 0)},      // arrived, local plan failed at
                                                               // once, plan 4: arrival 2
      {"local", "new-frontier", false, false},                 // plan 4 aborted
      {"loop-closing", "loop-candidate", true, false, Vec3(1, 0, 0)},  // not a global flight
      {"local", "goal-reached", false, true},                  // not a global arrival
      {"local", "", false, true},                              // no flight was being flown
  };
  const real::Aabb interior{Vec3(0, 0, 0), Vec3(8, 8, 3)};
  const World world = room(interior);
  std::size_t next = 0;
  ScriptedAgent agent(interior, 0.3, [&](const FlatState& s, Trajectory& t) {
    if (next >= calls.size()) return flyOn();
    const Call& c = calls[next++];
    t = polynomialFlight(s.time, 0.5, s.p_W, c.v_W, Vec3::Zero(), s.yaw);
    AgentStep step = flyOn(s.time + 0.5);
    step.mode = c.mode;
    step.trigger = c.trigger;
    step.goal_reached = c.goal_reached;
    if (c.graph_path) step.graph_path_W = {s.p_W, s.p_W + 0.5 * c.v_W};
    return step;
  });
  const RunRecord r = simulate(roomTask(world, interior, Vec3(4, 4, 1.5)), agent, scriptedOptions(6.0));
  REQUIRE(next == calls.size());
  CHECK(r.global_plans == 4);
  CHECK(r.global_arrivals == 2);
  // The events are as before: a global_path per graph path, its mode as the detail.
  int global_paths = 0;
  for (const RunEvent& e : r.events) global_paths += e.kind == "global_path" && e.detail == "global" ? 1 : 0;
  CHECK(global_paths == r.global_plans);
}
