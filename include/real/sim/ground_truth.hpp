#pragma once

#include <cstdint>
#include <vector>

#include "real/core/types.hpp"
#include "real/map/map_view.hpp"
#include "real/sim/world.hpp"

namespace real::sim {

/// Options of the ground-truth explorable volume (docs/simulation.md).
struct GroundTruthOptions {
  double resolution = 0.3;  ///< [m] voxel edge; must equal the planner map's (rho_oct, Table I)
  /// [m] vehicle clearance: a voxel centre is reachable when every voxel its ball of this radius
  /// touches is free and inside V (MapView::isSphereFree on a perfect map).
  double clearance = 0.3;

  /// Throws real::Error naming the first bad field.
  void validate() const;
};

/// The ground-truth class of a voxel of V.
enum class VoxelTruth : std::uint8_t {
  Free,      ///< its closed cube touches no world triangle
  Occupied,  ///< a triangle passes through the cube's interior
  Boundary   ///< a triangle touches only the cube's faces (a surface on a voxel boundary, e.g.
             ///< a floor at z = 0): the sensor may honestly call it free or occupied
};

enum class GroundTruthStatus {
  Ok,
  StartBlocked  ///< the start voxel's centre has less than `clearance` to the world or to V's
                ///< faces: nothing is explorable
};

/// How much of the explorable volume a map knows.
struct Coverage {
  std::size_t total = 0;    ///< explorable voxels
  std::size_t known = 0;    ///< of which the map says Free or Occupied
  std::size_t correct = 0;  ///< of which the map's label is right (Boundary: either known label)
  /// The wrong labels, by kind (correct + unknown + both of these == total). With pose drift
  /// they tell a map that was never seen (unknown) from one that was seen from the wrong place:
  /// a surface mapped a voxel off leaves a free voxel called occupied and an occupied one
  /// called free.
  std::size_t free_as_occupied = 0;  ///< explorable free voxels the map calls Occupied
  std::size_t occupied_as_free = 0;  ///< explorable Occupied voxels (not Boundary) the map calls Free
  double coverage = 0.0;        ///< correct / total (0 when total == 0): the issue's coverage(t)
  double known_fraction = 0.0;  ///< known / total
  double explored_volume_m3 = 0.0;  ///< [m^3] correct * resolution^3
};

/// The explorable part of V for one world, start and clearance:
///  1. voxelise the world's triangles exactly (triangle / closed-box and open-box overlap by the
///     separating-axis theorem) into Free, Occupied and Boundary voxels;
///  2. flood-fill (6-connected) the voxel centres the vehicle fits at, from the start's voxel;
///  3. explorable free = every voxel the vehicle's ball touches at some reached centre;
///  4. explorable occupied = the Occupied and Boundary voxels of V 26-adjacent to those (the
///     surfaces that bound the free space, corners included).
/// Voxel indices follow MapView: voxel i covers [i res, (i + 1) res), in V when its centre is.
class GroundTruth {
 public:
  /// Throws real::Error on bad options or bounds, a non-finite start, or a world with a
  /// triangle indexing a missing vertex.
  GroundTruth(const World& world, const Aabb& bounds, const Vec3& start_W,
              const GroundTruthOptions& options = {});

  GroundTruthStatus status() const { return status_; }
  const GroundTruthOptions& options() const { return options_; }
  const Aabb& bounds() const { return bounds_; }

  /// Class of any voxel of V (throws real::Error for a voxel outside V).
  VoxelTruth truth(const VoxelIndex& v) const;
  /// Explorable voxels, ascending in (z, y, x) order.
  const std::vector<VoxelIndex>& explorableFree() const { return free_; }
  const std::vector<VoxelIndex>& explorableOccupied() const { return occupied_; }
  std::size_t explorableCount() const { return free_.size() + occupied_.size(); }
  /// [m^3] explorableCount() * resolution^3.
  double explorableVolume() const;

  /// Compares `map` with the ground truth voxel by voxel. Throws real::Error when the map's
  /// resolution differs from options().resolution.
  Coverage coverage(const MapView& map) const;

 private:
  std::size_t linear(const VoxelIndex& v) const;  // v must be in the grid

  GroundTruthOptions options_;
  Aabb bounds_;
  GroundTruthStatus status_ = GroundTruthStatus::Ok;
  VoxelIndex lo_ = VoxelIndex::Zero();
  VoxelIndex dims_ = VoxelIndex::Zero();
  std::vector<VoxelTruth> cells_;
  std::vector<VoxelIndex> free_;
  std::vector<VoxelIndex> occupied_;
  std::vector<VoxelTruth> occupied_truth_;  // truth of each occupied_ voxel
};

}  // namespace real::sim
