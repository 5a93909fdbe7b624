#include "real/explorer/explorer_options.hpp"

#include <algorithm>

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

ExplorerOptions ExplorerOptions::resolved() const {
  ExplorerOptions o = *this;
  o.map.bounds = bounds;
  o.map.resolution = resolution;
  o.map.max_range = max_range;
  o.camera.max_range = std::min(o.camera.max_range, max_range);
  o.peacock.v_max = v_max;
  o.peacock.trajectory_length = trajectory_length;
  o.peacock.yaw_rate_max = yaw_rate_max;
  o.peacock.fov_horizontal = camera.horizontalFov();
  o.peacock.fov_vertical = camera.verticalFov();
  if (!peacock_yaw_spread) {
    // The widest first-step fan (up to 0.6 rad) whose outermost step keeps yaw_rate_max.
    for (double spread = 0.6; spread > 0.04; spread -= 0.05) {
      o.peacock.yaw_spread = spread;
      try {
        o.peacock.validate();
        break;
      } catch (const Error&) {
      }
    }
  } else {
    o.peacock.yaw_spread = *peacock_yaw_spread;
  }
  o.local.vehicle_radius = vehicle_radius;
  o.local.yaw_rate_max = yaw_rate_max;
  o.graph.r_max = max_range;
  // Graph edges keep the clearance a flown trajectory is checked with (isTrajectoryClear: balls
  // of clearanceRadius at samples <= 0.1 m apart), not the bare vehicle radius: a stop-and-go
  // flight along edges clear only by the radius failed that check (and the in-flight re-check)
  // next to walls, and the Explorer gave up reachable clusters one after another (small_maze
  // seed 4 ended "complete" with 24 % of the explorable free space unknown).
  o.graph.vehicle_radius = clearanceRadius(vehicle_radius, std::max(0.1, o.global.flight.refinement.sample_spacing));
  o.global.flight.vehicle_radius = vehicle_radius;
  o.global.flight.yaw_rate_max = yaw_rate_max;
  o.global.flight.refinement.v_max = v_max;
  o.global.flight.max_braking_distance = trajectory_length;
  o.loop.enabled = loop_closing;
  o.loop.r_max = max_range;
  o.loop.v_max = v_max;
  return o;
}

void ExplorerOptions::validate() const {
  bounds.validate("ExplorerOptions.bounds");
  detail::requirePositive(v_max, "ExplorerOptions.v_max");
  detail::requirePositive(yaw_rate_max, "ExplorerOptions.yaw_rate_max");
  detail::requirePositive(vehicle_radius, "ExplorerOptions.vehicle_radius");
  detail::requirePositive(max_range, "ExplorerOptions.max_range");
  detail::requirePositive(trajectory_length, "ExplorerOptions.trajectory_length");
  detail::requirePositive(resolution, "ExplorerOptions.resolution");
  // Upper ends far beyond any multirotor and depth sensor, low enough that no product of them
  // overflows into the NaN polynomial coefficients or unbounded sweeps they used to cause.
  detail::requireInRange(v_max, 0.0, 20.0, "ExplorerOptions.v_max", "m/s");
  detail::requireInRange(yaw_rate_max, 0.0, 10.0, "ExplorerOptions.yaw_rate_max", "rad/s");
  detail::requireInRange(vehicle_radius, 0.0, 5.0, "ExplorerOptions.vehicle_radius", "m");
  detail::requireInRange(max_range, 0.0, 100.0, "ExplorerOptions.max_range", "m");
  detail::requireInRange(trajectory_length, 0.0, 20.0, "ExplorerOptions.trajectory_length", "m");
  detail::requireInRange(resolution, 0.0, 5.0, "ExplorerOptions.resolution", "m");
  detail::requirePositive(tracking_tolerance, "ExplorerOptions.tracking_tolerance");
  detail::require(replan_fraction > 0.0 && replan_fraction <= 1.0,
                  "ExplorerOptions.replan_fraction must be in (0, 1], got " + detail::toString(replan_fraction));
  detail::requireNonNegative(cruise_after_step, "ExplorerOptions.cruise_after_step");
  detail::requireInRange(cruise_after_step, 0.0, 5.0, "ExplorerOptions.cruise_after_step", "s", true);
  detail::requirePositive(global_check_period, "ExplorerOptions.global_check_period");
  detail::require(abort_new_frontier >= 1, "ExplorerOptions.abort_new_frontier must be >= 1, got " +
                                               std::to_string(abort_new_frontier));
  detail::require(abort_back_min_cells >= 0, "ExplorerOptions.abort_back_min_cells must be >= 0, got " +
                                                 std::to_string(abort_back_min_cells));
  detail::require(min_cluster_size >= 1, "ExplorerOptions.min_cluster_size must be >= 1, got " +
                                             std::to_string(min_cluster_size));
  detail::require(max_cluster_visits >= 1, "ExplorerOptions.max_cluster_visits must be >= 1, got " +
                                               std::to_string(max_cluster_visits));
  escape.validate();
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
  reanchor.validate();
  dormant_frontier.validate();
  const ExplorerOptions r = resolved();
  r.map.validate();
  r.clusters.validate();
  r.peacock.validate();
  r.local.validate();
  // global before graph: graph.vehicle_radius is derived from global.flight's sample spacing,
  // and a bad spacing must be blamed on itself.
  r.global.validate();
  r.graph.validate();
  r.loop.validate();
}

}  // namespace real
