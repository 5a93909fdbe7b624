#pragma once

#include <optional>

#include "real/core/types.hpp"
#include "real/map/map_view.hpp"
#include "real/trajectory/braking.hpp"
#include "real/trajectory/refinement.hpp"
#include "real/trajectory/trajectory.hpp"

namespace real {

/// [m] The ball radius that makes point checks cover a tube: sample points whose arcs between
/// them are at most `max_gap` long leave every point of the curve within max_gap / 2 of a
/// sample, so balls of radius + max_gap / 2 at the samples cover the tube of `radius`. 1 % and
/// 1 mm of margin cover the arc-versus-chord excess and rounding.
inline double clearanceRadius(double radius, double max_gap) {
  return radius + 0.505 * max_gap + 1e-3;
}

/// The one safety test every trajectory passes before the library hands it out: a ball of
/// clearanceRadius(radius, gap) at sample points at most `gap` apart along the whole curve is
/// free (MapView::isSphereFree; unknown is never free). Every point of the curve lies within
/// gap / 2 of a sample (up to the arc-versus-chord excess bounded in PathSamples), so the tube
/// of `radius` around the curve touches only voxels that some checked ball touches: nothing can
/// be missed. Returns false on the first blocked sample, and for an empty trajectory.
inline bool isTrajectoryClear(const MapView& map, const Trajectory& trajectory, double radius,
                              double spacing = 0.1) {
  if (trajectory.empty()) return false;
  const PathSamples samples = trajectory.samplePoints(spacing);
  const double r = clearanceRadius(radius, samples.max_gap);
  for (const Vec3& p_W : samples.points_W) {
    if (!map.isSphereFree(p_W, r)) return false;
  }
  return true;
}

/// The same test as a point predicate for refineTrajectory, whose samples are at most
/// `sample_spacing` of arc apart: the ball of clearanceRadius(radius, sample_spacing) is free.
/// A refinement accepted with it is as clear as isTrajectoryClear would find it.
inline PointPredicate clearancePredicate(const MapView& map, double radius, double sample_spacing) {
  const double r = clearanceRadius(radius, sample_spacing);
  return [&map, r](const Vec3& p_W) { return map.isSphereFree(p_W, r); };
}

/// A stop from `start` that is clear: a hover when `start` is at rest (isAtRest), else the
/// brake of planBraking within `max_distance` [m] when isTrajectoryClear (by `radius` at
/// samples `spacing` apart) holds for it; nullopt when no such stop exists.
inline std::optional<Trajectory> clearBrake(const MapView& map, const FlatState& start, double max_distance,
                                            double radius, double spacing, const BrakingOptions& braking) {
  if (isAtRest(start)) return Trajectory::hover(start.p_W, start.yaw, start.time);
  const BrakingResult b = planBraking(start, max_distance, braking);
  if (b.status != BrakingStatus::Found) return std::nullopt;
  if (!isTrajectoryClear(map, b.trajectory, radius, spacing)) return std::nullopt;
  return b.trajectory;
}

}  // namespace real
