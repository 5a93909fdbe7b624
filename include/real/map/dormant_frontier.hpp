#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

#include "real/map/depth_image.hpp"
#include "real/map/detail/voxel_grid.hpp"
#include "real/map/frontier.hpp"
#include "real/map/occupancy_map.hpp"

namespace real {

/// Options of the dormant-frontier test (beyond the paper; docs/architecture.md "Dormant
/// frontier").
struct DormantFrontierOptions {
  bool enabled = true;
  /// [frames] an unknown voxel is held unobservable after this many frames that each measured a
  /// surface directly in front of it (in one of its face neighbours).
  int blocked_views = 5;
  /// [m] only unknown voxels whose centre is this near the camera count: well inside the
  /// sensor range, where a pixel's footprint is a small part of a voxel (4 m of r_max = 6 m).
  double max_distance = 4.0;

  /// Throws real::Error naming the field and value.
  void validate() const;
};

}  // namespace real
