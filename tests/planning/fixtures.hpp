#pragma once
// Maps and graphs shared by the planning tests.

#include <random>
#include <vector>

#include <real/map/grid_map.hpp>
#include <real/planning/pose_graph.hpp>

namespace real_test {

/// Free space everywhere inside V, exactly: V is convex, so a capsule (or ball) of radius r is
/// free iff every voxel it touches has its centre in V. Checked by the reference voxel scan of
/// MapView on small scenes; here the answer is closed-form so random graphs of hundreds of
/// nodes build in milliseconds. A test-only backend: the graph code under test only sees
/// MapView.
class OpenSpace final : public real::MapView {
 public:
  explicit OpenSpace(const real::Aabb& bounds) : bounds_(bounds) {}
  double resolution() const override { return 0.3; }
  const real::Aabb& bounds() const override { return bounds_; }
  real::Occupancy occupancy(const real::VoxelIndex& v) const override {
    return inBounds(v) ? real::Occupancy::Free : real::Occupancy::Unknown;
  }
  /// Conservative closed form: both end balls (grown by one voxel diagonal) inside V.
  bool isCapsuleFree(const real::Vec3& a, const real::Vec3& b, double r) const override {
    const double m = r + resolution() * 1.7320508075688772;
    const auto inside = [&](const real::Vec3& p) {
      return (p.array() - m >= bounds_.min.array()).all() &&
             (p.array() + m <= bounds_.max.array()).all();
    };
    return inside(a) && inside(b);
  }
  bool isSphereFree(const real::Vec3& c, double r) const override { return isCapsuleFree(c, c, r); }

 private:
  real::Aabb bounds_;
};

/// Reference clearance by brute force, independent of any backend's fast query: every voxel
/// whose closed cube lies within `radius` of p_W is known Free (Occupied and Unknown both fail).
inline bool denseBallFree(const real::MapView& map, const real::Vec3& p_W, double radius) {
  const double res = map.resolution();
  const real::VoxelIndex lo = map.voxelOf(p_W.array() - radius), hi = map.voxelOf(p_W.array() + radius);
  for (int x = lo.x(); x <= hi.x(); ++x)
    for (int y = lo.y(); y <= hi.y(); ++y)
      for (int z = lo.z(); z <= hi.z(); ++z) {
        const real::VoxelIndex v(x, y, z);
        const real::Vec3 cmin = v.cast<double>() * res;
        const real::Vec3 cmax = cmin.array() + res;
        if (real::detail::distancePointBox(p_W, cmin, cmax) <= radius &&
            map.occupancy(v) != real::Occupancy::Free) {
          return false;
        }
      }
  return true;
}

/// Uniform random points in the box [lo, hi].
inline std::vector<real::Vec3> randomPoints(std::mt19937& rng, std::size_t n, const real::Vec3& lo,
                                            const real::Vec3& hi) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<real::Vec3> out;
  for (std::size_t i = 0; i < n; ++i) {
    out.emplace_back(lo.x() + u(rng) * (hi.x() - lo.x()), lo.y() + u(rng) * (hi.y() - lo.y()),
                     lo.z() + u(rng) * (hi.z() - lo.z()));
  }
  return out;
}

/// A free 22 x 4 x 2.4 m corridor with nodes every metre along its axis, x = 1 ... 21 (node
/// index x - 1), for the global planner's tests.
struct Corridor {
  real::GridMap map{real::Aabb{real::Vec3(0, 0, 0), real::Vec3(22, 4, 2.4)}, 0.3};
  real::PoseGraph graph;
  Corridor() {
    map.fill(real::Occupancy::Free);
    for (int x = 1; x <= 21; ++x) graph.addNode(map, real::Vec3(x, 2, 1.2), 0.0, x);
  }
};

/// A state at rest at p_W, yaw 0, time 0.
inline real::FlatState at(const real::Vec3& p_W) {
  real::FlatState s;
  s.p_W = p_W;
  return s;
}

}  // namespace real_test
