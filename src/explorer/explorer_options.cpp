#include "real/explorer/explorer_options.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "real/planning/trajectory_check.hpp"

namespace real {

void StartupOptions::validate() const {
  if (free_radius) {
    detail::requireNonNegative(*free_radius, "ExplorerOptions.startup.free_radius");
    detail::requireInRange(*free_radius, 0.0, 10.0, "ExplorerOptions.startup.free_radius", "m", true);
  }
  detail::requireNonNegative(spin_angle, "ExplorerOptions.startup.spin_angle");
  detail::require(spin_angle <= 4.0 * 3.14159265358979323846,
                  "ExplorerOptions.startup.spin_angle must be <= 4 pi, got " + detail::toString(spin_angle));
}

void RecoveryOptions::validate() const {
  detail::require(turns_before_global >= 0, "ExplorerOptions.recovery.turns_before_global must be >= 0, got " +
                                                std::to_string(turns_before_global));
  detail::require(turn_min_frontier >= 0, "ExplorerOptions.recovery.turn_min_frontier must be >= 0, got " +
                                              std::to_string(turn_min_frontier));
  detail::require(turn_headings >= 2, "ExplorerOptions.recovery.turn_headings must be >= 2, got " +
                                          std::to_string(turn_headings));
  detail::require(approaches_before_turn >= 0, "ExplorerOptions.recovery.approaches_before_turn must be >= 0, got " +
                                                   std::to_string(approaches_before_turn));
  detail::requirePositive(approach_min_length, "ExplorerOptions.recovery.approach_min_length");
  detail::requireNonNegative(approach_standoff, "ExplorerOptions.recovery.approach_standoff");
  detail::require(std::isfinite(wait_turn) && std::abs(wait_turn) > 0.0 && std::abs(wait_turn) <= 3.14159265358979323846,
                  "ExplorerOptions.recovery.wait_turn must be non-zero and within [-pi, pi] rad, got " +
                      detail::toString(wait_turn));
  detail::require(max_hold_turn >= 0.0, "ExplorerOptions.recovery.max_hold_turn must be >= 0 rad, got " +
                                            detail::toString(max_hold_turn));
  detail::requireNonNegative(escape_margin, "ExplorerOptions.recovery.escape_margin");
  detail::require(escape_margin <= 1.0, "ExplorerOptions.recovery.escape_margin must be <= 1 m, got " +
                                            detail::toString(escape_margin));
  detail::require(graph_repairs >= 0, "ExplorerOptions.recovery.graph_repairs must be >= 0, got " +
                                          std::to_string(graph_repairs));
  detail::require(given_up_rounds >= 0, "ExplorerOptions.recovery.given_up_rounds must be >= 0, got " +
                                            std::to_string(given_up_rounds));
  detail::requirePositive(same_cluster_distance, "ExplorerOptions.recovery.same_cluster_distance");
  detail::requirePositive(bridge_join_distance, "ExplorerOptions.recovery.bridge_join_distance");
  detail::requirePositive(bridge_view_distance, "ExplorerOptions.recovery.bridge_view_distance");
}

void StateLimitOptions::validate() const {
  detail::requirePositive(speed_ratio, "ExplorerOptions.state_limits.speed_ratio");
  detail::requirePositive(yaw_rate_ratio, "ExplorerOptions.state_limits.yaw_rate_ratio");
  detail::requirePositive(max_acceleration, "ExplorerOptions.state_limits.max_acceleration");
  detail::requirePositive(max_jerk, "ExplorerOptions.state_limits.max_jerk");
}

namespace {

/// [m] The longest Peacock step whose fan, two steps of it, keeps the ball of vehicle_radius at
/// its far end within the camera's range, with one voxel for where a ray ends in it
/// (ExplorerOptions::trajectory_length).
double maxStepLength(double camera_range, double vehicle_radius, double resolution) {
  return 0.5 * (camera_range - vehicle_radius - resolution);
}

}  // namespace

ExplorerOptions ExplorerOptions::resolved() const {
  ExplorerOptions o = *this;
  o.map.bounds = bounds;
  o.map.resolution = resolution;
  o.map.max_range = max_range;
  o.camera.max_range = std::min(o.camera.max_range, max_range);
  o.peacock.v_max = v_max;
  o.peacock.trajectory_length = std::min(trajectory_length, maxStepLength(o.camera.max_range, vehicle_radius, resolution));
  o.peacock.yaw_rate_max = yaw_rate_max;
  o.peacock.yaw_acceleration_max = yaw_acceleration_max;
  o.peacock.heading = heading;
  o.peacock.fov_horizontal = camera.horizontalFov();
  o.peacock.fov_vertical = camera.verticalFov();
  if (peacock_yaw_spread) {
    o.peacock.yaw_spread = *peacock_yaw_spread;
  } else if (heading == HeadingMode::Lead) {
    o.peacock.yaw_spread = std::min(kLeadYawSpread, 0.5 * o.peacock.fov_horizontal);
  } else if (std::isfinite(o.peacock.pitch_spread) && std::isfinite(o.peacock.end_yaw_ratio)) {
    // The widest first-step fan (up to 0.6 rad, in 0.05 rad steps) within half the camera's
    // horizontal FoV whose outermost step keeps yaw_rate_max; the narrowest tried otherwise
    // (validate() then says why it fails). Without a finite pitch spread and end-yaw ratio
    // there is no outermost step to fly: validate() names the field instead.
    for (double spread = 0.6; spread > 0.04; spread -= 0.05) {
      o.peacock.yaw_spread = spread;
      if (spread <= 0.5 * o.peacock.fov_horizontal && o.peacock.outermostYawRate() <= o.peacock.yaw_rate_max) break;
    }
  }
  o.local.vehicle_radius = vehicle_radius;
  o.local.yaw_rate_max = yaw_rate_max;
  o.graph.r_max = max_range;
  if (pair_within_view && !o.global.sight_elevation_limit) {
    const Vec3 axis_B = T_BC.linear() * Vec3::UnitZ();  // the optical axis
    const double pitch = std::asin(std::clamp(axis_B.z(), -1.0, 1.0));
    const double limit = 0.5 * camera.verticalFov() - std::abs(pitch);
    if (limit > 0.0) o.global.sight_elevation_limit = limit;
  }
  // Graph edges keep the clearance a flown trajectory is checked with (isTrajectoryClear: balls
  // of clearanceRadius at samples <= 0.1 m apart), not the bare vehicle radius: a stop-and-go
  // flight along edges clear only by the radius failed that check (and the in-flight re-check)
  // next to walls, and the Explorer gave up reachable clusters one after another (small_maze
  // seed 4 ended "complete" with 24 % of the explorable free space unknown).
  o.graph.vehicle_radius = clearanceRadius(vehicle_radius, std::max(0.1, o.flight.refinement.sample_spacing));
  o.flight.vehicle_radius = vehicle_radius;
  o.flight.yaw_rate_max = yaw_rate_max;
  o.flight.refinement.v_max = v_max;
  o.flight.max_braking_distance = o.peacock.trajectory_length;
  o.loop.enabled = loop_closing;
  o.loop.r_max = max_range;
  o.loop.v_max = v_max;
  return o;
}

namespace {

/// A module field that resolved() writes from a vehicle-wide value must not hold a third value:
/// it would be silently replaced. Its default, or the vehicle-wide value itself, is fine.
void requireNotOverridden(double module_value, double module_default, double resolved_value, const char* field,
                          const char* from) {
  if (module_value == module_default || module_value == resolved_value) return;
  throw Error(std::string("ExplorerOptions.") + field + " is " + detail::toString(module_value) +
              ", but the Explorer sets it from ExplorerOptions." + from + " (" + detail::toString(resolved_value) +
              "): set " + from + " instead");
}

}  // namespace

void ExplorerOptions::validate() const {
  bounds.validate("ExplorerOptions.bounds");
  detail::requirePositive(v_max, "ExplorerOptions.v_max");
  detail::requirePositive(yaw_rate_max, "ExplorerOptions.yaw_rate_max");
  detail::requirePositive(yaw_acceleration_max, "ExplorerOptions.yaw_acceleration_max");
  detail::requirePositive(vehicle_radius, "ExplorerOptions.vehicle_radius");
  detail::requirePositive(max_range, "ExplorerOptions.max_range");
  detail::requirePositive(trajectory_length, "ExplorerOptions.trajectory_length");
  detail::requirePositive(resolution, "ExplorerOptions.resolution");
  // Upper ends far beyond any multirotor and depth sensor, low enough that no product of them
  // overflows into the NaN polynomial coefficients or unbounded sweeps they used to cause.
  detail::requireInRange(v_max, 0.0, kMaxSpeed, "ExplorerOptions.v_max", "m/s");
  detail::requireInRange(yaw_rate_max, 0.0, 10.0, "ExplorerOptions.yaw_rate_max", "rad/s");
  detail::requireInRange(yaw_acceleration_max, 0.0, 100.0, "ExplorerOptions.yaw_acceleration_max", "rad/s^2");
  detail::requireInRange(vehicle_radius, 0.0, 5.0, "ExplorerOptions.vehicle_radius", "m");
  detail::requireInRange(max_range, 0.0, 100.0, "ExplorerOptions.max_range", "m");
  detail::requireInRange(trajectory_length, 0.0, 20.0, "ExplorerOptions.trajectory_length", "m");
  detail::requireInRange(resolution, 0.0, 5.0, "ExplorerOptions.resolution", "m");
  detail::requirePositive(tracking_tolerance, "ExplorerOptions.tracking_tolerance");
  detail::require(replan_fraction > 0.0 && replan_fraction <= 1.0,
                  "ExplorerOptions.replan_fraction must be in (0, 1], got " + detail::toString(replan_fraction));
  detail::requireNonNegative(cruise_after_step, "ExplorerOptions.cruise_after_step");
  detail::requireInRange(cruise_after_step, 0.0, 5.0, "ExplorerOptions.cruise_after_step", "s", true);
  detail::require(std::isfinite(slow_step_ratio) && slow_step_ratio >= 0.0 && slow_step_ratio < 1.0,
                  "ExplorerOptions.slow_step_ratio must be in [0, 1), got " + detail::toString(slow_step_ratio));
  detail::requirePositive(global_check_period, "ExplorerOptions.global_check_period");
  detail::require(abort_new_frontier >= 1, "ExplorerOptions.abort_new_frontier must be >= 1, got " +
                                               std::to_string(abort_new_frontier));
  detail::require(abort_back_min_cells >= 0, "ExplorerOptions.abort_back_min_cells must be >= 0, got " +
                                                 std::to_string(abort_back_min_cells));
  detail::require(small_cluster_min_unknown >= 0, "ExplorerOptions.small_cluster_min_unknown must be >= 0, got " +
                                                      std::to_string(small_cluster_min_unknown));
  detail::require(large_cluster_size >= 1,
                  "ExplorerOptions.large_cluster_size must be >= 1, got " + std::to_string(large_cluster_size));
  // A ball wider than the map's range would scan a large part of V for each small cluster.
  detail::requireInRange(unknown_probe_radius, 0.0, 10.0, "ExplorerOptions.unknown_probe_radius", "m");
  detail::require(min_cluster_size >= 1, "ExplorerOptions.min_cluster_size must be >= 1, got " +
                                             std::to_string(min_cluster_size));
  detail::require(cluster_sight_points >= 1, "ExplorerOptions.cluster_sight_points must be >= 1, got " +
                                                 std::to_string(cluster_sight_points));
  detail::require(max_cluster_visits >= 1, "ExplorerOptions.max_cluster_visits must be >= 1, got " +
                                               std::to_string(max_cluster_visits));
  escape.validate();
  recovery.validate();
  state_limits.validate();
  camera.validate();
  detail::require(T_BC.matrix().allFinite(), "ExplorerOptions.T_BC must be finite");
  const Eigen::Matrix3d R_BC = T_BC.linear();
  detail::require((R_BC.transpose() * R_BC - Eigen::Matrix3d::Identity()).norm() < 1e-6 && R_BC.determinant() > 0.0 &&
                      T_BC.matrix().row(3).isApprox(Eigen::RowVector4d(0, 0, 0, 1)),
                  "ExplorerOptions.T_BC must be rigid (an orthonormal rotation of determinant +1, last row 0 0 0 1), "
                  "got rotation columns of length " + detail::toString(Vec3(R_BC.colwise().norm().transpose())) +
                      ", determinant " + detail::toString(R_BC.determinant()) + ", last row " +
                      detail::toString(Eigen::Vector4d(T_BC.matrix().row(3).transpose())));
  startup.validate();
  const double camera_range = std::min(camera.max_range, max_range);
  detail::require(maxStepLength(camera_range, vehicle_radius, resolution) > 0.0,
                  "ExplorerOptions.max_range (with camera.max_range: " + detail::toString(camera_range) +
                      " m) leaves no room for a Peacock step: it must exceed vehicle_radius + resolution = " +
                      detail::toString(vehicle_radius + resolution) + " m");
  reanchor.validate();
  dormant_frontier.validate();
  const ExplorerOptions r = resolved();
  const PeacockOptions peacock0;
  const LocalPlannerOptions local0;
  const PoseGraphOptions graph0;
  const GraphFlightOptions flight0;
  const LoopClosingOptions loop0;
  const OccupancyMapOptions map0;
  requireNotOverridden(map.resolution, map0.resolution, r.map.resolution, "map.resolution", "resolution");
  requireNotOverridden(map.max_range, map0.max_range, r.map.max_range, "map.max_range", "max_range");
  requireNotOverridden(peacock.v_max, peacock0.v_max, r.peacock.v_max, "peacock.v_max", "v_max");
  requireNotOverridden(peacock.trajectory_length, peacock0.trajectory_length, r.peacock.trajectory_length,
                       "peacock.trajectory_length", "trajectory_length");
  requireNotOverridden(peacock.yaw_rate_max, peacock0.yaw_rate_max, r.peacock.yaw_rate_max, "peacock.yaw_rate_max",
                       "yaw_rate_max");
  requireNotOverridden(peacock.yaw_acceleration_max, peacock0.yaw_acceleration_max, r.peacock.yaw_acceleration_max,
                       "peacock.yaw_acceleration_max", "yaw_acceleration_max");
  detail::require(peacock.heading == peacock0.heading || peacock.heading == heading,
                  std::string("ExplorerOptions.peacock.heading ") + toString(peacock.heading) +
                      " is overwritten by ExplorerOptions.heading " + toString(heading) + "; set that instead");
  detail::require(!recovery.turn_in_flight || heading == HeadingMode::Lead,
                  std::string("ExplorerOptions.recovery.turn_in_flight needs heading lead (the yaw turns on the way), got ") +
                      toString(heading));
  requireNotOverridden(local.vehicle_radius, local0.vehicle_radius, r.local.vehicle_radius, "local.vehicle_radius",
                       "vehicle_radius");
  requireNotOverridden(local.yaw_rate_max, local0.yaw_rate_max, r.local.yaw_rate_max, "local.yaw_rate_max",
                       "yaw_rate_max");
  requireNotOverridden(graph.r_max, graph0.r_max, r.graph.r_max, "graph.r_max", "max_range");
  requireNotOverridden(flight.vehicle_radius, flight0.vehicle_radius, r.flight.vehicle_radius,
                       "flight.vehicle_radius", "vehicle_radius");
  requireNotOverridden(flight.yaw_rate_max, flight0.yaw_rate_max, r.flight.yaw_rate_max, "flight.yaw_rate_max",
                       "yaw_rate_max");
  requireNotOverridden(flight.refinement.v_max, flight0.refinement.v_max, r.flight.refinement.v_max,
                       "flight.refinement.v_max", "v_max");
  requireNotOverridden(flight.max_braking_distance, flight0.max_braking_distance, r.flight.max_braking_distance,
                       "flight.max_braking_distance", "trajectory_length");
  requireNotOverridden(loop.r_max, loop0.r_max, r.loop.r_max, "loop.r_max", "max_range");
  requireNotOverridden(loop.v_max, loop0.v_max, r.loop.v_max, "loop.v_max", "v_max");
  r.map.validate();
  r.clusters.validate();
  try {
    r.peacock.validate();
  } catch (const Error& e) {
    if (!(r.peacock.trajectory_length < trajectory_length)) throw;
    // "Lengthen trajectory_length" cannot help a step the camera's range has shortened.
    throw Error(std::string(e.what()) + "; the step is " + detail::toString(r.peacock.trajectory_length) +
                " m, not ExplorerOptions.trajectory_length " + detail::toString(trajectory_length) +
                " m, to fit the camera range of " + detail::toString(r.camera.max_range) +
                " m (ExplorerOptions.trajectory_length): a longer range or a lower v_max");
  }
  r.local.validate();
  r.global.validate();
  // flight before graph: graph.vehicle_radius is derived from flight's sample spacing, and a bad
  // spacing must be blamed on itself.
  r.flight.validate();
  r.graph.validate();
  r.loop.validate();
}

}  // namespace real
