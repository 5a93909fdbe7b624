#include <catch2/catch.hpp>

#include <algorithm>
#include <cstring>
#include <memory>

#include "real/explorer/explorer_options.hpp"
#include "real/planning/trajectory_check.hpp"
#include "real/sim/agent.hpp"
#include "real/baselines/agents.hpp"
#include "real/sim/builtin_worlds.hpp"
#include "real/sim/simulation.hpp"

using real::Vec3;
using namespace real::sim;

namespace {

/// Forwards to an agent and checks the safety rule at every plan: the part of the trajectory
/// still to fly keeps the vehicle radius from occupied and unknown space in the agent's map
/// as it is at that moment (isTrajectoryClear, the rule REAL's trajectories obey).
class CheckedAgent final : public Agent {
 public:
  CheckedAgent(std::unique_ptr<Agent> agent, double radius) : agent_(std::move(agent)), radius_(radius) {}
  std::string name() const override { return agent_->name(); }
  void integrate(const real::DepthImage& image, const Eigen::Isometry3d& T_WC, double time) override {
    agent_->integrate(image, T_WC, time);
  }
  AgentStep plan(const real::FlatState& state) override {
    // How long the trajectory handed out at the last plan was flown, moving, before this plan:
    // the part flown between two plans is never checked against the frames seen meanwhile.
    if (plans > 0 && movesBetween(last_, last_time_, state.time)) {
      max_unchecked_flight = std::max(max_unchecked_flight, state.time - last_time_);
    }
    AgentStep step = agent_->plan(state);
    ++plans;
    last_ = agent_->trajectory();
    last_time_ = state.time;
    const real::Trajectory& t = agent_->trajectory();
    if (state.time < t.endTime() - 1e-9) {
      // 2 cm samples: the baselines' spacing (any spacing gives a rigorous check).
      if (!real::isTrajectoryClear(agent_->map(), t.from(state.time), radius_, 0.02)) ++unsafe;
    } else if (!agent_->map().isSphereFree(t.sample(state.time).p_W, radius_)) {
      ++unsafe;
    }
    return step;
  }
  const real::Trajectory& trajectory() const override { return agent_->trajectory(); }
  void correctPoses(const real::sim::PoseUpdate& update) override { agent_->correctPoses(update); }
  const real::MapView& map() const override { return agent_->map(); }
  void saveMap(const std::string& path) const override { agent_->saveMap(path); }

  int plans = 0;
  int unsafe = 0;
  double max_unchecked_flight = 0.0;  ///< [s] longest time between plans while moving

 private:
  /// Does `t` leave its position at `from` by more than 1 mm before `to` (sampled every 20 ms,
  /// the simulator's step)?
  static bool movesBetween(const real::Trajectory& t, double from, double to) {
    if (t.empty()) return false;
    const Vec3 p0 = t.sample(from).p_W;
    for (double u = from; u <= to; u += 0.02) {
      if ((t.sample(u).p_W - p0).norm() > 1e-3) return true;
    }
    return false;
  }

  std::unique_ptr<Agent> agent_;
  double radius_;
  real::Trajectory last_;
  double last_time_ = 0.0;
};

struct SmallRun {
  RunRecord record;
  int plans = 0;
  int unsafe = 0;
  double max_unchecked_flight = 0.0;  ///< [s]
  double check_period = 0.0;          ///< [s] the re-check period the baselines promise
};

/// A 3 x 3-cell maze (12 x 12 x 3 m), the scenario's options as the tool sets them
/// (scenarioExplorerOptions), 1.5 m/s, perfect odometry (a drift collision would be the
/// estimator's doing, not the planner's).
SmallRun runSmallMaze(const std::string& planner, std::uint64_t seed, double max_time, bool drift = false) {
  MazeOptions mo;
  mo.cells_x = 3;
  mo.cells_y = 3;
  const BuiltinWorld maze = builtinMaze(5, mo);
  real::ExplorerOptions o = scenarioExplorerOptions(maze.scenario);
  o.v_max = 1.5;
  CheckedAgent agent(makeAgent(planner, o, seed), o.vehicle_radius);

  SimulationOptions so = plannerSimulationOptions(o);
  so.max_time = max_time;
  so.stuck_time = 60.0;
  so.seed = seed;
  so.estimator.perfect_odometry = !drift;
  // The former always-detect rule: these runs are about how a planner takes a loop
  // correction, so every revisit of the sweeps must bring one.
  so.estimator.place_recognition.rule = PlaceRecognitionRule::Always;
  const SimulationTask task = scenarioTask(maze.scenario, maze.world, o.v_max);
  SmallRun run;
  run.record = simulate(task, agent, so);
  run.plans = agent.plans;
  run.unsafe = agent.unsafe;
  run.max_unchecked_flight = agent.max_unchecked_flight;
  run.check_period = o.global_check_period;
  return run;
}

}  // namespace

TEST_CASE("Each baseline explores a small maze to 90 percent without collision", "[sim][baselines]") {
  for (const std::string planner : {"nearest-frontier", "nbvp"}) {
    const SmallRun run = runSmallMaze(planner, 1, 600.0);
    INFO(planner << ": coverage " << run.record.coverage << ", outcome "
                 << toString(run.record.outcome) << ", t " << run.record.sim_time_s << " s");
    CHECK(run.record.planner == planner);
    CHECK(run.record.collisions == 0);
    CHECK(run.record.outcome != RunRecord::Outcome::Collision);
    CHECK(run.unsafe == 0);
    // A flight is re-checked at least every check_period (docs/baselines.md, safety rule): the
    // plan calls fall on the simulator's 20 ms steps, hence the one step of slack. (NBVP used
    // to fly each whole edge, 3-7 s, without looking at the frames seen on the way.)
    CHECK(run.max_unchecked_flight <= run.check_period + 0.02 + 1e-9);
    CHECK(run.plans > 10);
    CHECK(run.record.coverage >= 0.9);
  }
}

TEST_CASE("A loop correction during the nearest-frontier sweep lets the sweep finish", "[sim][baselines]") {
  // With drift the sweeps on arrival close loops (they turn at places passed before), and the
  // planner frame moves under the turning vehicle. The sweep must go on: the first decision
  // after such a correction is the sweep's own end, not a new flight.
  const SmallRun run = runSmallMaze("nearest-frontier", 1, 300.0, true);
  const std::vector<RunEvent>& ev = run.record.events;
  // The mode the vehicle was in when a correction came: the last mode event before it (the
  // plan that answers the correction logs its own mode change at the same time, first).
  const auto modeBefore = [&ev](std::size_t i) {
    std::string mode;
    for (std::size_t j = 0; j < i; ++j) {
      if (ev[j].kind == "mode" && ev[j].t < ev[i].t) mode = ev[j].detail;
    }
    return mode;
  };
  int in_sweep = 0;
  for (std::size_t i = 0; i < ev.size(); ++i) {
    if (!(ev[i].kind == "trigger" && ev[i].detail == "pose-correction" && modeBefore(i) == "sweep")) continue;
    ++in_sweep;
    std::string next = "(run ended)";
    for (std::size_t j = i + 1; j < ev.size(); ++j) {
      if (ev[j].kind == "trigger" && ev[j].detail != "pose-correction") {
        next = ev[j].detail;
        break;
      }
    }
    INFO("correction at t = " << ev[i].t << " s during a sweep");
    CHECK((next == "sweep-done" || next == "(run ended)"));
  }
  INFO("loop closures " << run.record.loop_closures);
  REQUIRE(in_sweep > 0);  // the case this test is about happened
  // (No safety count here: with drift a corrected position can lie where the map, built in
  // the old frame, holds occupied or unknown voxels, and a turn in place there fails the
  // clearance rule without moving the vehicle. The perfect-odometry test above counts it.)
}

TEST_CASE("A baseline run is the same for the same seed", "[sim][baselines]") {
  // 40 simulated seconds: start-up turn and several NBVP trees.
  const SmallRun a = runSmallMaze("nbvp", 3, 40.0), b = runSmallMaze("nbvp", 3, 40.0);
  const SmallRun c = runSmallMaze("nbvp", 4, 40.0);
  REQUIRE(a.record.trajectory_gt.size() == b.record.trajectory_gt.size());
  bool same = true;
  for (std::size_t k = 0; k < a.record.trajectory_gt.size(); ++k) {
    same = same && a.record.trajectory_gt[k].p_W == b.record.trajectory_gt[k].p_W;
  }
  CHECK(same);
  CHECK(a.record.path_length_m == b.record.path_length_m);
  CHECK(a.record.path_length_m != c.record.path_length_m);  // the sampler follows the seed
  const SmallRun f = runSmallMaze("nearest-frontier", 3, 40.0), g = runSmallMaze("nearest-frontier", 3, 40.0);
  REQUIRE(f.record.trajectory_gt.size() == g.record.trajectory_gt.size());
  bool same_nf = true;
  for (std::size_t k = 0; k < f.record.trajectory_gt.size(); ++k) {
    same_nf = same_nf && f.record.trajectory_gt[k].p_W == g.record.trajectory_gt[k].p_W;
  }
  CHECK(same_nf);
  CHECK(f.record.path_length_m == g.record.path_length_m);
}

TEST_CASE("makeAgent names every planner and rejects others", "[sim][baselines]") {
  real::ExplorerOptions o;
  o.bounds = real::Aabb{Vec3(0, 0, 0), Vec3(10, 10, 3)};
  for (const std::string& name : agentNames()) CHECK(makeAgent(name, o, 1)->name() == name);
  REQUIRE_THROWS_WITH(makeAgent("astar", o, 1),
                      "planner 'astar' is unknown; the planners are real, real-nolc, nearest-frontier, nbvp");
  o.flight.leg_acceleration_max = 3.0;
  const real::BaselineVehicle v = baselineVehicleFrom(o);
  CHECK(v.v_max == o.v_max);
  CHECK(v.leg_acceleration_max == 3.0);  // the same straight legs as REAL's stop-and-go
  CHECK(v.vehicle_radius == o.vehicle_radius);
  CHECK(v.camera.fx == o.camera.fx);
  real::NbvpOptions bad;
  bad.vehicle = v;
  bad.lambda = -0.5;
  REQUIRE_THROWS_WITH(makeNbvpAgent(bad), "NbvpOptions.lambda must be >= 0, got -0.5");
  real::NearestFrontierOptions nf;
  nf.vehicle = v;
  nf.vehicle.vehicle_radius = 0.0;
  REQUIRE_THROWS_WITH(makeNearestFrontierAgent(nf), "NearestFrontierOptions.vehicle.vehicle_radius must be > 0, got 0");
}

TEST_CASE("A baseline put next to a wall by a loop correction escapes instead of turning there", "[sim][baselines]") {
  // The agent sees a wall 1.1 m ahead (beyond the take-off ball of 0.8 m, which is declared
  // free), then a correction moves its position 0.75 m towards it: the wall's voxels (x in
  // [6.0, 6.3)) are within the vehicle radius (0.4 m) of x = 5.75, so no tree edge or frontier
  // path can start there. The only way on is the escape move.
  for (const std::string planner : {"nbvp", "nearest-frontier"}) {
    real::ExplorerOptions o;
    o.bounds = real::Aabb{Vec3(0, 0, 0), Vec3(10, 10, 3)};
    const std::unique_ptr<Agent> agent = makeAgent(planner, o, 1);
    real::FlatState s0;
    s0.p_W = Vec3(5.0, 5.0, 1.5);
    agent->plan(s0);  // the start-up turn
    real::DepthImage wall(o.camera.width, o.camera.height);
    for (float& d : wall.depth) d = 1.1f;  // a plane 1.1 m ahead along the optical axis
    agent->integrate(wall, real::cameraPoseFromBody(s0.p_W, s0.yaw), 0.0);

    real::FlatState s1 = agent->trajectory().sample(1.0);  // mid-turn, at rest
    s1.p_W.x() += 0.75;
    REQUIRE_FALSE(agent->map().isSphereFree(s1.p_W, o.vehicle_radius));
    agent->correctPoses(PoseUpdate{});
    agent->plan(s1);  // the turn goes on from the corrected pose
    const double t_end = agent->trajectory().endTime();
    real::FlatState s2 = agent->trajectory().sample(t_end);
    s2.time = t_end;
    const AgentStep step = agent->plan(s2);
    const real::Trajectory& t = agent->trajectory();
    const Vec3 end = t.sample(t.endTime()).p_W;
    INFO(planner << ": trigger " << step.trigger << ", end " << end.transpose());
    CHECK(step.trigger == "escape");
    CHECK((end - s2.p_W).norm() > 0.1);                           // it moves (a turn would not)
    CHECK(agent->map().isSphereFree(end, o.vehicle_radius));      // to where the radius is free
    CHECK(end.x() < s2.p_W.x());                                   // away from the wall
  }
}
