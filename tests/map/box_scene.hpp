#pragma once
// Synthetic depth frames for the map tests and benchmarks: a scene of axis-aligned boxes
// ray-cast exactly (slab test), so the true surface of every pixel is known.

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <real/map/depth_image.hpp>

namespace real::test {

/// Depth along the optical axis of the first box surface each pixel's ray meets (NaN if none).
inline DepthImage renderBoxes(const std::vector<Aabb>& boxes, const PinholeCamera& camera,
                              const Eigen::Isometry3d& T_WC) {
  DepthImage image(camera.width, camera.height);
  const Vec3 o = T_WC.translation();
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      // camera.ray has z = 1 in C, so the ray parameter t is the depth along the optical axis.
      const Vec3 d = T_WC.linear() * camera.ray(u, v);
      double best = std::numeric_limits<double>::infinity();
      for (const Aabb& b : boxes) {
        double t0 = 0.0, t1 = best;
        for (int a = 0; a < 3 && t0 <= t1; ++a) {
          if (d[a] == 0.0) {
            if (o[a] < b.min[a] || o[a] > b.max[a]) t0 = t1 + 1.0;
            continue;
          }
          double ta = (b.min[a] - o[a]) / d[a], tb = (b.max[a] - o[a]) / d[a];
          if (ta > tb) std::swap(ta, tb);
          t0 = std::max(t0, ta);
          t1 = std::min(t1, tb);
        }
        if (t0 <= t1 && t0 > 0.0) best = t0;
      }
      if (std::isfinite(best)) image.at(u, v) = static_cast<float>(best);
    }
  }
  return image;
}

/// A room [0, 12] x [0, 10] x [0, 3] m: floor, ceiling, four walls and `n_obstacles` random
/// boxes standing on the floor. Fixed by `seed`.
inline std::vector<Aabb> roomScene(unsigned seed, int n_obstacles) {
  std::vector<Aabb> boxes = {
      {Vec3(-0.5, -0.5, -0.5), Vec3(12.5, 10.5, 0.0)},   // floor
      {Vec3(-0.5, -0.5, 3.0), Vec3(12.5, 10.5, 3.5)},    // ceiling
      {Vec3(-0.5, -0.5, 0.0), Vec3(0.0, 10.5, 3.0)},     // walls
      {Vec3(12.0, -0.5, 0.0), Vec3(12.5, 10.5, 3.0)},
      {Vec3(-0.5, -0.5, 0.0), Vec3(12.5, 0.0, 3.0)},
      {Vec3(-0.5, 10.0, 0.0), Vec3(12.5, 10.5, 3.0)}};
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> x(1.0, 11.0), y(1.0, 9.0), s(0.3, 1.5), h(0.5, 2.5);
  for (int i = 0; i < n_obstacles; ++i) {
    // One draw per statement: the order of a call's arguments is unspecified (GCC draws them
    // right to left, clang left to right), and the scene must be the same with every compiler.
    // This is the order GCC used, so the scenes are the ones the tests' bounds and the
    // benchmarks' figures (docs/performance.md) were measured on.
    const double cy = y(rng), cx = x(rng);
    const double hy = s(rng) * 0.5, hx = s(rng) * 0.5;
    const Vec3 c(cx, cy, 0.0);
    const Vec3 half(hx, hy, 0.0);
    boxes.push_back({c - half, c + half + Vec3(0, 0, h(rng))});
  }
  return boxes;
}

/// Camera pose i of n along the benchmarks' loop through roomScene's room: a 3.5 x 2.8 m ellipse
/// around the centre at 1.2 to 1.6 m height, looking ahead and swinging 40 deg to either side.
inline Eigen::Isometry3d roomLoopPose(int i, int n) {
  const double a = 2.0 * M_PI * i / n;
  const Vec3 p(6.0 + 3.5 * std::cos(a), 5.0 + 2.8 * std::sin(a), 1.4 + 0.2 * std::sin(3 * a));
  const double yaw = a + M_PI / 2 + 0.7 * std::sin(5 * a);
  return cameraPoseFromBody(p, yaw, 0.1 * std::sin(2 * a));
}

}  // namespace real::test
