#pragma once

#include <cstddef>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "real/core/types.hpp"
#include "real/map/detail/voxel_grid.hpp"
#include "real/map/frontier.hpp"

namespace real {

/// Options of the frontier clustering used by the global planner (section III.F).
struct FrontierClusterOptions {
  /// [m] largest distance of a member cell centre from its cluster centre p_w. A connected
  /// group that is larger is split in two through its centre, across its principal axis, and
  /// again until every part fits (FUEL splits the same way, in the horizontal plane, at 2 m).
  /// 2 m keeps a whole cluster inside one r_max = 6 m view from its centre's neighbourhood.
  double max_radius = 2.0;

  /// Throws real::Error naming the field and its value.
  void validate() const;
};

/// One cluster C_w of F_map.
struct FrontierCluster {
  std::uint64_t id = 0;            ///< stable while the cluster's cells do not change
  Vec3 p_W = Vec3::Zero();         ///< [m] centre p_w: mean of the member cell centres
  std::size_t size = 0;            ///< S_w: number of member cells (eq. 6)
  std::vector<VoxelIndex> cells;   ///< member cells of F_map
  Aabb box;                        ///< [m] bounding box of the member cells' centres
};

/// What one update did to the cluster set.
struct ClusterUpdate {
  std::vector<std::uint64_t> created;  ///< ids of the clusters formed by this update
  std::vector<std::uint64_t> removed;  ///< ids that no longer exist
};

/// The clusters C of F_map, maintained incrementally: a cluster that lost a cell, or that is
/// 26-adjacent to a new frontier cell, is dissolved; its remaining cells and the new cells are
/// grouped by 26-connectivity and split until they fit max_radius; every other cluster keeps its
/// id and members. The clusters always partition F_map.
class FrontierClusters {
 public:
  /// Clusters the frontier's current F_map. The frontier must outlive this object.
  FrontierClusters(const Frontier& frontier, const FrontierClusterOptions& options = {});

  /// Applies one Frontier::update (or rebuild) result.
  ClusterUpdate update(const FrontierUpdate& delta);

  const std::vector<FrontierCluster>& clusters() const { return clusters_; }
  /// Id of the cluster holding cell v, 0 when v is not in F_map.
  std::uint64_t clusterOf(const VoxelIndex& v) const;
  const FrontierCluster* find(std::uint64_t id) const;

 private:
  void form(std::vector<VoxelIndex> cells, ClusterUpdate& out);
  void dissolve(std::uint64_t id, std::vector<VoxelIndex>& pool, ClusterUpdate& out);

  const Frontier* frontier_;
  FrontierClusterOptions options_;
  detail::VoxelGrid grid_;
  std::vector<std::uint64_t> owner_;  ///< cluster id per voxel of V, 0 = none
  std::vector<std::uint32_t> stamp_;  ///< scratch marks for the grouping
  std::uint32_t stamp_value_ = 0;
  std::vector<FrontierCluster> clusters_;
  std::unordered_map<std::uint64_t, std::size_t> index_;  ///< id -> position in clusters_
  std::uint64_t next_id_ = 1;
};

}  // namespace real
