#pragma once
// Plain OctoMap as the reference the occupancy map's integration is compared against.

#include <vector>

#include <octomap/OcTree.h>

#include <real/map/occupancy_map.hpp>

namespace real::test {

/// An OcTree with the map's sensor model.
inline octomap::OcTree plainTree(const OccupancyMapOptions& o) {
  octomap::OcTree tree(o.resolution);
  tree.setProbHit(o.prob_hit);
  tree.setProbMiss(o.prob_miss);
  tree.setClampingThresMin(o.clamp_min);
  tree.setClampingThresMax(o.clamp_max);
  tree.setOccupancyThres(o.occupancy_threshold);
  return tree;
}

/// Plain (not discretised) insertPointCloud of the full float cloud.
inline void plainInsert(octomap::OcTree& tree, const std::vector<Vec3>& points, const Vec3& o, double r_max) {
  octomap::Pointcloud cloud;
  for (const Vec3& p : points) cloud.push_back(float(p.x()), float(p.y()), float(p.z()));
  tree.insertPointCloud(cloud, octomap::point3d(float(o.x()), float(o.y()), float(o.z())), r_max,
                        false, false);
}

/// State of voxel v in the reference tree, by the map's threshold.
inline Occupancy plainOccupancy(const octomap::OcTree& tree, const VoxelIndex& v) {
  const octomap::OcTreeNode* n = tree.search(octomap::OcTreeKey(
      octomap::key_type(v.x() + 32768), octomap::key_type(v.y() + 32768), octomap::key_type(v.z() + 32768)));
  if (n == nullptr) return Occupancy::Unknown;
  return tree.isNodeOccupied(n) ? Occupancy::Occupied : Occupancy::Free;
}

}  // namespace real::test
