#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

#include "real/map/depth_image.hpp"
#include "real/map/detail/voxel_grid.hpp"
#include "real/map/dormant_frontier.hpp"
#include "real/map/frontier.hpp"
#include "real/map/occupancy_map.hpp"

namespace real::detail {

/// Finds frontier cells that more looking cannot resolve. A frontier cell's unknown neighbour u
/// is usually unknown because nothing has looked at it yet. But the unknown just behind a
/// surface (the inside of a wall, a hollow between two wall boxes) is never seen, and where the
/// surface runs through a voxel, grazing rays label that voxel free: eq. (1) then makes it a
/// frontier cell. Looking at it straight on labels it occupied again (its cluster "explored"),
/// grazing rays later free it again, and the global planner flies back, over and over
/// (small_maze seed 1 with perfect odometry: 300 of 957 s spent on such clusters with nothing
/// learnt).
///
/// The test, per frame: an unknown voxel u of V lies in the image within max_distance, and the
/// pixel its centre projects to measured a surface before u, inside a face neighbour of u: the
/// world ends directly in front of u, so no view from that side sees it. After blocked_views
/// such frames u is *unobservable*, and every F_map cell whose in-V unknown face neighbours are
/// all unobservable is reported for Frontier::setDormant. A genuine frontier does not count:
/// the ray through u reaches it, and labels it.
///
/// The voxels tested are the unknown face neighbours of the frame's hit voxels (where surfaces
/// are) and of the F_map cells near the camera. A voxel's count restarts when its state
/// changes (observe's `inserted.changed`, forget()).
/// Holds a reference to the frontier, which must outlive it. Not thread-safe.
class DormantFrontier {
 public:
  explicit DormantFrontier(const Frontier& frontier, const DormantFrontierOptions& options = {});

  /// Call after `image`, taken by `camera` at T_WC, was integrated (`inserted` is what
  /// OccupancyMap::insertDepthImage returned) and the frontier updated with it. Returns the
  /// cells of F_map to put to sleep (Frontier::setDormant). Throws real::Error, nothing
  /// changed, on a non-finite T_WC, an invalid camera or an image of another size.
  std::vector<VoxelIndex> observe(const DepthImage& image, const PinholeCamera& camera, const Eigen::Isometry3d& T_WC,
                                  const InsertResult& inserted);
  /// Restarts the counts of voxels whose state changed other than by a frame (a re-anchored map).
  void forget(const std::vector<VoxelIndex>& changed);

  /// Frames counted so far for unknown voxel u (0 outside the map).
  int blockedViews(const VoxelIndex& u) const {
    return grid_.contains(u) ? static_cast<int>(views_[grid_.linear(u)]) : 0;
  }
  bool isUnobservable(const VoxelIndex& u) const { return blockedViews(u) >= options_.blocked_views; }
  const DormantFrontierOptions& options() const { return options_; }

 private:
  void countIfBlocked(const VoxelIndex& u, const DepthImage& image, const PinholeCamera& camera,
                      const Eigen::Isometry3d& T_WC, const Eigen::Isometry3d& T_CW, std::uint32_t mark);
  bool onlyUnobservableUnknown(const VoxelIndex& f) const;

  const Frontier* frontier_;
  DormantFrontierOptions options_;
  detail::VoxelGrid grid_;
  std::vector<std::uint8_t> views_;   ///< blocked frames per voxel of V
  std::vector<std::uint32_t> stamp_;  ///< frame mark: counted at most once per frame
  std::uint32_t frame_ = 0;
};

}  // namespace real::detail
