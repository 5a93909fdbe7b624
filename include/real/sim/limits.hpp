#pragma once

#include <cstddef>
#include <string>

#include "real/core/types.hpp"

namespace real::sim {

/// What one simulated run may build, checked before it is built, so an oversized world or map
/// is refused in a second with a message instead of running for minutes into swap
/// (docs/simulation.md, "Memory and time guards", has the measurements behind the defaults).
/// A scenario carries them (`limits:` in scenario.yaml; `--max-triangles` / `--max-voxels` of
/// real-explore override them).
struct SimulationLimits {
  /// [triangles] largest world: loadWorld refuses one whose collision geometry (meshes after
  /// triangulation, each use of a mesh counted, and the tessellated primitives) adds up to
  /// more. A triangle costs about 0.8 kB across the simulator (mesh import, the world's soup,
  /// Embree's and FCL's trees, the ground-truth voxelisation) and 20 us of start-up.
  std::size_t max_triangles = 1000000;
  /// [voxels] largest exploration volume V at the map resolution (voxelCount). The planner's
  /// map mirrors V densely and the ground truth holds every voxel of it, and a run's compute
  /// grows faster than the voxel count: the small maze at 0.1 m (2.0 M voxels) runs about 2.5x
  /// faster than real time, at 0.075 m (4.8 M) slower.
  std::size_t max_voxels = 4000000;

  /// Throws real::Error naming `what` ("Scenario.limits") and the bad field (each must be >= 1).
  void validate(const std::string& what = "SimulationLimits") const;
};

/// The voxels of `bounds` at `resolution` as the planner's map counts them (those whose centre
/// lies in V, MapView); saturates at SIZE_MAX (a volume of 1e300 m or a resolution of 1e-300 m
/// does not wrap around). `bounds` must be valid and `resolution` > 0.
std::size_t voxelCount(const Aabb& bounds, double resolution);

/// Throws real::Error when `bounds` at `resolution` hold more than limits.max_voxels voxels:
/// the message names the volume, the resolution, the count, the memory it would take and the
/// limit. `what` names the owner of the fields ("Scenario").
void requireMapWithinLimits(const Aabb& bounds, double resolution, const SimulationLimits& limits,
                            const std::string& what);

}  // namespace real::sim
