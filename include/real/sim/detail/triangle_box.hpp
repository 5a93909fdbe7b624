#pragma once

#include <algorithm>
#include <array>
#include <cmath>

#include <Eigen/Core>

#include "real/core/types.hpp"

namespace real::sim::detail {

/// How a closed triangle meets an axis-aligned box.
enum class TriangleBoxOverlap {
  None,      ///< disjoint from the closed box
  Touch,     ///< meets the closed box but not its open interior
  Interior   ///< passes through the open interior
};

/// Exact triangle / box overlap by the separating-axis theorem (Akenine-Moeller's 13 axes: the
/// box's three normals, the triangle's normal and the nine edge cross products). Two convex
/// polytopes are disjoint iff one of these axes separates their projections strictly; the open
/// box misses the triangle iff one separates them weakly (touching projections). Exactly zero
/// axes (an edge parallel to a box axis, a degenerate triangle) are skipped.
inline TriangleBoxOverlap triangleBoxOverlap(const Vec3& a, const Vec3& b, const Vec3& c,
                                             const Vec3& center, const Vec3& half) {
  const std::array<Vec3, 3> v{a - center, b - center, c - center};
  const std::array<Vec3, 3> edge{v[1] - v[0], v[2] - v[1], v[0] - v[2]};
  bool touching = false;
  const auto test = [&](const Vec3& axis) {  // false when this axis separates strictly
    if (axis.squaredNorm() == 0.0) return true;
    const double p0 = axis.dot(v[0]), p1 = axis.dot(v[1]), p2 = axis.dot(v[2]);
    const double lo = std::min({p0, p1, p2}), hi = std::max({p0, p1, p2});
    const double r = half.dot(axis.cwiseAbs());
    if (lo > r || hi < -r) return false;
    if (lo == r || hi == -r) touching = true;
    return true;
  };
  for (int i = 0; i < 3; ++i) {
    if (!test(Vec3::Unit(i))) return TriangleBoxOverlap::None;
  }
  if (!test(edge[0].cross(edge[1]))) return TriangleBoxOverlap::None;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      if (!test(Vec3::Unit(i).cross(edge[j]))) return TriangleBoxOverlap::None;
    }
  }
  return touching ? TriangleBoxOverlap::Touch : TriangleBoxOverlap::Interior;
}

}  // namespace real::sim::detail
