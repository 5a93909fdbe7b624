#pragma once
// The numeric ranges of the integration (private to the map). OctoMap's keys: a coordinate c is
// voxel key floor(c / res), kept in 16 bits around 32768, so everything the map computes a key
// for must stay inside +-32000 voxels (int arithmetic on keys of coordinates beyond it is
// undefined behaviour, and such a key names no voxel of any octree). And float's: rays are
// traced in float, as OctoMap traces them.

#include <cmath>
#include <string>

#include "real/core/error.hpp"
#include "real/core/types.hpp"

namespace real::detail {

/// OctoMap keys are 16 bit around 32768: coordinates must stay inside +-32767 voxels.
constexpr double kMaxKeyMagnitude = 32000.0;

/// Throws real::Error naming `what` unless every point within `reach` of `c_W` has a key:
/// (max |c_W| + reach) / resolution < kMaxKeyMagnitude.
inline void requireInKeyRange(const Vec3& c_W, double reach, double resolution, const std::string& what) {
  const double extent = c_W.cwiseAbs().maxCoeff() + reach;
  if (!(extent / resolution < kMaxKeyMagnitude)) {
    throw Error(what + " " + toString(c_W) + " is beyond the map's key range: |coordinate| + " + toString(reach) +
                " m must stay below " + toString(kMaxKeyMagnitude * resolution) + " m at resolution " +
                toString(resolution) + " m");
  }
}

/// p_W as the float point the integration computes with or, when a coordinate is beyond float's
/// range (the float would be infinite and the ray's direction NaN, which sent the traversal on
/// an endless walk), the point 2 r_max from o_W in the same direction, which is integrated as
/// the same truncated free ray of length r_max.
inline void toFloatPoint(const Vec3& p_W, const Vec3& o_W, double r_max, float out[3]) {
  for (int a = 0; a < 3; ++a) out[a] = float(p_W[a]);
  if (std::isfinite(out[0]) && std::isfinite(out[1]) && std::isfinite(out[2])) return;
  const Vec3 e = o_W + (p_W - o_W).stableNormalized() * (2.0 * r_max);
  for (int a = 0; a < 3; ++a) out[a] = float(e[a]);
}

}  // namespace real::detail
