#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "real/core/types.hpp"
#include "real/map/depth_image.hpp"
#include "real/sim/limits.hpp"
#include "real/sim/world.hpp"

namespace real::sim {

/// An exploration scenario: which world, the volume V to explore, where the vehicle starts and
/// the sensor / trajectory settings of the paper's Table I. Every field is a plain member, so
/// a host (or the command line) overrides any value after loading, then calls validate().
/// The defaults are the paper's small-scale setting (Table I) in a 24 x 28 x 3 m volume.
struct Scenario {
  std::string name;                                   ///< e.g. "small_maze" or "builtin:maze"
  std::string world;                                  ///< world file (absolute after loadScenario) or "builtin:<name>"
  std::vector<std::string> model_paths;               ///< model folders for model:// URIs (absolute after loadScenario)
  std::uint64_t world_seed = 1;                       ///< seed of a generated built-in world
  Aabb bounds{Vec3(0.0, 0.0, 0.0), Vec3(24.0, 28.0, 3.0)};  ///< [m] the exploration volume V
  Vec3 start_p_W = Vec3(2.0, 2.0, 1.0);               ///< [m] start position, in free space
  double start_yaw = 0.0;                             ///< [rad] start heading
  double h_fov = 90.0 * 3.14159265358979323846 / 180.0;   ///< [rad] camera horizontal field of view
  double v_fov = 67.5 * 3.14159265358979323846 / 180.0;   ///< [rad] camera vertical field of view
  double max_range = 6.0;                             ///< [m] r_max, sensor range
  double trajectory_length = 2.5;                     ///< [m] l_traj, length of a Peacock trajectory
  double resolution = 0.3;                            ///< [m] map voxel edge
  double yaw_rate_max = 1.0;                          ///< [rad/s] yaw rate limit
  std::vector<double> v_max{0.75, 1.5, 2.5};          ///< [m/s] speeds to run (Table II)
  SimulationLimits limits;                            ///< world and map size refused before building them

  /// Throws real::Error naming the first invalid field and its value (start outside bounds
  /// included): a field outside its range (max_range (0, 100] m, trajectory_length (0, 20] m,
  /// resolution (0, 5] m, yaw_rate_max (0, 10] rad/s, each v_max (0, 20] m/s), or bounds at
  /// resolution holding more than limits.max_voxels voxels.
  void validate() const;

  /// The scenario's depth camera at `width` x `height` px (160 x 120 by default, as
  /// DepthCameraOptions).
  PinholeCamera camera(int width = 160, int height = 120) const {
    return PinholeCamera::fromFov(h_fov, v_fov, width, height, max_range);
  }
};

/// Reads a scenario.yaml (the format of ../shared/worlds/*/scenario.yaml):
///
///     world: small_maze.world      # relative to the yaml's folder, or builtin:<name>
///     model_path: models           # one folder or a list, relative to the yaml's folder
///     world_seed: 1                # optional, for built-in worlds
///     bounds: {min: [x, y, z], max: [x, y, z]}
///     start: {position: [x, y, z], yaw: 0.0}
///     sensor: {fov_deg: [90.0, 67.5], max_range: 6.0}
///     trajectory_length: 2.5
///     resolution: 0.3
///     yaw_rate_max: 1.0
///     v_max: [0.75, 1.5, 2.5]      # or a single number
///     limits: {max_triangles: 1000000, max_voxels: 4000000}   # SimulationLimits
///
/// `world` is required; every other key is optional and keeps Scenario's default. The name is
/// the yaml's folder name. Throws real::Error naming the file and the key on unreadable or
/// malformed YAML, an unknown or repeated key (a typo or a second value would otherwise be
/// silently ignored), a value of the wrong type or size, a NaN or infinite number, a world
/// file or model folder that does not exist, or a value that fails validate().
Scenario loadScenario(const std::string& yaml_path);

/// The scenario's world: a built-in world generated from `world_seed` or the world file
/// loaded with its model paths and `limits` (real::Error as loadWorld / builtinWorld).
World loadScenarioWorld(const Scenario& scenario);

}  // namespace real::sim
