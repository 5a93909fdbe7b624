#pragma once
// Test helper: an Agent whose plans are a script, for whole-loop simulate() tests whose
// expected outcome can be worked out by hand (where the vehicle is, when it crashes, when it
// is stuck), and the simple worlds and trajectories they fly.

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "real/map/grid_map.hpp"
#include "real/sim/agent.hpp"
#include "real/sim/simulation.hpp"
#include "real/sim/world_builder.hpp"
#include "real/trajectory/trajectory.hpp"

namespace real::sim::test {

/// One polynomial piece from absolute time t0 for `duration` s: p(t) = p0 + v s + a s^2 / 2 and
/// yaw(t) = yaw0 + yaw_rate s, with s = t - t0.
inline Trajectory polynomialFlight(double t0, double duration, const Vec3& p0, const Vec3& v,
                                   const Vec3& a = Vec3::Zero(), double yaw0 = 0.0, double yaw_rate = 0.0) {
  PolynomialSegment<3>::Coefficients c = PolynomialSegment<3>::Coefficients::Zero();
  c.row(0) = p0.transpose();
  c.row(1) = v.transpose();
  c.row(2) = 0.5 * a.transpose();
  PolynomialSegment<1>::Coefficients y = PolynomialSegment<1>::Coefficients::Zero();
  y(0, 0) = yaw0;
  y(1, 0) = yaw_rate;
  return Trajectory(PolynomialSegment<3>(c, duration), YawPlan::fromProfile(PolynomialSegment<1>(y, duration)), t0);
}

/// An agent that plans by calling `script` with the state simulate() hands it; its map is a
/// GridMap over V that only `on_frame` writes. It records every plan state and frame time.
class ScriptedAgent final : public Agent {
 public:
  /// Sets `trajectory` (the agent's current one, to replace or keep) and says what was decided.
  using Script = std::function<AgentStep(const FlatState& state, Trajectory& trajectory)>;

  ScriptedAgent(const Aabb& bounds, double resolution, Script script) : map_(bounds, resolution), script_(std::move(script)) {}

  std::string name() const override { return "scripted"; }
  void integrate(const DepthImage&, const Eigen::Isometry3d&, double time) override {
    frame_times.push_back(time);
    if (on_frame) on_frame(map_, time);
  }
  AgentStep plan(const FlatState& state) override {
    plan_states.push_back(state);
    return script_(state, trajectory_);
  }
  const Trajectory& trajectory() const override { return trajectory_; }
  void correctPoses(const PoseUpdate&) override { ++corrections; }
  const MapView& map() const override { return map_; }
  void saveMap(const std::string&) const override {}

  std::function<void(GridMap& map, double time)> on_frame;  ///< called for every frame
  std::vector<FlatState> plan_states;                       ///< every plan() call's state
  std::vector<double> frame_times;                          ///< every integrate() call's time
  int corrections = 0;

 private:
  GridMap map_;
  Script script_;
  Trajectory trajectory_;
};

/// What an agent that plans once and then only flies returns.
inline AgentStep flyOn(double next_plan_time = 1e9) {
  AgentStep step;
  step.mode = "scripted";
  step.next_plan_time = next_plan_time;
  return step;
}

/// A closed room whose inner faces are `interior` (walls 0.3 m thick), no floor clutter.
inline World room(const Aabb& interior) {
  World world;
  addClosedRoom(world, interior, 0.3);
  return world;
}

/// The task of flying `world` inside `interior` from `start_W`, facing +x, at 0.3 m voxels.
inline SimulationTask roomTask(const World& world, const Aabb& interior, const Vec3& start_W) {
  SimulationTask task;
  task.world_name = "room";
  task.world = &world;
  task.bounds = interior;
  task.start_W = start_W;
  task.v_max = 2.0;
  return task;
}

/// Simulation options for scripted flights: perfect odometry (the planner frame is the world
/// frame, so planned and flown paths compare directly), everything else the defaults.
inline SimulationOptions scriptedOptions(double max_time) {
  SimulationOptions options;
  options.max_time = max_time;
  options.estimator.perfect_odometry = true;
  return options;
}

}  // namespace real::sim::test
