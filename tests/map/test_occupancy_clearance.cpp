// OccupancyMap's stencil clearance queries against GridMap's brute force (MapView reference).
#include <random>

#include <catch2/catch.hpp>

#include <real/map/grid_map.hpp>
#include <real/map/occupancy_map.hpp>

#include "box_scene.hpp"

using namespace real;

TEST_CASE("Sphere and capsule clearance equal the brute-force check of every touched voxel",
          "[map][clearance]") {
  for (unsigned seed : {51u, 52u}) {
    const auto boxes = test::roomScene(seed, 12);
    OccupancyMapOptions opt;
    opt.bounds = Aabb{Vec3(0.05, 0.05, 0.05), Vec3(11.95, 9.95, 2.95)};
    OccupancyMap map(opt);
    const PinholeCamera cam = PinholeCamera::fromFov(M_PI / 2, 67.5 * M_PI / 180, 120, 90, 6.0);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> px(1.5, 10.5), py(1.5, 8.5), pz(0.8, 2.2), yaw(-3.1, 3.1);
    std::vector<Vec3> viewpoints;
    for (int frame = 0; frame < 10; ++frame) {
      viewpoints.emplace_back(px(rng), py(rng), pz(rng));
      const Eigen::Isometry3d T_WC = cameraPoseFromBody(viewpoints.back(), yaw(rng));
      map.insertDepthImage(test::renderBoxes(boxes, cam, T_WC), cam, T_WC);
    }
    GridMap reference(opt.bounds, opt.resolution);
    REQUIRE(reference.dims() == map.grid().dims());
    const VoxelIndex lo = map.minVoxel(), hi = map.maxVoxel();
    for (int z = lo.z(); z <= hi.z(); ++z)
      for (int y = lo.y(); y <= hi.y(); ++y)
        for (int x = lo.x(); x <= hi.x(); ++x) reference.set(VoxelIndex(x, y, z), map.occupancy(VoxelIndex(x, y, z)));

    // Centres near the viewpoints (mostly free space) and anywhere in and around V (borders,
    // outside: never free); radii from 0 (a point on a cube face touches both cubes) to 1 m.
    std::uniform_real_distribution<double> jitter(-1.5, 1.5), ax(-0.5, 12.5), ay(-0.5, 10.5), az(-0.5, 3.5),
        radius(0.0, 1.0), len(0.0, 3.0);
    std::uniform_int_distribution<std::size_t> pick(0, viewpoints.size() - 1);
    int sphere_free = 0, capsule_free = 0;
    for (int q = 0; q < 1500; ++q) {
      const Vec3 c = q % 3 == 0 ? Vec3(ax(rng), ay(rng), az(rng))
                                : Vec3(viewpoints[pick(rng)] + Vec3(jitter(rng), jitter(rng), 0.3 * jitter(rng)));
      const double r = q % 50 == 0 ? 0.0 : radius(rng);
      const bool fast = map.isSphereFree(c, r);
      REQUIRE(fast == reference.isSphereFree(c, r));
      sphere_free += fast ? 1 : 0;
      const Vec3 dir = Vec3(jitter(rng), jitter(rng), 0.2 * jitter(rng)).normalized();
      const Vec3 b = c + dir * (q % 40 == 0 ? 0.0 : len(rng));
      const bool fast_capsule = map.isCapsuleFree(c, b, r);
      REQUIRE(fast_capsule == reference.isCapsuleFree(c, b, r));
      capsule_free += fast_capsule ? 1 : 0;
    }
    // Both answers occur often enough for the comparison to mean something.
    CHECK(sphere_free > 150);
    CHECK(sphere_free < 1350);
    CHECK(capsule_free > 100);
  }
}
