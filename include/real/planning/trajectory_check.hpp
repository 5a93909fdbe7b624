#pragma once

#include "real/map/map_view.hpp"
#include "real/trajectory/trajectory.hpp"

namespace real {

/// The one safety test every trajectory passes before the library hands it out: a ball of
/// radius `radius + gap / 2` at sample points at most `gap` apart along the whole curve is
/// free (MapView::isSphereFree). Every point of the curve lies within gap / 2 of a sample
/// (up to the arc-versus-chord excess bounded in PathSamples), so the tube of `radius` around
/// the curve touches only voxels that some checked ball touches: nothing can be missed.
/// Returns false on the first blocked sample, and for an empty trajectory.
inline bool isTrajectoryClear(const MapView& map, const Trajectory& trajectory, double radius,
                              double spacing = 0.1) {
  if (trajectory.empty()) return false;
  const PathSamples samples = trajectory.samplePoints(spacing);
  // 1 % and 1 mm of margin cover the arc-versus-chord excess and rounding.
  const double r = radius + 0.505 * samples.max_gap + 1e-3;
  for (const Vec3& p_W : samples.points_W) {
    if (!map.isSphereFree(p_W, r)) return false;
  }
  return true;
}

}  // namespace real
