#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include <Eigen/Core>

#include "real/core/types.hpp"

namespace real {

/// What the map knows about one voxel. Unknown is never free.
enum class Occupancy : std::uint8_t { Unknown = 0, Free = 1, Occupied = 2 };

/// The value's name, e.g. "unknown" (static storage).
inline const char* toString(Occupancy value) {
  switch (value) {
    case Occupancy::Unknown: return "unknown";
    case Occupancy::Free: return "free";
    case Occupancy::Occupied: return "occupied";
  }
  return "unknown";
}

/// Integer voxel coordinates. Voxel i covers [i * res, (i + 1) * res) on each axis, so its
/// centre is (i + 0.5) * res: the same cells as OctoMap's keys (key = i + 32768).
using VoxelIndex = Eigen::Vector3i;

namespace detail {

/// Euclidean distance from point p to the closed box [lo, hi].
inline double distancePointBox(const Vec3& p, const Vec3& lo, const Vec3& hi) {
  const Vec3 d = (lo - p).cwiseMax(p - hi).cwiseMax(Vec3::Zero());
  return d.norm();
}

/// Squared gap between c and [lo, lo + res] along one axis (0 inside).
inline double squaredAxisGap(double c, double lo, double res) {
  const double hi = lo + res;
  const double g = c < lo ? lo - c : (c > hi ? c - hi : 0.0);
  return g * g;
}

/// THE rule for "the ball (c, r) touches voxel v" shared by every sphere query and by
/// OccupancyMap::setFreeSphere: the squared distance from c to v's closed cube, summed per axis
/// as (gy^2 + gz^2) + gx^2, is <= r^2. Written once so that all callers round identically: a
/// voxel at distance exactly r is touched by all of them (sqrt-based distances can round either
/// way there).
inline bool ballTouchesVoxel(const Vec3& c, double radius, const Eigen::Vector3i& v, double res) {
  const double gyz = squaredAxisGap(c.y(), v.y() * res, res) + squaredAxisGap(c.z(), v.z() * res, res);
  return gyz + squaredAxisGap(c.x(), v.x() * res, res) <= radius * radius;
}

/// The box of voxels [lo, hi] holding every voxel ballTouchesVoxel accepts: floor((c -+ r) / res)
/// per axis, widened by one where the neighbouring voxel's own gap is within r after rounding
/// (c + r can round below a face the gap reaches exactly).
inline void ballVoxelRange(const Vec3& c, double radius, double res, Eigen::Vector3i& lo, Eigen::Vector3i& hi) {
  const double r2 = radius * radius;
  for (int a = 0; a < 3; ++a) {
    lo[a] = static_cast<int>(std::floor((c[a] - radius) / res));
    hi[a] = static_cast<int>(std::floor((c[a] + radius) / res));
    if (squaredAxisGap(c[a], (lo[a] - 1) * res, res) <= r2) --lo[a];
    if (squaredAxisGap(c[a], (hi[a] + 1) * res, res) <= r2) ++hi[a];
  }
}

/// Euclidean distance from the segment [a, b] to the closed box [lo, hi]. The distance along
/// the segment is convex in the segment parameter, so a golden-section search converges to it;
/// 80 iterations shrink the bracket by 0.618^80 ~ 1e-17, below double resolution of t.
inline double distanceSegmentBox(const Vec3& a, const Vec3& b, const Vec3& lo, const Vec3& hi) {
  const auto f = [&](double t) { return distancePointBox(a + t * (b - a), lo, hi); };
  constexpr double kInvPhi = 0.6180339887498949;
  double l = 0.0, r = 1.0;
  double m1 = r - kInvPhi * (r - l), m2 = l + kInvPhi * (r - l);
  double f1 = f(m1), f2 = f(m2);
  for (int it = 0; it < 80; ++it) {
    if (f1 < f2) {
      r = m2; m2 = m1; f2 = f1; m1 = r - kInvPhi * (r - l); f1 = f(m1);
    } else {
      l = m1; m1 = m2; f1 = f2; m2 = l + kInvPhi * (r - l); f2 = f(m2);
    }
  }
  return std::min({f(0.0), f(1.0), f1, f2});
}

}  // namespace detail

/// The small map interface every planner works against (see ../shared/STYLE.md): "free,
/// occupied or unknown?" and "is this sphere / capsule clear?". The production backend is the
/// OctoMap-based map; GridMap (grid_map.hpp) is a dense in-memory grid for exact unit tests.
///
/// Conventions shared by every backend:
///  - a voxel belongs to the exploration volume V when its centre lies in bounds();
///    voxels outside V read as Unknown and are never written;
///  - a voxel is *touched* by a ball or capsule of radius r when its closed cube is at
///    distance <= r from the centre point or the axis segment (for a ball: squared distance
///    <= r^2 exactly as detail::ballTouchesVoxel sums it, so distance exactly r is touched);
///  - a ball or capsule is *free* when every voxel it touches is known Free (inside V).
class MapView {
 public:
  virtual ~MapView() = default;

  /// [m] voxel edge length.
  virtual double resolution() const = 0;
  /// The exploration volume V.
  virtual const Aabb& bounds() const = 0;
  /// State of one voxel; Unknown outside V.
  virtual Occupancy occupancy(const VoxelIndex& v) const = 0;

  /// Is the closed ball of `radius` [m] around c_W free? The default visits every touched voxel.
  virtual bool isSphereFree(const Vec3& c_W, double radius) const {
    return allTouchedFree(c_W, c_W, radius);
  }
  /// Is the capsule of `radius` [m] around the segment a_W -> b_W free? Default: every voxel.
  virtual bool isCapsuleFree(const Vec3& a_W, const Vec3& b_W, double radius) const {
    return allTouchedFree(a_W, b_W, radius);
  }

  Occupancy occupancyAt(const Vec3& p_W) const { return occupancy(voxelOf(p_W)); }

  VoxelIndex voxelOf(const Vec3& p_W) const {
    return (p_W / resolution()).array().floor().cast<int>().matrix();
  }
  Vec3 centerOf(const VoxelIndex& v) const {
    return (v.cast<double>().array() + 0.5).matrix() * resolution();
  }
  bool inBounds(const VoxelIndex& v) const { return bounds().contains(centerOf(v)); }

  /// How many voxels of V with their centre within `radius` [m] of c_W are Unknown, counted up
  /// to `limit` (the scan stops there). A measure of the unknown space next to a frontier.
  /// Throws real::Error for a non-finite centre or a radius that is not finite and >= 0.
  int unknownWithin(const Vec3& c_W, double radius, int limit = std::numeric_limits<int>::max()) const {
    detail::requireFinite(c_W, "MapView::unknownWithin c_W");
    detail::require(std::isfinite(radius) && radius >= 0.0,
                    "MapView::unknownWithin radius must be finite and >= 0, got " + detail::toString(radius));
    const VoxelIndex lo = voxelOf(c_W.array() - radius).cwiseMax(minVoxel());
    const VoxelIndex hi = voxelOf(c_W.array() + radius).cwiseMin(maxVoxel());
    int count = 0;
    for (int x = lo.x(); x <= hi.x(); ++x)
      for (int y = lo.y(); y <= hi.y(); ++y)
        for (int z = lo.z(); z <= hi.z(); ++z) {
          const VoxelIndex v(x, y, z);
          if ((centerOf(v) - c_W).squaredNorm() > radius * radius) continue;
          if (occupancy(v) == Occupancy::Unknown && ++count >= limit) return count;
        }
    return count;
  }

  /// Lowest and highest voxel index whose centre is inside V.
  VoxelIndex minVoxel() const {
    return ((bounds().min / resolution()).array() - 0.5).ceil().cast<int>().matrix();
  }
  VoxelIndex maxVoxel() const {
    return ((bounds().max / resolution()).array() - 0.5).floor().cast<int>().matrix();
  }

 protected:
  /// Reference check: every voxel whose cube is within `radius` of segment [a, b] is Free.
  bool allTouchedFree(const Vec3& a_W, const Vec3& b_W, double radius) const {
    const double res = resolution();
    const Vec3 lo = a_W.cwiseMin(b_W).array() - radius;
    const Vec3 hi = a_W.cwiseMax(b_W).array() + radius;
    VoxelIndex vlo = voxelOf(lo), vhi = voxelOf(hi);
    const bool point = (a_W - b_W).squaredNorm() == 0.0;
    if (point) detail::ballVoxelRange(a_W, radius, res, vlo, vhi);
    for (int x = vlo.x(); x <= vhi.x(); ++x) {
      for (int y = vlo.y(); y <= vhi.y(); ++y) {
        for (int z = vlo.z(); z <= vhi.z(); ++z) {
          const VoxelIndex v(x, y, z);
          const Vec3 cmin = v.cast<double>() * res;
          const Vec3 cmax = cmin.array() + res;
          const bool touched = point ? detail::ballTouchesVoxel(a_W, radius, v, res)
                                     : detail::distanceSegmentBox(a_W, b_W, cmin, cmax) <= radius;
          if (touched && occupancy(v) != Occupancy::Free) return false;
        }
      }
    }
    return true;
  }
};

}  // namespace real
