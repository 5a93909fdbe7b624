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
using real_test::labelledVoxels;
std::set<Key> minus(const std::set<Key>& a, const std::set<Key>& b) {
  std::set<Key> out;
  std::set_difference(a.begin(), a.end(), b.begin(), b.end(), std::inserter(out, out.begin()));
  return out;
}

OccupancyMapOptions mapOptions(const Aabb& bounds, InsertionMode mode) {
  OccupancyMapOptions o;
  o.bounds = bounds;
  o.insertion = mode;
  return o;
}

/// The simulator's camera at a quarter of its resolution: 90 x 67.5 deg, r_max 6 m.
PinholeCamera testCamera() { return PinholeCamera::fromFov(M_PI / 2, 67.5 * M_PI / 180, 80, 60, 6.0); }

/// What an update is compared with: F_map and the map's labels before it.
struct Before {
  std::set<Key> frontier, unknown, occupied;
};

Before snapshot(const Frontier& f) {
  return Before{asSet(f.cells()), asSet(labelledVoxels(f.map(), Occupancy::Unknown)),
                asSet(labelledVoxels(f.map(), Occupancy::Occupied))};
}

/// The cells of `entered` that were Unknown before, with no face neighbour Occupied before.
std::set<Key> discoveredAmong(const std::set<Key>& entered, const Before& before) {
  std::set<Key> out;
  for (const Key& c : entered) {
    if (before.unknown.count(c) == 0) continue;
    const auto [x, y, z] = c;
    const Key neighbours[6] = {{x - 1, y, z}, {x + 1, y, z}, {x, y - 1, z}, {x, y + 1, z}, {x, y, z - 1}, {x, y, z + 1}};
    if (std::none_of(std::begin(neighbours), std::end(neighbours), [&](const Key& n) { return before.occupied.count(n) > 0; })) {
      out.insert(c);
    }
  }
  return out;
}

/// After an update: F_map equals the brute-force scan, F_new is exactly what was added,
/// `discovered` exactly those of F_new that were Unknown before and had no Occupied face
/// neighbour, and `removed` exactly what left, each listed once.
void requireConsistent(const Frontier& f, const FrontierUpdate& u, const Before& before) {
  const std::set<Key> after = asSet(bruteForceFrontier(f.map()));
  REQUIRE(asSet(f.cells()) == after);
  REQUIRE(f.size() == after.size());
  REQUIRE(asSet(u.F_new) == minus(after, before.frontier));
  REQUIRE(u.F_new.size() == minus(after, before.frontier).size());
  REQUIRE(asSet(u.discovered) == discoveredAmong(minus(after, before.frontier), before));
  REQUIRE(u.discovered.size() == asSet(u.discovered).size());
  REQUIRE(asSet(u.removed) == minus(before.frontier, after));
  REQUIRE(u.removed.size() == minus(before.frontier, after).size());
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
      const Before before = snapshot(f);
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
    OccupancyMap map(mapOptions(Aabb{Vec3(0.05, 0.05, 0.05), Vec3(11.95, 9.95, 2.95)}, mode));
    Frontier f(map);
    const PinholeCamera cam = testCamera();
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> px(1.5, 10.5), py(1.5, 8.5), pz(0.8, 2.2), yaw(-3.1, 3.1);
    const Before empty = snapshot(f);
    requireConsistent(f, f.update(map.setFreeSphere(Vec3(6, 5, 1.5), 0.8).changed), empty);
    for (int frame = 0; frame < 12; ++frame) {
      const Before before = snapshot(f);
      const Eigen::Isometry3d T_WC = cameraPoseFromBody(Vec3(px(rng), py(rng), pz(rng)), yaw(rng));
      const InsertResult r = map.insertDepthImage(test::renderBoxes(boxes, cam, T_WC), cam, T_WC);
      const FrontierUpdate u = f.update(r.changed);
      requireConsistent(f, u, before);
      REQUIRE(u.examined <= 7 * r.changed.size());  // only changed cells and their neighbours
    }
    REQUIRE(f.size() > 100);
    const FrontierUpdate full = f.rebuild();
    REQUIRE(asSet(full.F_new) == asSet(bruteForceFrontier(map)));
    REQUIRE(asSet(full.discovered) == asSet(full.F_new));
  }
}

TEST_CASE("A corridor flown twice under a known offset discovers no frontier on the second pass",
          "[map][frontier]") {
  // A 3 m corridor along x, closed at both ends, floor and ceiling. The first pass flies it
  // with the true poses; the second flies it again with every pose estimated 0.3 m (one voxel)
  // to the side, as a drifting estimator would: the frames are rendered at the true pose and
  // integrated at the estimate. The second pass's rays cross the first pass's left wall
  // voxels, re-label them free and end one voxel deeper: the free space that appears there,
  // Unknown before, lies next to voxels the map held occupied, and enters F_map next to the
  // wall's unknown inside. Nothing new is seen: `discovered` stays empty.
  const std::vector<Aabb> boxes = {{Vec3(-0.5, -0.5, -0.5), Vec3(12.5, 4.5, 0.15)},   // floor
                                   {Vec3(-0.5, -0.5, 2.85), Vec3(12.5, 4.5, 3.5)},    // ceiling
                                   {Vec3(-0.5, -0.5, 0.0), Vec3(12.5, 0.45, 3.0)},    // right wall
                                   {Vec3(-0.5, 3.45, 0.0), Vec3(12.5, 4.5, 3.0)},     // left wall
                                   {Vec3(-0.5, -0.5, 0.0), Vec3(0.45, 4.5, 3.0)},     // ends
                                   {Vec3(11.55, -0.5, 0.0), Vec3(12.5, 4.5, 3.0)}};
  const InsertionMode mode = GENERATE(InsertionMode::Downsampled, InsertionMode::Exact);
  OccupancyMap map(mapOptions(Aabb{Vec3(0.0, 0.0, 0.0), Vec3(12.0, 4.2, 3.0)}, mode));
  Frontier f(map);
  const PinholeCamera cam = testCamera();
  const Vec3 offset(0.0, 0.3, 0.0);
  // Out along the corridor looking ahead, then back, swinging the camera 60 deg to either side.
  const auto fly = [&](const Vec3& estimate_offset, std::size_t* entered, std::size_t* discovered) {
    for (int leg = 0; leg < 2; ++leg) {
      for (int k = 0; k <= 40; ++k) {
        const double x = leg == 0 ? 1.5 + 0.225 * k : 10.5 - 0.225 * k;
        const double yaw = (leg == 0 ? 0.0 : M_PI) + 1.05 * std::sin(0.6 * k);
        const Vec3 p(x, 1.95, 1.5);
        const DepthImage image = test::renderBoxes(boxes, cam, cameraPoseFromBody(p, yaw));
        const Eigen::Isometry3d T_WC_estimate = cameraPoseFromBody(p + estimate_offset, yaw);
        const FrontierUpdate u = f.update(map.insertDepthImage(image, cam, T_WC_estimate).changed);
        *entered += u.F_new.size();
        *discovered += u.discovered.size();
      }
    }
  };
  std::size_t entered_first = 0, discovered_first = 0;
  fly(Vec3::Zero(), &entered_first, &discovered_first);
  // All of it was unknown; the few cells that appear next to wall voxels mapped by an earlier
  // frame (a wall surface half-way through a voxel) are not counted as discovered.
  INFO("first pass: " << discovered_first << " of " << entered_first << " cells discovered");
  CHECK(entered_first > 1000);
  CHECK(discovered_first >= 0.85 * static_cast<double>(entered_first));
  std::size_t entered_second = 0, discovered_second = 0;
  fly(offset, &entered_second, &discovered_second);
  INFO("second pass: " << entered_second << " cells entered F_map");
  CHECK(entered_second > 0);  // the second pass does put cells into F_map
  CHECK(discovered_second == 0);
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
