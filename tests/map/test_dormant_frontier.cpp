// DormantFrontier and Frontier::setDormant: frontier cells whose unknown neighbours lie directly
// behind a surface the camera keeps measuring sleep until their neighbourhood changes.
#include <cmath>
#include <set>
#include <tuple>

#include <catch2/catch.hpp>

#include <real/map/detail/dormant_frontier.hpp>
#include <real/map/frontier.hpp>
#include <real/map/frontier_clusters.hpp>
#include <real/map/grid_map.hpp>

#include "voxel_sets.hpp"

using real::DepthImage;
using real::detail::DormantFrontier;
using real::DormantFrontierOptions;
using real::Frontier;
using real::GridMap;
using real::Occupancy;
using real::Vec3;
using real::VoxelIndex;

namespace {

using Key = real_test::VoxelKey;
using real_test::asSet;

// A 10 x 4 x 4 m room at 0.5 m, all free but voxel u = (8, 4, 4) (centre (4.25, 2.25, 2.25)),
// which is unknown: F_map is u's six face neighbours. The camera looks along +x at u from
// (1, 2.25, 2.25), so u's centre is 3.25 m ahead of it.
struct Scene {
  GridMap map{real::Aabb{Vec3(0, 0, 0), Vec3(10, 4, 4)}, 0.5};
  VoxelIndex u{8, 4, 4};
  VoxelIndex f{7, 4, 4};  // the neighbour between the camera and u
  real::PinholeCamera camera = real::PinholeCamera::fromFov(1.5707963, 1.1780972, 32, 24, 6.0);
  Eigen::Isometry3d T_WC = real::cameraPoseFromBody(Vec3(1.0, 2.25, 2.25), 0.0);
  Scene() {
    map.fill(Occupancy::Free);
    map.set(u, Occupancy::Unknown);
  }
  /// Every pixel sees a surface at depth d (a wall across the view at x = 1 + d).
  DepthImage wallAt(double d) const {
    DepthImage image(camera.width, camera.height);
    for (float& z : image.depth) z = static_cast<float>(d);
    return image;
  }
  /// What the frame reported: voxel `hit` updated as hit, nothing changed state.
  static real::InsertResult hitIn(const VoxelIndex& hit) {
    real::InsertResult r;
    r.touched = {hit};
    r.touched_hit = {1};
    return r;
  }
};

const std::set<Key> kNeighbours{{7, 4, 4}, {9, 4, 4}, {8, 3, 4}, {8, 5, 4}, {8, 4, 3}, {8, 4, 5}};

}  // namespace

TEST_CASE("A surface directly in front of an unknown voxel makes it unobservable and its frontier sleep",
          "[map][frontier][dormant]") {
  Scene s;
  Frontier frontier(s.map);
  real::FrontierClusters clusters(frontier);
  REQUIRE(asSet(frontier.cells()) == kNeighbours);
  REQUIRE(clusters.clusters().size() == 1);
  DormantFrontierOptions o;
  o.blocked_views = 3;
  DormantFrontier dormant(frontier, o);
  // The world ends at x = 3.9, inside f (free in the map, the grazing-ray case), 0.35 m before
  // u's centre: the camera looked at u and the surface right in front of it hid it.
  const DepthImage blocked = s.wallAt(2.9);
  for (int k = 1; k < o.blocked_views; ++k) {
    CHECK(dormant.observe(blocked, s.camera, s.T_WC, Scene::hitIn(s.f)).empty());
    CHECK(dormant.blockedViews(s.u) == k);
  }
  CHECK_FALSE(dormant.isUnobservable(s.u));
  const std::vector<VoxelIndex> asleep = dormant.observe(blocked, s.camera, s.T_WC, Scene::hitIn(s.f));
  CHECK(dormant.isUnobservable(s.u));
  CHECK(asSet(asleep) == kNeighbours);  // u is the only unknown neighbour of all six

  const real::FrontierUpdate delta = frontier.setDormant(asleep);
  CHECK(asSet(delta.removed) == kNeighbours);
  CHECK(delta.F_new.empty());
  CHECK(frontier.size() == 0);
  CHECK(frontier.dormantCount() == 6);
  CHECK(frontier.isDormant(s.f));
  CHECK_FALSE(frontier.contains(s.f));
  clusters.update(delta);
  CHECK(clusters.clusters().empty());
  // Asleep is not gone: eq. (1) still holds for them.
  CHECK(asSet(real::bruteForceFrontier(s.map)) == kNeighbours);
  // Cells not in F_map are ignored.
  CHECK(frontier.setDormant({s.f, VoxelIndex(0, 0, 0)}).removed.empty());
  CHECK(frontier.dormantCount() == 6);
}

TEST_CASE("The count goes on while the surface voxel flips to occupied, and a freed cell sleeps again at once",
          "[map][frontier][dormant]") {
  // Looking at f straight on labels it occupied (it leaves F_map), grazing rays later label it
  // free again: the count belongs to u, so it survives f's flips.
  Scene s;
  Frontier frontier(s.map);
  DormantFrontierOptions o;
  o.blocked_views = 3;
  DormantFrontier dormant(frontier, o);
  const DepthImage blocked = s.wallAt(2.9);
  dormant.observe(blocked, s.camera, s.T_WC, Scene::hitIn(s.f));
  s.map.set(s.f, Occupancy::Occupied);
  real::InsertResult flip = Scene::hitIn(s.f);
  flip.changed = {s.f};
  frontier.update(flip.changed);
  REQUIRE_FALSE(frontier.contains(s.f));
  dormant.observe(blocked, s.camera, s.T_WC, flip);
  CHECK(dormant.blockedViews(s.u) == 2);
  const std::vector<VoxelIndex> asleep = dormant.observe(blocked, s.camera, s.T_WC, Scene::hitIn(s.f));
  CHECK(asSet(asleep) == std::set<Key>{{9, 4, 4}, {8, 3, 4}, {8, 5, 4}, {8, 4, 3}, {8, 4, 5}});
  frontier.setDormant(asleep);

  // Grazing rays free f again: it re-enters F_map as F_new, and the next frame (seeing nothing
  // of this) puts it to sleep because its only unknown neighbour is still unobservable.
  s.map.set(s.f, Occupancy::Free);
  const real::FrontierUpdate freed = frontier.update({s.f});
  CHECK(asSet(freed.F_new) == std::set<Key>{{7, 4, 4}});
  real::InsertResult nothing;
  nothing.changed = {s.f};
  CHECK(asSet(dormant.observe(DepthImage(s.camera.width, s.camera.height), s.camera, s.T_WC, nothing)) ==
        std::set<Key>{{7, 4, 4}});
}

TEST_CASE("A change wakes a dormant cell, and a change of u itself restarts u's count", "[map][frontier][dormant]") {
  Scene s;
  Frontier frontier(s.map);
  real::FrontierClusters clusters(frontier);
  DormantFrontierOptions o;
  o.blocked_views = 2;
  DormantFrontier dormant(frontier, o);
  const DepthImage blocked = s.wallAt(2.9);
  dormant.observe(blocked, s.camera, s.T_WC, Scene::hitIn(s.f));
  clusters.update(frontier.setDormant(dormant.observe(blocked, s.camera, s.T_WC, Scene::hitIn(s.f))));
  REQUIRE(frontier.size() == 0);

  // A neighbour of f (not u) becomes occupied: f is re-examined, wakes, and is frontier again
  // (u is still unknown), so it is F_new and makes a cluster. The other five sleep on.
  const VoxelIndex side(6, 4, 4);  // a face neighbour of f and of none of the other five
  s.map.set(side, Occupancy::Occupied);
  const real::FrontierUpdate woke = frontier.update({side});
  CHECK(asSet(woke.F_new) == std::set<Key>{{7, 4, 4}});
  CHECK(frontier.contains(s.f));
  CHECK_FALSE(frontier.isDormant(s.f));
  CHECK(frontier.dormantCount() == 5);
  clusters.update(woke);
  CHECK(clusters.clusters().size() == 1);

  // u's own state is what the count is about: a change of u (here reported by a re-anchoring,
  // through forget) starts it again, and f stays awake.
  dormant.forget({s.u});
  CHECK(dormant.blockedViews(s.u) == 0);
  CHECK(dormant.observe(DepthImage(s.camera.width, s.camera.height), s.camera, s.T_WC, {}).empty());
  CHECK(dormant.observe(blocked, s.camera, s.T_WC, Scene::hitIn(s.f)).empty());
  CHECK(dormant.blockedViews(s.u) == 1);
  real::InsertResult u_changed = Scene::hitIn(s.f);
  u_changed.changed = {s.u};  // reset first, then this frame counts once
  CHECK(dormant.observe(blocked, s.camera, s.T_WC, u_changed).empty());
  CHECK(dormant.blockedViews(s.u) == 1);

  // A rebuild wakes everything.
  frontier.rebuild();
  CHECK(frontier.dormantCount() == 0);
  CHECK(asSet(frontier.cells()) == asSet(real::bruteForceFrontier(s.map)));
}

TEST_CASE("A genuine frontier never sleeps: a surface beyond u, not next to u, out of range or out of view",
          "[map][frontier][dormant]") {
  Scene s;
  Frontier frontier(s.map);
  DormantFrontierOptions o;
  o.blocked_views = 1;
  SECTION("the surface lies beyond u (the map just has not been told yet)") {
    DormantFrontier dormant(frontier, o);
    CHECK(dormant.observe(s.wallAt(5.0), s.camera, s.T_WC, Scene::hitIn(VoxelIndex(12, 4, 4))).empty());
    CHECK(dormant.blockedViews(s.u) == 0);
  }
  SECTION("no return at all") {
    DormantFrontier dormant(frontier, o);
    CHECK(dormant.observe(DepthImage(s.camera.width, s.camera.height), s.camera, s.T_WC, {}).empty());
  }
  SECTION("the surface is in front of u but not next to it (an occluder, mapped or not)") {
    DormantFrontier dormant(frontier, o);
    const VoxelIndex occluder(6, 4, 4);  // x in [3, 3.5); the hit at x = 3.2
    CHECK(dormant.observe(s.wallAt(2.2), s.camera, s.T_WC, Scene::hitIn(occluder)).empty());
    s.map.set(occluder, Occupancy::Occupied);
    CHECK(dormant.observe(s.wallAt(2.2), s.camera, s.T_WC, Scene::hitIn(occluder)).empty());
    CHECK(dormant.blockedViews(s.u) == 0);
  }
  SECTION("u is farther than max_distance") {
    o.max_distance = 3.0;  // u's centre is 3.25 m away
    DormantFrontier dormant(frontier, o);
    CHECK(dormant.observe(s.wallAt(2.9), s.camera, s.T_WC, Scene::hitIn(s.f)).empty());
    CHECK(dormant.blockedViews(s.u) == 0);
  }
  SECTION("u is behind the camera") {
    DormantFrontier dormant(frontier, o);
    const Eigen::Isometry3d back = real::cameraPoseFromBody(Vec3(1.0, 2.25, 2.25), 3.14159265);
    CHECK(dormant.observe(s.wallAt(2.9), s.camera, back, Scene::hitIn(s.f)).empty());
  }
  SECTION("disabled") {
    o.enabled = false;
    DormantFrontier dormant(frontier, o);
    CHECK(dormant.observe(s.wallAt(2.9), s.camera, s.T_WC, Scene::hitIn(s.f)).empty());
    CHECK(dormant.blockedViews(s.u) == 0);
  }
}

TEST_CASE("DormantFrontier rejects bad options and bad frames and keeps its counts", "[map][frontier][dormant]") {
  Scene s;
  Frontier frontier(s.map);
  DormantFrontierOptions o;
  o.blocked_views = 0;
  CHECK_THROWS_WITH(DormantFrontier(frontier, o), Catch::Contains("blocked_views"));
  o.blocked_views = 300;
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("blocked_views"));
  o.blocked_views = 5;
  o.max_distance = -1.0;
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("max_distance"));
  o.max_distance = 4.0;
  DormantFrontier dormant(frontier, o);
  dormant.observe(s.wallAt(2.9), s.camera, s.T_WC, Scene::hitIn(s.f));
  REQUIRE(dormant.blockedViews(s.u) == 1);
  real::InsertResult resets_u = Scene::hitIn(s.f);
  resets_u.changed = {s.u};
  CHECK_THROWS_WITH(dormant.observe(DepthImage(8, 8), s.camera, s.T_WC, resets_u), Catch::Contains("8 x 8"));
  Eigen::Isometry3d nan_pose = s.T_WC;
  nan_pose.translation().x() = std::nan("");
  CHECK_THROWS_WITH(dormant.observe(s.wallAt(2.9), s.camera, nan_pose, resets_u), Catch::Contains("T_WC"));
  real::InsertResult ragged = resets_u;
  ragged.touched_hit.clear();
  CHECK_THROWS_WITH(dormant.observe(s.wallAt(2.9), s.camera, s.T_WC, ragged), Catch::Contains("touched_hit"));
  CHECK(dormant.blockedViews(s.u) == 1);  // no call reset or counted anything
}
