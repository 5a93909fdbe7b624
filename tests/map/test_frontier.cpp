// Frontier (eq. 1): incremental F_map and F_new against a brute-force scan.
#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <tuple>

#include <catch2/catch.hpp>

#include <real/map/frontier.hpp>
#include <real/map/grid_map.hpp>
#include <real/map/occupancy_map.hpp>

#include "box_scene.hpp"
#include "voxel_sets.hpp"

using namespace real;

namespace {

using Key = real_test::VoxelKey;
using real_test::asSet;
std::set<Key> minus(const std::set<Key>& a, const std::set<Key>& b) {
  std::set<Key> out;
  std::set_difference(a.begin(), a.end(), b.begin(), b.end(), std::inserter(out, out.begin()));
  return out;
}

/// After an update: F_map equals the brute-force scan, F_new is exactly what was added and
/// `removed` exactly what left, each listed once.
void requireConsistent(const Frontier& f, const FrontierUpdate& u, const std::set<Key>& before) {
  const std::set<Key> after = asSet(bruteForceFrontier(f.map()));
  REQUIRE(asSet(f.cells()) == after);
  REQUIRE(f.size() == after.size());
  REQUIRE(asSet(u.F_new) == minus(after, before));
  REQUIRE(u.F_new.size() == minus(after, before).size());
  REQUIRE(asSet(u.removed) == minus(before, after));
  REQUIRE(u.removed.size() == minus(before, after).size());
}

}  // namespace

TEST_CASE("Eq. 1: unknown outside V makes no frontier, unknown inside does", "[map][frontier]") {
  GridMap map(Aabb{Vec3(0, 0, 0), Vec3(3, 3, 3)}, 0.3);
  map.fill(Occupancy::Free);
  REQUIRE(bruteForceFrontier(map).empty());
  REQUIRE(Frontier(map).size() == 0);
  const VoxelIndex hole(4, 5, 6);
  map.set(hole, Occupancy::Unknown);
  map.set(VoxelIndex(5, 5, 6), Occupancy::Occupied);  // an occupied neighbour is not frontier
  const Frontier f(map);
  REQUIRE(asSet(f.cells()) == std::set<Key>{{3, 5, 6}, {4, 4, 6}, {4, 6, 6}, {4, 5, 5}, {4, 5, 7}});
  REQUIRE(asSet(bruteForceFrontier(map)) == asSet(f.cells()));
}

TEST_CASE("Incremental F_map equals brute force on random maps with random edits", "[map][frontier]") {
  for (unsigned seed : {11u, 12u, 13u}) {
    std::mt19937 rng(seed);
    GridMap map(Aabb{Vec3(-1.0, -0.5, 0.0), Vec3(2.0, 2.2, 1.6)}, 0.3);
    const VoxelIndex lo = map.minVoxel(), hi = map.maxVoxel();
    std::uniform_int_distribution<int> state(0, 2), x(lo.x() - 1, hi.x() + 1), y(lo.y() - 1, hi.y() + 1),
        z(lo.z() - 1, hi.z() + 1), count(1, 40);
    for (int zz = lo.z(); zz <= hi.z(); ++zz)
      for (int yy = lo.y(); yy <= hi.y(); ++yy)
        for (int xx = lo.x(); xx <= hi.x(); ++xx) map.set(VoxelIndex(xx, yy, zz), Occupancy(state(rng)));
    Frontier f(map);
    REQUIRE(asSet(f.cells()) == asSet(bruteForceFrontier(map)));
    for (int step = 0; step < 60; ++step) {
      const std::set<Key> before = asSet(f.cells());
      std::vector<VoxelIndex> changed;
      for (int k = count(rng); k > 0; --k) {
        const VoxelIndex v(x(rng), y(rng), z(rng));  // sometimes outside V: ignored by both
        map.set(v, Occupancy(state(rng)));
        changed.push_back(v);
      }
      requireConsistent(f, f.update(changed), before);
    }
  }
}

TEST_CASE("Incremental F_map equals brute force after every integrated frame", "[map][frontier]") {
  const InsertionMode mode = GENERATE(InsertionMode::Downsampled, InsertionMode::Exact);
  for (unsigned seed : {21u, 22u}) {
    const auto boxes = test::roomScene(seed, 10);
    OccupancyMapOptions opt;
    opt.bounds = Aabb{Vec3(0.05, 0.05, 0.05), Vec3(11.95, 9.95, 2.95)};
    opt.insertion = mode;
    OccupancyMap map(opt);
    Frontier f(map);
    const PinholeCamera cam = PinholeCamera::fromFov(M_PI / 2, 67.5 * M_PI / 180, 80, 60, 6.0);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> px(1.5, 10.5), py(1.5, 8.5), pz(0.8, 2.2), yaw(-3.1, 3.1);
    requireConsistent(f, f.update(map.setFreeSphere(Vec3(6, 5, 1.5), 0.8).changed), {});
    for (int frame = 0; frame < 12; ++frame) {
      const std::set<Key> before = asSet(f.cells());
      const Eigen::Isometry3d T_WC = cameraPoseFromBody(Vec3(px(rng), py(rng), pz(rng)), yaw(rng));
      const InsertResult r = map.insertDepthImage(test::renderBoxes(boxes, cam, T_WC), cam, T_WC);
      const FrontierUpdate u = f.update(r.changed);
      requireConsistent(f, u, before);
      REQUIRE(u.examined <= 7 * r.changed.size());  // only changed cells and their neighbours
    }
    REQUIRE(f.size() > 100);
    const FrontierUpdate full = f.rebuild();
    REQUIRE(asSet(full.F_new) == asSet(bruteForceFrontier(map)));
  }
}

TEST_CASE("inFrustum counts the F_map cells a camera sees", "[map][frontier]") {
  GridMap map(Aabb{Vec3(0, 0, 0), Vec3(9, 9, 3)}, 0.3);
  std::mt19937 rng(31);
  std::bernoulli_distribution unknown(0.15);
  const VoxelIndex lo = map.minVoxel(), hi = map.maxVoxel();
  for (int z = lo.z(); z <= hi.z(); ++z)
    for (int y = lo.y(); y <= hi.y(); ++y)
      for (int x = lo.x(); x <= hi.x(); ++x)
        map.set(VoxelIndex(x, y, z), unknown(rng) ? Occupancy::Unknown : Occupancy::Free);
  const Frontier f(map);
  const PinholeCamera cam = PinholeCamera::fromFov(M_PI / 2, 67.5 * M_PI / 180, 640, 480, 6.0);
  std::uniform_real_distribution<double> p(1.0, 8.0), yaw(-3.1, 3.1), pitch(-0.4, 0.4), range(1.0, 6.0);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Isometry3d T_WC = cameraPoseFromBody(Vec3(p(rng), p(rng), 1.5), yaw(rng), pitch(rng));
    const double r = range(rng);
    // Reference: angles. Inside the image iff |x/z| <= tan(h_fov/2) and |y/z| <= tan(v_fov/2)
    // (the principal point is centred); cells exactly on an edge have measure zero here.
    std::size_t expected = 0;
    for (const VoxelIndex& v : bruteForceFrontier(map)) {
      const Vec3 p_C = T_WC.inverse() * map.centerOf(v);
      if (p_C.z() > 0 && p_C.norm() <= r && std::abs(p_C.x() / p_C.z()) < std::tan(cam.horizontalFov() / 2) &&
          std::abs(p_C.y() / p_C.z()) < std::tan(cam.verticalFov() / 2))
        ++expected;
    }
    const FrustumFrontier all = f.inFrustum(cam, T_WC, r);
    REQUIRE(all.count == expected);
    REQUIRE(all.any == (expected > 0));
    const FrustumFrontier first = f.inFrustum(cam, T_WC, r, false);
    REQUIRE(first.any == (expected > 0));
    REQUIRE(first.count == (expected > 0 ? 1u : 0u));
  }
  Eigen::Isometry3d bad = Eigen::Isometry3d::Identity();
  bad.translation().y() = std::nan("");
  REQUIRE_THROWS_WITH(f.inFrustum(cam, bad, 3.0), Catch::Contains("Frontier::inFrustum T_WC must be finite"));
  REQUIRE_THROWS_WITH(f.inFrustum(cam, Eigen::Isometry3d::Identity(), 0.0),
                      Catch::Contains("Frontier::inFrustum range must be > 0"));
}
