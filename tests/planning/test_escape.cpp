#include <catch2/catch.hpp>

#include <algorithm>
#include <limits>
#include <random>

#include <real/map/grid_map.hpp>
#include <real/planning/escape.hpp>

using real::Occupancy;
using real::Vec3;
using real::VoxelIndex;

namespace {

/// Brute-force reference: distance from p to the nearest non-free voxel of the whole grid and
/// the layer of Unknown voxels just outside it, capped at `limit`.
double bruteClearance(const real::GridMap& map, const Vec3& p, double limit) {
  double best = limit;
  const VoxelIndex lo = map.minVoxel() - VoxelIndex::Ones(), hi = map.maxVoxel() + VoxelIndex::Ones();
  const double res = map.resolution();
  for (int z = lo.z(); z <= hi.z(); ++z)
    for (int y = lo.y(); y <= hi.y(); ++y)
      for (int x = lo.x(); x <= hi.x(); ++x) {
        const VoxelIndex v(x, y, z);
        if (map.occupancy(v) == Occupancy::Free) continue;
        const Vec3 b = v.cast<double>() * res;
        best = std::min(best, real::detail::distancePointBox(p, b, b.array() + res));
      }
  return best;
}

real::FlatState restAt(const Vec3& p, double yaw = 0.3) {
  real::FlatState s;
  s.p_W = p;
  s.yaw = yaw;
  s.time = 5.0;
  return s;
}

/// A free 6 x 6 x 3 m room.
real::GridMap room() {
  real::GridMap map(real::Aabb{Vec3(0, 0, 0), Vec3(6, 6, 3)}, 0.3);
  map.fill(Occupancy::Free);
  return map;
}

}  // namespace

TEST_CASE("clearanceAt equals a brute-force scan of the grid", "[planning][escape]") {
  real::GridMap map = room();
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> cell(0, 19);
  for (int k = 0; k < 60; ++k) map.set(VoxelIndex(cell(rng), cell(rng), cell(rng) % 10), Occupancy::Occupied);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k < 200; ++k) {
    const Vec3 p(6 * u(rng), 6 * u(rng), 3 * u(rng));
    // Same formula on the same boxes: equal up to rounding.
    REQUIRE(real::clearanceAt(map, p, 1.0) == Approx(bruteClearance(map, p, 1.0)).margin(1e-12));
  }
}

TEST_CASE("Escape is not needed when the vehicle ball is free", "[planning][escape]") {
  const real::GridMap map = room();
  const real::EscapeResult e = real::planEscape(map, restAt(Vec3(3, 3, 1.5)), 0.4);
  REQUIRE(e.status == real::EscapeStatus::NotNeeded);
}

TEST_CASE("Escape from a voxel that became occupied inside the ball keeps the clearance",
          "[planning][escape]") {
  real::GridMap map = room();
  const Vec3 p(3.05, 3.05, 1.35);
  // Voxel (11, 10, 4) covers x 3.3..3.6: 0.25 m from p, inside the 0.4 m ball.
  map.set(VoxelIndex(11, 10, 4), Occupancy::Occupied);
  REQUIRE_FALSE(map.isSphereFree(p, 0.4));
  const real::EscapeResult e = real::planEscape(map, restAt(p), 0.4);
  REQUIRE(e.status == real::EscapeStatus::Found);
  REQUIRE(e.start_clearance == Approx(0.25).margin(1e-9));
  REQUIRE(map.isSphereFree(e.goal_W, 0.4));
  REQUIRE((e.goal_W - p).norm() <= real::EscapeOptions{}.max_distance + 1e-9);
  // Dense samples of the flown curve never come closer to a non-free voxel than the start was
  // (brute force; 1e-6 m covers the 0.1 % margin planEscape keeps below the start clearance).
  const real::Trajectory& t = e.trajectory;
  REQUIRE(t.startTime() == Approx(5.0));
  for (int k = 0; k <= 400; ++k) {
    const double time = t.startTime() + (t.endTime() - t.startTime()) * k / 400.0;
    const real::FlatState s = t.sample(time);
    REQUIRE(bruteClearance(map, s.p_W, 1.0) >= 0.999 * e.start_clearance - 1e-6);
    REQUIRE(s.yaw == Approx(0.3).margin(1e-12));  // yaw held
    REQUIRE(s.v_W.norm() <= real::EscapeOptions{}.speed + 1e-6);
  }
  REQUIRE((t.sample(t.startTime()).p_W - p).norm() < 1e-9);
  const real::FlatState end = t.sample(t.endTime());
  REQUIRE((end.p_W - e.goal_W).norm() < 1e-9);
  REQUIRE(end.v_W.norm() < 1e-9);
  // It moves away from the blocking voxel (which lies in +x).
  REQUIRE(e.goal_W.x() < p.x());
}

TEST_CASE("Escape reports NoEscape when boxed in or when the centre voxel is not free",
          "[planning][escape]") {
  SECTION("a pocket one voxel wide") {
    real::GridMap map(real::Aabb{Vec3(0, 0, 0), Vec3(6, 6, 3)}, 0.3);
    map.fill(Occupancy::Occupied);
    map.set(VoxelIndex(10, 10, 5), Occupancy::Free);
    const real::EscapeResult e = real::planEscape(map, restAt(Vec3(3.15, 3.15, 1.65)), 0.4);
    REQUIRE(e.status == real::EscapeStatus::NoEscape);
  }
  SECTION("the centre's voxel is occupied") {
    real::GridMap map = room();
    map.set(VoxelIndex(10, 10, 5), Occupancy::Occupied);
    const real::EscapeResult e = real::planEscape(map, restAt(Vec3(3.15, 3.15, 1.65)), 0.4);
    REQUIRE(e.status == real::EscapeStatus::NoEscape);
    REQUIRE(e.start_clearance == 0.0);
  }
}

TEST_CASE("Escape rejects bad input with a message naming it", "[planning][escape]") {
  const real::GridMap map = room();
  real::FlatState moving = restAt(Vec3(3, 3, 1.5));
  moving.v_W = Vec3(1, 0, 0);
  REQUIRE_THROWS_WITH(real::planEscape(map, moving, 0.4), Catch::Contains("planEscape state must be at rest"));
  REQUIRE_THROWS_WITH(real::planEscape(map, restAt(Vec3(3, 3, 1.5)), 0.0), Catch::Contains("planEscape radius"));
  real::EscapeOptions bad;
  bad.headings = 2;
  REQUIRE_THROWS_WITH(real::planEscape(map, restAt(Vec3(3, 3, 1.5)), 0.4, bad),
                      Catch::Contains("EscapeOptions.headings must be >= 4, got 2"));
  bad = {};
  bad.speed = -1.0;
  REQUIRE_THROWS_WITH(bad.validate(), Catch::Contains("EscapeOptions.speed"));
}
