#pragma once
// Test reference: exact clearance of a sphere against a world's Box and Plane shapes, and a
// brute-force breadth-first search over a grid of free sphere centres.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <stdexcept>
#include <vector>

#include <real/sim/world.hpp>

namespace real::sim::test {

/// Distance from p_W to the solid box or to the plane rectangle of `s` (0 inside a box).
inline double distanceToShape(const Shape& s, const Vec3& p_W) {
  const Vec3 p = s.T_WS.inverse() * p_W;
  Vec3 half = 0.5 * s.size;
  if (s.kind == Shape::Kind::Plane) {
    half.z() = 0.0;
  } else if (s.kind != Shape::Kind::Box) {
    throw std::logic_error("free_space.hpp handles Box and Plane shapes only, not " + s.name);
  }
  return (p.cwiseAbs() - half).cwiseMax(0.0).norm();
}

inline double clearance(const World& world, const Vec3& p_W) {
  double d = std::numeric_limits<double>::infinity();
  for (const Shape& s : world.shapes) d = std::min(d, distanceToShape(s, p_W));
  return d;
}

/// Sphere centres on a grid of edge `step` over `region` (cell centres), free when the sphere
/// of `radius` keeps clear of every shape, and which of them a 6-connected search reaches
/// from the cell holding `start`.
struct FreeSpaceSearch {
  Aabb region;
  double step;
  Eigen::Vector3i dims;
  std::vector<char> free, reached;

  FreeSpaceSearch(const World& world, const Aabb& region_, double step_, double radius, const Vec3& start)
      : region(region_), step(step_) {
    for (int a = 0; a < 3; ++a) dims(a) = std::max(1, static_cast<int>(std::floor(region.size()(a) / step + 1e-9)));
    free.assign(static_cast<std::size_t>(dims.prod()), 0);
    reached.assign(free.size(), 0);
    for (int i = 0; i < dims.x(); ++i)
      for (int j = 0; j < dims.y(); ++j)
        for (int k = 0; k < dims.z(); ++k) free[index(i, j, k)] = clearance(world, center(i, j, k)) > radius;
    const Eigen::Vector3i s = cellOf(start);
    REQUIRE(free[index(s.x(), s.y(), s.z())]);
    std::deque<Eigen::Vector3i> queue{s};
    reached[index(s.x(), s.y(), s.z())] = 1;
    while (!queue.empty()) {
      const Eigen::Vector3i c = queue.front();
      queue.pop_front();
      for (int a = 0; a < 3; ++a) {
        for (int sign : {-1, 1}) {
          Eigen::Vector3i n = c;
          n(a) += sign;
          if ((n.array() < 0).any() || (n.array() >= dims.array()).any()) continue;
          const std::size_t id = index(n.x(), n.y(), n.z());
          if (!free[id] || reached[id]) continue;
          reached[id] = 1;
          queue.push_back(n);
        }
      }
    }
  }

  std::size_t index(int i, int j, int k) const {
    return (static_cast<std::size_t>(k) * dims.y() + j) * dims.x() + i;
  }
  Vec3 center(int i, int j, int k) const { return region.min + step * (Vec3(i, j, k).array() + 0.5).matrix(); }
  Eigen::Vector3i cellOf(const Vec3& p) const {
    Eigen::Vector3i c;
    for (int a = 0; a < 3; ++a) c(a) = std::clamp(static_cast<int>(std::floor((p(a) - region.min(a)) / step)), 0, dims(a) - 1);
    return c;
  }
  bool reachedAt(const Vec3& p) const {
    const Eigen::Vector3i c = cellOf(p);
    return reached[index(c.x(), c.y(), c.z())] != 0;
  }
};

}  // namespace real::sim::test
