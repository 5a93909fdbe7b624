#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <unordered_map>
#include <vector>

#include <Eigen/Geometry>

#include "real/core/types.hpp"
#include "real/map/occupancy_map.hpp"

namespace real {

/// Where the host's estimator now puts a body pose T_WB it reported at host time `time`
/// (before its latest correction), e.g. moved rigidly with the keyframe taken just before
/// `time`. Explorer::correctPoses uses it to carry the map along (MapReanchorOptions).
using PastPoseCorrection = std::function<Eigen::Isometry3d(double time, const Eigen::Isometry3d& T_WB)>;

/// When the map follows an estimator's pose corrections (an extension beyond the paper, whose
/// map keeps every frame where it was first integrated; see docs/architecture.md, "Map
/// re-anchoring").
struct MapReanchorOptions {
  /// Re-fuse the map when the host corrects poses and says how (Explorer::correctPoses with a
  /// PastPoseCorrection). Off = the map keeps every frame at the pose it was integrated at, as
  /// in the paper: after a loop closure the vehicle's corrected pose and the uncorrected map
  /// then disagree by the correction, which is how a built-in-maze run collided just after two
  /// closures. On by default since the graph follows the flown path (docs/architecture.md,
  /// "Map re-anchoring"); a host that never passes a PastPoseCorrection gets the paper's map.
  bool enabled = true;
  /// [m] a new map anchor once the body is this far from the current one (the simulator's
  /// keyframe distance: frames under one anchor move together).
  double anchor_spacing = 1.0;
  /// [rad] ... or has turned this much from it (the simulator's keyframe yaw, 20 deg).
  double anchor_yaw = 0.35;
  /// [m] a correction is applied to the map only when it moves some recorded voxel by at least
  /// this much; smaller ones are kept (not lost) and applied with the next larger one. A third
  /// of the default 0.3 m voxel: a smaller shift changes almost no voxel's label.
  double min_shift = 0.1;
  /// [m] within a re-fuse, a stretch of frames is placed anew only when its anchor moved one of
  /// its voxels by at least this much since it was last placed; the others stay where they are
  /// (their smaller motion kept, applied once it reaches this), so a re-fuse costs what moved,
  /// not the whole map (docs/architecture.md, "Map re-anchoring"). 0: every stretch follows its
  /// anchor exactly, the map a whole re-fuse gives. A tenth of the default voxel: after a
  /// re-fuse no stretch of frames is farther than that from where its anchor puts it.
  double submap_min_shift = 0.03;

  /// Throws real::Error naming the field and its value.
  void validate() const;
};

}  // namespace real
