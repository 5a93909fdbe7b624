#pragma once

#include "real/core/types.hpp"
#include "real/map/map_view.hpp"
#include "real/trajectory/trajectory.hpp"

namespace real {

/// Options of the escape move (recovery, not in the paper).
///
/// Every trajectory the Explorer hands out keeps the vehicle radius from occupied and unknown
/// space *in the map of that moment*. A later frame can still label a voxel inside the vehicle's
/// ball occupied (sensor noise at a wall end, or a wall seen again at a pose the odometry has
/// moved), and then no trajectory from the current position is clear: the Peacock fan is
/// blocked, the pose graph cannot join the position, and without this move the vehicle would
/// hover there for good. The escape is the one motion allowed from such a position: a straight,
/// slow move along which the vehicle never comes closer to any non-free voxel than it is now,
/// ending where the full vehicle radius is free again.
struct EscapeOptions {
  double max_distance = 1.2;  ///< [m] longest move tried (four 0.3 m voxels)
  double step = 0.15;         ///< [m] move lengths tried: step, 2 step, ... up to max_distance
  int headings = 16;          ///< [-] horizontal directions tried at each elevation
  double speed = 0.5;         ///< [m/s] peak speed of the move (rest to rest)

  /// Throws real::Error naming the first bad field.
  void validate() const;
};

enum class EscapeStatus {
  NotNeeded,  ///< the vehicle's ball is free: plan normally
  Found,      ///< `trajectory` moves to `goal_W`, where the ball is free
  NoEscape,   ///< no straight move within max_distance keeps the current clearance and ends free
};

/// The value's name, e.g. "not-needed" (static storage).
inline const char* toString(EscapeStatus value) {
  switch (value) {
    case EscapeStatus::NotNeeded: return "not-needed";
    case EscapeStatus::Found: return "found";
    case EscapeStatus::NoEscape: return "no-escape";
  }
  return "unknown";
}

struct EscapeResult {
  EscapeStatus status = EscapeStatus::NoEscape;
  Trajectory trajectory;           ///< rest to rest, yaw held (when Found)
  Vec3 goal_W = Vec3::Zero();      ///< [m] end of the move (when Found)
  double start_clearance = 0.0;    ///< [m] distance from the start to the nearest non-free voxel
  double clearance = 0.0;          ///< [m] clearance kept along the whole move (when Found)
};

/// [m] Distance from p_W to the nearest voxel that is not known Free (closed cubes; voxels
/// outside V are Unknown), or `limit` when none lies within `limit`.
double clearanceAt(const MapView& map, const Vec3& p_W, double limit);

/// The escape move from `state` (which must be at rest). Tries lengths step, 2 step, ... and,
/// at each length, every direction (`headings` horizontal ones at elevations 0 and +-45 deg, and
/// straight up and down); a move is valid when the capsule along it with the start's clearance
/// is free and the ball of `radius` at its end is free. The shortest valid move wins, ties going
/// to the end with the most clearance. Throws real::Error for invalid options, a non-finite or
/// moving state, or a radius that is not > 0.
EscapeResult planEscape(const MapView& map, const FlatState& state, double radius,
                        const EscapeOptions& options = {});

}  // namespace real
