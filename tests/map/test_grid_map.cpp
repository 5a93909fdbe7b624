#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>

#include <real/map/grid_map.hpp>

using real::Occupancy;
using real::Vec3;
using real::VoxelIndex;

namespace {
real::GridMap freeRoom() {
  real::GridMap map(real::Aabb{Vec3(0, 0, 0), Vec3(6, 6, 3)}, 0.3);
  map.fill(Occupancy::Free);
  return map;
}
}  // namespace

TEST_CASE("GridMap uses OctoMap's voxel layout and V by voxel centre", "[map]") {
  const real::GridMap map(real::Aabb{Vec3(0, 0, 0), Vec3(24, 28, 2.75)}, 0.3);
  CHECK(map.dims() == VoxelIndex(80, 93, 9));  // 28 / 0.3 = 93.3; centre 2.55 in, 2.85 out
  CHECK(map.voxelOf(Vec3(0.29, 0.31, -0.01)) == VoxelIndex(0, 1, -1));
  CHECK(map.centerOf(VoxelIndex(2, 0, 1)).isApprox(Vec3(0.75, 0.15, 0.45)));
  CHECK(map.occupancy(VoxelIndex(0, 0, 0)) == Occupancy::Unknown);
  CHECK(map.occupancy(VoxelIndex(-1, 0, 0)) == Occupancy::Unknown);  // outside V
}

TEST_CASE("GridMap ignores writes outside V", "[map]") {
  real::GridMap map(real::Aabb{Vec3(0, 0, 0), Vec3(3, 3, 3)}, 0.3);
  map.set(VoxelIndex(-1, 0, 0), Occupancy::Free);
  map.set(VoxelIndex(10, 0, 0), Occupancy::Free);
  CHECK(map.occupancy(VoxelIndex(-1, 0, 0)) == Occupancy::Unknown);
  CHECK(map.occupancy(VoxelIndex(10, 0, 0)) == Occupancy::Unknown);
  map.set(VoxelIndex(9, 9, 9), Occupancy::Occupied);
  CHECK(map.occupancy(VoxelIndex(9, 9, 9)) == Occupancy::Occupied);
}

TEST_CASE("GridMap rejects bad construction with a message naming the field", "[map]") {
  REQUIRE_THROWS_WITH(real::GridMap(real::Aabb{Vec3(0, 0, 0), Vec3(1, 1, 1)}, 0.0),
                      Catch::Contains("GridMap resolution must be > 0, got 0"));
  REQUIRE_THROWS_WITH(real::GridMap(real::Aabb{Vec3(0, 0, 0), Vec3(1, 0, 1)}, 0.3),
                      Catch::Contains("GridMap bounds.max must exceed .min"));
}

TEST_CASE("Sphere clearance flips exactly at the voxel's distance", "[map]") {
  real::GridMap map = freeRoom();
  map.set(VoxelIndex(10, 10, 5), Occupancy::Occupied);  // cube [3.0, 3.3] x [3.0, 3.3] x [1.5, 1.8]
  CHECK(map.isSphereFree(Vec3(2.59, 3.1, 1.6), 0.4));   // 0.41 m from the cube face
  CHECK_FALSE(map.isSphereFree(Vec3(2.61, 3.1, 1.6), 0.4));  // 0.39 m
  // Diagonal: corner (3, 3, 1.5), offset (-0.3, -0.3, 0) -> 0.424 m
  CHECK(map.isSphereFree(Vec3(2.7, 2.7, 1.5), 0.42));
  CHECK_FALSE(map.isSphereFree(Vec3(2.7, 2.7, 1.5), 0.43));
  // Unknown is never free.
  map.set(VoxelIndex(10, 10, 5), Occupancy::Unknown);
  CHECK_FALSE(map.isSphereFree(Vec3(2.61, 3.1, 1.6), 0.4));
}

TEST_CASE("Capsule clearance matches dense sampling of the segment", "[map]") {
  real::GridMap map = freeRoom();
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> vx(2, 17), vz(2, 7);
  for (int i = 0; i < 12; ++i) map.set(VoxelIndex(vx(rng), vx(rng), vz(rng)), Occupancy::Occupied);
  std::uniform_real_distribution<double> u(0.8, 5.2), uz(0.8, 2.2);
  int blocked = 0;
  for (int trial = 0; trial < 150; ++trial) {
    const Vec3 a(u(rng), u(rng), uz(rng)), b(u(rng), u(rng), uz(rng));
    // Independent check: spheres every 1 mm along the segment (a capsule is their union; a
    // 1 mm step can only miss a voxel whose distance lies within 1e-3 of the radius).
    const int n = static_cast<int>((b - a).norm() / 1e-3) + 1;
    bool dense = true;
    for (int k = 0; k <= n && dense; ++k) dense = map.isSphereFree(a + (b - a) * k / n, 0.4);
    const bool near_threshold = map.isCapsuleFree(a, b, 0.4 + 1e-3) != map.isCapsuleFree(a, b, 0.4 - 1e-3);
    if (!near_threshold) CHECK(map.isCapsuleFree(a, b, 0.4) == dense);
    blocked += dense ? 0 : 1;
  }
  CHECK(blocked > 10);  // the trial set exercises both outcomes
  CHECK(blocked < 140);
}

TEST_CASE("Segment-to-box distance agrees with dense sampling", "[map]") {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  const Vec3 lo(0, 0, 0), hi(0.3, 0.3, 0.3);
  for (int i = 0; i < 200; ++i) {
    const Vec3 a(u(rng), u(rng), u(rng)), b(u(rng), u(rng), u(rng));
    double dense = 1e9;
    for (int k = 0; k <= 20000; ++k) {
      dense = std::min(dense, real::detail::distancePointBox(a + (b - a) * (k / 20000.0), lo, hi));
    }
    // Sampling at 1/20000 of <= 7 m overestimates the minimum by at most ~2e-4 m.
    CHECK(real::detail::distanceSegmentBox(a, b, lo, hi) <= dense + 1e-12);
    CHECK(real::detail::distanceSegmentBox(a, b, lo, hi) == Approx(dense).margin(3e-4));
  }
}

TEST_CASE("unknownWithin counts the Unknown voxels of V whose centre lies in the ball", "[map][grid]") {
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  real::GridMap map(real::Aabb{real::Vec3(0, 0, 0), real::Vec3(6, 5, 3)}, 0.3);
  map.fill(real::Occupancy::Free);
  for (int k = 0; k < 25; ++k) {
    const real::Vec3 lo(5.5 * u(rng), 4.5 * u(rng), 2.5 * u(rng));
    map.setBox(real::Aabb{lo, lo + real::Vec3(0.3 + u(rng), 0.3 + u(rng), 0.3 + u(rng))},
               k % 3 == 0 ? real::Occupancy::Occupied : real::Occupancy::Unknown);
  }
  for (int trial = 0; trial < 200; ++trial) {
    // Centres inside and just outside V: voxels outside V are never counted.
    const real::Vec3 c(-0.5 + 7 * u(rng), -0.5 + 6 * u(rng), -0.5 + 4 * u(rng));
    const double radius = 0.1 + 1.9 * u(rng);
    int expected = 0;  // every voxel of V, brute force
    for (int x = 0; x < 20; ++x)
      for (int y = 0; y < 17; ++y)
        for (int z = 0; z < 10; ++z) {
          const real::VoxelIndex v(x, y, z);
          if (!map.inBounds(v) || (map.centerOf(v) - c).norm() > radius) continue;
          expected += map.occupancy(v) == real::Occupancy::Unknown;
        }
    CAPTURE(trial, c.transpose(), radius);
    REQUIRE(map.unknownWithin(c, radius) == expected);
    REQUIRE(map.unknownWithin(c, radius, 3) == std::min(expected, 3));  // stops at the limit
  }
  REQUIRE_THROWS_WITH(map.unknownWithin(real::Vec3(1, 1, 1), std::nan("")),
                      Catch::Contains("MapView::unknownWithin radius must be finite and >= 0, got nan"));
  REQUIRE_THROWS_WITH(map.unknownWithin(real::Vec3(1, std::nan(""), 1), 1.0),
                      Catch::Contains("MapView::unknownWithin c_W must be finite"));
}
