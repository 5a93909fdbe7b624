// The Explorer's perception stage: depth frame -> map -> frontier -> clusters (III.B), with the
// dormant frontier and the map anchors of re-anchoring (docs/architecture.md). Internal to the
// Explorer; the planners read what it keeps and the update records it returns.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "real/core/types.hpp"
#include "real/explorer/explorer_options.hpp"
#include "real/map/detail/anchored_submaps.hpp"
#include "real/map/depth_image.hpp"
#include "real/map/detail/dormant_frontier.hpp"
#include "real/map/frontier.hpp"
#include "real/map/frontier_clusters.hpp"
#include "real/map/occupancy_map.hpp"

namespace real::detail {

/// What one perception call changed: the planners' input since their last plan.
struct PerceptionUpdate {
  /// [m] centres of the cells that became frontier (F_new): those that were Unknown before
  /// (ExplorerOptions::new_frontier_unknown_only), else all that entered F_map.
  std::vector<Vec3> F_new_W;
  std::vector<VoxelIndex> changed;    ///< voxels whose label changed (the graph re-checks them)
  std::size_t discovered = 0;         ///< cells that entered F_map from Unknown
  std::size_t reentered = 0;          ///< cells that entered F_map from known space
  std::size_t put_to_sleep = 0;       ///< frontier cells this frame put to sleep (dormant)
  Vec3 sleep_near_W = Vec3::Zero();   ///< [m] one of them, for the log
  double map_ms = 0.0;                ///< map insertion (or rebuild) time
  double frontier_ms = 0.0;           ///< F_new, F_map, cluster and dormant-frontier update time

  /// Appends `later` (F_new, changes and times accumulate).
  void add(const PerceptionUpdate& later);
  void clear() { *this = PerceptionUpdate{}; }
};

/// What a re-anchoring did (MapReanchorOptions).
struct ReanchorResult {
  bool rebuilt = false;   ///< the map was rebuilt (some voxel moved by at least min_shift)
  double shift = 0.0;     ///< [m] largest voxel motion since the last rebuild
  std::size_t submaps_moved = 0;  ///< submaps placed anew (AnchoredSubmaps::refuse)
  PerceptionUpdate update;
};

/// Map, F_map, its clusters, the dormant frontier and the map anchors, kept consistent: every
/// change of the map goes through here and updates the frontier and clusters with it.
class Perception {
 public:
  /// `options` must be resolved (ExplorerOptions::resolved) and valid.
  explicit Perception(const ExplorerOptions& options);
  Perception(const Perception&) = delete;
  Perception& operator=(const Perception&) = delete;

  /// A depth frame taken at camera pose T_WC, the body at T_WB, at host time `time`.
  PerceptionUpdate integrate(const DepthImage& image, const Eigen::Isometry3d& T_WC,
                             const Eigen::Isometry3d& T_WB, double time);
  /// A point cloud in W measured from o_W.
  PerceptionUpdate integrate(const std::vector<Vec3>& points_W, const Vec3& o_W, double time);
  /// Declares the Unknown voxels of the ball free (the take-off ball, StartupOptions).
  PerceptionUpdate declareFree(const Vec3& c_W, double radius, const Eigen::Isometry3d& T_WB, double time);

  /// Where `past` puts every map anchor (empty when the map is not re-anchored or `past` is
  /// empty). Throws real::Error on a non-finite or non-rigid result; nothing changes.
  std::vector<Eigen::Isometry3d> movedAnchors(const PastPoseCorrection& past) const;
  /// Moves the anchors to `moved` and rebuilds the map when that moves some voxel by at least
  /// reanchor.min_shift; the frontier, the dormant counts and the clusters follow.
  ReanchorResult reanchor(const std::vector<Eigen::Isometry3d>& moved);

  const OccupancyMap& map() const { return map_; }
  const Frontier& frontier() const { return frontier_; }
  const FrontierClusters& clusters() const { return clusters_; }
  std::size_t submapCount() const { return submaps_.submaps(); }

 private:
  /// Files a frame's updates under the current map anchor, starting a new anchor once the body
  /// is anchor_spacing or anchor_yaw away from it (like a VIO keyframe).
  void record(const InsertResult& inserted, const Eigen::Isometry3d& T_WB, double time);
  /// The frontier and clusters after the map changed `changed`.
  PerceptionUpdate updateFrontier(const std::vector<VoxelIndex>& changed);

  /// A map anchor: the body pose T_WB (as the host's estimator now puts it) at which the frames
  /// filed under it began, and the host time it was reported at.
  struct MapAnchor {
    double time = 0.0;
    Eigen::Isometry3d T_WB = Eigen::Isometry3d::Identity();
  };

  PinholeCamera camera_;
  MapReanchorOptions reanchor_options_;
  bool new_frontier_unknown_only_;
  OccupancyMap map_;
  Frontier frontier_;
  AnchoredSubmaps submaps_;
  FrontierClusters clusters_;
  DormantFrontier dormant_;
  std::vector<MapAnchor> anchors_;
};

}  // namespace real::detail
