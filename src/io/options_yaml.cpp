#include "real/io/options_yaml.hpp"

#include <map>

#include "yaml_fields.hpp"

namespace real {

namespace {

using namespace detail::yaml;

/// The one table of every option, used by both reading and writing so they cannot disagree.
template <typename F>
void visitFields(ExplorerOptions& o, CameraFields& cam, F&& f) {
  f("bounds.min", o.bounds.min);
  f("bounds.max", o.bounds.max);
  f("v_max", o.v_max);
  f("yaw_rate_max", o.yaw_rate_max);
  f("yaw_acceleration_max", o.yaw_acceleration_max);
  f("heading", o.heading);
  f("vehicle_radius", o.vehicle_radius);
  f("max_range", o.max_range);
  f("trajectory_length", o.trajectory_length);
  f("resolution", o.resolution);
  f("loop_closing", o.loop_closing);
  f("return_home", o.return_home);
  f("tracking_tolerance", o.tracking_tolerance);
  f("replan_fraction", o.replan_fraction);
  f("cruise_after_step", o.cruise_after_step);
  f("slow_step_ratio", o.slow_step_ratio);
  f("slow_step_at_rest", o.slow_step_at_rest);
  f("global_check_period", o.global_check_period);
  f("abort_new_frontier", o.abort_new_frontier);
  f("new_frontier_unknown_only", o.new_frontier_unknown_only);
  f("resume_after_correction", o.resume_after_correction);
  f("carry_through_correction", o.carry_through_correction);
  f("pair_within_view", o.pair_within_view);
  f("abort_back_min_cells", o.abort_back_min_cells);
  f("min_cluster_size", o.min_cluster_size);
  f("max_cluster_visits", o.max_cluster_visits);
  f("small_cluster_min_unknown", o.small_cluster_min_unknown);
  f("large_cluster_size", o.large_cluster_size);
  f("unknown_probe_radius", o.unknown_probe_radius);
  f("cluster_sight_points", o.cluster_sight_points);
  f("escape.max_distance", o.escape.max_distance);
  f("escape.step", o.escape.step);
  f("escape.headings", o.escape.headings);
  f("escape.speed", o.escape.speed);
  f("recovery.turns_before_global", o.recovery.turns_before_global);
  f("recovery.turn_min_frontier", o.recovery.turn_min_frontier);
  f("recovery.turn_headings", o.recovery.turn_headings);
  f("recovery.turn_in_flight", o.recovery.turn_in_flight);
  f("recovery.approach_frontier", o.recovery.approach_frontier);
  f("recovery.approaches_before_turn", o.recovery.approaches_before_turn);
  f("recovery.approach_min_length", o.recovery.approach_min_length);
  f("recovery.approach_standoff", o.recovery.approach_standoff);
  f("recovery.wait_turn", o.recovery.wait_turn);
  f("recovery.max_hold_turn", o.recovery.max_hold_turn);
  f("recovery.escape_margin", o.recovery.escape_margin);
  f("recovery.graph_repairs", o.recovery.graph_repairs);
  f("recovery.given_up_rounds", o.recovery.given_up_rounds);
  f("recovery.same_cluster_distance", o.recovery.same_cluster_distance);
  f("recovery.bridge_join_distance", o.recovery.bridge_join_distance);
  f("recovery.bridge_view_distance", o.recovery.bridge_view_distance);
  f("state_limits.speed_ratio", o.state_limits.speed_ratio);
  f("state_limits.yaw_rate_ratio", o.state_limits.yaw_rate_ratio);
  f("state_limits.max_acceleration", o.state_limits.max_acceleration);
  f("state_limits.max_jerk", o.state_limits.max_jerk);
  visitCamera("camera.", cam, f);
  f("startup.spin_angle", o.startup.spin_angle);
  f("startup.free_radius", o.startup.free_radius);
  visitMap("map.", o.map, f);
  f("reanchor.enabled", o.reanchor.enabled);
  f("reanchor.min_shift", o.reanchor.min_shift);
  f("reanchor.submap_min_shift", o.reanchor.submap_min_shift);
  f("reanchor.anchor_spacing", o.reanchor.anchor_spacing);
  f("reanchor.anchor_yaw", o.reanchor.anchor_yaw);
  f("clusters.max_radius", o.clusters.max_radius);
  f("dormant_frontier.enabled", o.dormant_frontier.enabled);
  f("dormant_frontier.blocked_views", o.dormant_frontier.blocked_views);
  f("dormant_frontier.max_distance", o.dormant_frontier.max_distance);
  f("peacock.pitch_samples", o.peacock.pitch_samples);
  f("peacock.pitch_spread", o.peacock.pitch_spread);
  f("peacock.yaw_samples", o.peacock.yaw_samples);
  f("peacock.yaw_spread", o.peacock_yaw_spread);  // unset (null): the widest fan within yaw_rate_max
  f("peacock.second_yaw_samples", o.peacock.second_yaw_samples);
  f("peacock.second_yaw_spread", o.peacock.second_yaw_spread);
  f("peacock.end_yaw_ratio", o.peacock.end_yaw_ratio);
  f("peacock.sample_spacing", o.peacock.sample_spacing);
  f("peacock.max_speed_ratio", o.peacock.max_speed_ratio);
  f("peacock.max_duration_stretch", o.peacock.max_duration_stretch);
  f("local.gamma", o.local.gamma);
  f("local.lambda", o.local.lambda);
  f("graph.node_spacing", o.graph.node_spacing);
  f("graph.correction_tolerance", o.graph.correction_tolerance);
  f("global.zeta", o.global.zeta);
  f("global.sight_radius", o.global.sight_radius);
  f("global.sight_stop_distance", o.global.sight_stop_distance);
  f("global.sight_point_nodes", o.global.sight_point_nodes);
  f("global.sight_elevation_limit", o.global.sight_elevation_limit);
  f("global.choice", o.global.choice);
  f("global.tour_sites", o.global.tour_sites);
  f("global.keep_ratio", o.global.keep_ratio);
  f("global.keep_margin", o.global.keep_margin);
  f("global.keep_radius", o.global.keep_radius);
  // The graph flights (global, loop-closing, home) share ExplorerOptions::flight.
  f("flight.speed_factor", o.flight.speed_factor);
  f("flight.leg_acceleration_max", o.flight.leg_acceleration_max);
  f("flight.max_acceleration", o.flight.max_acceleration);
  f("flight.max_time_stretches", o.flight.max_time_stretches);
  f("flight.turn_on_approach", o.flight.turn_on_approach);
  f("flight.turn_before_departure", o.flight.turn_before_departure);
  f("flight.turn_while_braking", o.flight.turn_while_braking);
  f("flight.slow_down_steps", o.flight.slow_down_steps);
  f("flight.sample_spacing", o.flight.refinement.sample_spacing);
  f("flight.max_repair_iterations", o.flight.refinement.max_repair_iterations);
  f("loop.tau_slope", o.loop.tau_slope);
  f("loop.tau_offset", o.loop.tau_offset);
  f("loop.kappa_slope", o.loop.kappa_slope);
  f("loop.kappa_offset", o.loop.kappa_offset);
  f("loop.suppress_repeats", o.loop.suppress_repeats);
}

}  // namespace

namespace detail::yaml {

ExplorerOptions explorerOptionsFrom(const YAML::Node& root, const ExplorerOptions& defaults) {
  std::map<std::string, YAML::Node> flat = flattenDocument(root);
  ExplorerOptions o = defaults;
  CameraFields cam = cameraFieldsOf(o.camera);
  const CameraFields cam0 = cam;
  visitFields(o, cam, Reader{flat});
  requireAllRead(flat);
  applyCameraFields(cam, cam0, o.camera);
  o.validate();
  return o;
}

}  // namespace detail::yaml

ExplorerOptions parseExplorerOptions(const std::string& yaml, const ExplorerOptions& defaults) {
  return explorerOptionsFrom(loadDocument(yaml, kSource), defaults);
}

ExplorerOptions loadExplorerOptions(const std::string& path, const ExplorerOptions& defaults) {
  return loadOptionsFile(path, [&](const std::string& text) { return parseExplorerOptions(text, defaults); });
}

std::string dumpExplorerOptions(const ExplorerOptions& options) {
  ExplorerOptions o = options;
  CameraFields cam = cameraFieldsOf(o.camera);
  Writer w;
  visitFields(o, cam, w);
  return w.text();
}

void saveExplorerOptions(const ExplorerOptions& options, const std::string& path) {
  writeOptionsFile(path, dumpExplorerOptions(options));
}

}  // namespace real
