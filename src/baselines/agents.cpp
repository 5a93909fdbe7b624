// The planner names the simulator knows, and the vehicle a baseline shares with REAL.
#include "real/baselines/agents.hpp"

#include <algorithm>

#include "real/explorer/explorer_options.hpp"

namespace real::sim {

BaselineVehicle baselineVehicleFrom(const ExplorerOptions& explorer) {
  const ExplorerOptions o = explorer.resolved();
  BaselineVehicle v;
  v.bounds = o.bounds;
  v.v_max = o.v_max;
  v.yaw_rate_max = o.yaw_rate_max;
  v.vehicle_radius = o.vehicle_radius;
  v.max_range = o.max_range;
  v.trajectory_length = o.trajectory_length;
  v.resolution = o.resolution;
  v.camera = o.camera;
  v.map = o.map;
  v.startup_free_radius = o.startup.free_radius;
  v.spin_angle = o.startup.spin_angle;
  v.check_period = o.global_check_period;
  v.leg_acceleration_max = o.flight.leg_acceleration_max;
  return v;
}

const std::vector<std::string>& agentNames() {
  static const std::vector<std::string> names{"real", "real-nolc", "nearest-frontier", "nbvp"};
  return names;
}

NbvpOptions nbvpOptionsFrom(const ExplorerOptions& options, std::uint64_t seed) {
  NbvpOptions o;
  o.vehicle = baselineVehicleFrom(options);
  o.seed = seed;
  return o;
}

NearestFrontierOptions nearestFrontierOptionsFrom(const ExplorerOptions& options) {
  NearestFrontierOptions o;
  o.vehicle = baselineVehicleFrom(options);
  return o;
}

std::unique_ptr<Agent> makeAgent(const std::string& name, const ExplorerOptions& options, std::uint64_t seed,
                                 const BaselineOptions& baselines) {
  if (name == "real" || name == "real-nolc") {
    ExplorerOptions o = options;
    if (name == "real-nolc") o.loop_closing = false;
    return makeExplorerAgent(o);
  }
  if (name == "nearest-frontier") {
    return makeNearestFrontierAgent(baselines.nearest_frontier.value_or(nearestFrontierOptionsFrom(options)));
  }
  if (name == "nbvp") return makeNbvpAgent(baselines.nbvp.value_or(nbvpOptionsFrom(options, seed)));
  std::string list;
  for (const std::string& n : agentNames()) list += (list.empty() ? "" : ", ") + n;
  throw Error("planner '" + name + "' is unknown; the planners are " + list);
}

}  // namespace real::sim
