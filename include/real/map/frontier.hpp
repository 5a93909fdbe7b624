#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

#include "real/map/depth_image.hpp"
#include "real/map/detail/voxel_grid.hpp"
#include "real/map/map_view.hpp"

namespace real {

/// Eq. (1): v is a frontier cell when it is Free, inside V, and at least one of its six face
/// neighbours (centroid distance = resolution) is Unknown *and inside V*: the unknown outside
/// V is never explored, so it makes no frontier.
bool isFrontierCell(const MapView& map, const VoxelIndex& v);

/// Reference: eq. (1) evaluated on every voxel of V (brute force, for tests and start-up).
std::vector<VoxelIndex> bruteForceFrontier(const MapView& map);

/// What one Frontier::update changed.
struct FrontierUpdate {
  std::vector<VoxelIndex> F_new;    ///< cells that entered F_map with this frame
  /// The cells of F_new that the frame observed for the first time: Unknown before this update,
  /// and with no face neighbour that was Occupied before it. The rest of F_new were known (a
  /// wall voxel re-labelled free by a drifted or corrected ray, a free cell whose neighbour a
  /// re-anchored map no longer holds, a woken dormant cell) or appeared next to a known wall,
  /// which a ray reaches in space already flown when the pose has drifted by a voxel or more:
  /// frontier again, but nothing new was seen there.
  std::vector<VoxelIndex> discovered;
  std::vector<VoxelIndex> removed;  ///< cells of F_map that stopped being frontier
  std::size_t examined = 0;         ///< cells re-evaluated
};

/// How much of F_map a camera would see.
struct FrustumFrontier {
  bool any = false;       ///< at least one F_map cell centre in the frustum
  std::size_t count = 0;  ///< how many (stops at 1 when only `any` was asked for)
};

/// F_map (section III.B), kept incrementally: after each frame only the voxels whose state
/// changed and their face neighbours are re-examined. F_new is the last update's new cells,
/// and `discovered` those of them that were Unknown before it.
///
/// Beyond the paper, a cell of eq. (1) can be put to sleep (setDormant): it leaves F_map, so it
/// makes no cluster, no F_new and no "frontier in view", until it or a face neighbour changes
/// state; then update() re-examines it as usual (it re-enters F_map, and F_new, if it still is
/// a frontier cell). DormantFrontier decides which cells sleep: those whose unknown neighbours
/// all lie directly behind a surface the camera keeps measuring.
/// Holds a reference to the map, which must outlive it. When the map is an OccupancyMap its
/// dense state bytes are read directly.
class Frontier {
 public:
  /// Builds F_map from the map's current state (a full scan).
  explicit Frontier(const MapView& map);

  /// Re-examines `changed` (InsertResult::changed, or every voxel set by hand on a GridMap)
  /// and their face neighbours; returns F_new and the removed cells.
  FrontierUpdate update(const std::vector<VoxelIndex>& changed);
  /// Full rescan (after OccupancyMap::load, for instance). F_new and `discovered` are then
  /// every cell; no cell stays dormant.
  FrontierUpdate rebuild();

  /// Takes the given cells of F_map out of it until their neighbourhood changes (see above).
  /// Cells that are not in F_map are ignored. The result lists the cells taken out as
  /// `removed` (feed it to FrontierClusters::update); F_new is empty.
  FrontierUpdate setDormant(const std::vector<VoxelIndex>& cells);
  bool isDormant(const VoxelIndex& v) const { return grid_.contains(v) && dormant_[grid_.linear(v)] != 0; }
  std::size_t dormantCount() const { return dormant_count_; }

  /// F_map, in no particular order.
  const std::vector<VoxelIndex>& cells() const { return cells_; }
  std::size_t size() const { return cells_.size(); }
  bool contains(const VoxelIndex& v) const {
    return grid_.contains(v) && slot_[grid_.linear(v)] >= 0;
  }
  const MapView& map() const { return *map_; }

  /// Cells of F_map whose centre lies in the view frustum of `camera` at pose T_WC and within
  /// `range` [m] of the camera centre (the local planner's "is F_new / F_map in the FoV?").
  /// With count_all = false it stops at the first cell. Throws real::Error on a non-finite pose.
  FrustumFrontier inFrustum(const PinholeCamera& camera, const Eigen::Isometry3d& T_WC,
                            double range, bool count_all = true) const;

 private:
  bool evaluate(std::size_t linear_index) const;
  std::uint8_t state(std::size_t linear_index) const;
  bool wasUndiscovered(const VoxelIndex& v, std::size_t linear_index) const;
  void examine(const VoxelIndex& v, FrontierUpdate& out);
  void take(std::size_t linear_index);

  const MapView* map_;
  detail::VoxelGrid grid_;
  const std::uint8_t* dense_ = nullptr;  ///< OccupancyMap's state bytes, when available
  std::vector<std::int32_t> slot_;       ///< index into cells_, -1 when not frontier
  std::vector<VoxelIndex> cells_;
  std::vector<std::uint8_t> dormant_;  ///< 1 for a sleeping cell of eq. (1), see setDormant
  /// Each cell's state (Occupancy) as of the last update: during an update, the state before
  /// it (a voxel changes state only in an update that lists it).
  std::vector<std::uint8_t> prior_;
  std::size_t dormant_count_ = 0;
};

}  // namespace real
