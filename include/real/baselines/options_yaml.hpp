#pragma once

#include <string>

#include "real/baselines/baseline_vehicle.hpp"
#include "real/baselines/nbvp.hpp"
#include "real/baselines/nearest_frontier.hpp"
#include "real/explorer/explorer_options.hpp"

namespace real {

/// Reading and writing the baselines' options as YAML (target real::yaml, as
/// options_yaml.hpp; docs/baselines.md). Each document mirrors its struct, field for field:
///
///  - BaselineVehicle: v_max, yaw_rate_max, vehicle_radius, max_range, trajectory_length,
///    resolution, startup_free_radius (null = 2 vehicle_radius), spin_angle, check_period,
///    sample_spacing, `bounds: {min, max}`, `camera: {width, height, h_fov_deg, v_fov_deg}` and
///    `map: {clear_no_return, insertion, prob_hit, prob_miss, clamp_min, clamp_max,
///    occupancy_threshold}` (the same camera and map keys as ExplorerOptions').
///  - NbvpOptions: lambda, extension_range (null = l_traj), initial_nodes, max_nodes, zero_gain,
///    gain_range (null = r_max), attempts_per_node, seed, and `vehicle:` (the document above).
///  - NearestFrontierOptions: goal_distance, min_region_size, search_margin, sweep_on_arrival,
///    visited_radius, sweep_angle, retarget_in_flight, max_expansions, and `vehicle:`.
///
/// Keys that are absent keep the value of `defaults`; an unknown key is an error that names it
/// ("unknown options key 'vehicle.v_mx'"); the result is validated.

BaselineVehicle parseBaselineVehicle(const std::string& yaml, const BaselineVehicle& defaults);
BaselineVehicle loadBaselineVehicle(const std::string& path, const BaselineVehicle& defaults);
std::string dumpBaselineVehicle(const BaselineVehicle& vehicle);
void saveBaselineVehicle(const BaselineVehicle& vehicle, const std::string& path);

NbvpOptions parseNbvpOptions(const std::string& yaml, const NbvpOptions& defaults);
NbvpOptions loadNbvpOptions(const std::string& path, const NbvpOptions& defaults);
std::string dumpNbvpOptions(const NbvpOptions& options);
void saveNbvpOptions(const NbvpOptions& options, const std::string& path);

NearestFrontierOptions parseNearestFrontierOptions(const std::string& yaml, const NearestFrontierOptions& defaults);
NearestFrontierOptions loadNearestFrontierOptions(const std::string& path, const NearestFrontierOptions& defaults);
std::string dumpNearestFrontierOptions(const NearestFrontierOptions& options);
void saveNearestFrontierOptions(const NearestFrontierOptions& options, const std::string& path);

}  // namespace real

namespace real {

/// The planner options file of `real-explore --config`: ExplorerOptions' keys (options_yaml.hpp)
/// at the top level, and the baselines' own options in the optional sections `nbvp:` and
/// `nearest_frontier:`, each a document parseNbvpOptions / parseNearestFrontierOptions reads.
/// A host applies a section on top of the options it derives from `explorer` (the tool: the
/// vehicle real::sim::baselineVehicleFrom copies), so the shared vehicle is written once.
struct PlannerOptionsFile {
  ExplorerOptions explorer;
  std::string nbvp;              ///< the `nbvp:` section as YAML text ("" when absent)
  std::string nearest_frontier;  ///< the `nearest_frontier:` section as YAML text ("" when absent)
};

/// Throws real::Error as parseExplorerOptions does, and when a section is not a mapping.
PlannerOptionsFile parsePlannerOptionsFile(const std::string& yaml, const ExplorerOptions& defaults);
/// Reads a file; errors name it.
PlannerOptionsFile loadPlannerOptionsFile(const std::string& path, const ExplorerOptions& defaults);

}  // namespace real
