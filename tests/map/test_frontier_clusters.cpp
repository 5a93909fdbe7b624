// Frontier clusters (section III.F): a partition of F_map with stable ids and bounded size.
#include <map>
#include <random>
#include <set>
#include <tuple>

#include <catch2/catch.hpp>

#include <real/map/frontier_clusters.hpp>
#include <real/map/grid_map.hpp>
#include <real/map/occupancy_map.hpp>

#include "box_scene.hpp"

using namespace real;

namespace {

using Key = std::tuple<int, int, int>;
Key keyOf(const VoxelIndex& v) { return {v.x(), v.y(), v.z()}; }

/// The clusters partition F_map, sizes sum to |F_map|, every cluster fits max_radius, p_W is
/// the mean of its cells (1e-9 m: sums of a few thousand centres), clusterOf agrees.
void requirePartition(const Frontier& f, const FrontierClusters& c, double max_radius) {
  std::set<Key> seen;
  std::size_t total = 0;
  std::set<std::uint64_t> ids;
  for (const FrontierCluster& k : c.clusters()) {
    REQUIRE(ids.insert(k.id).second);
    REQUIRE(k.size == k.cells.size());
    REQUIRE(k.size > 0);
    total += k.size;
    Vec3 mean = Vec3::Zero();
    for (const VoxelIndex& v : k.cells) {
      REQUIRE(f.contains(v));
      REQUIRE(seen.insert(keyOf(v)).second);
      REQUIRE(c.clusterOf(v) == k.id);
      mean += f.map().centerOf(v);
    }
    mean /= double(k.size);
    REQUIRE((mean - k.p_W).norm() < 1e-9);
    for (const VoxelIndex& v : k.cells) {
      REQUIRE((f.map().centerOf(v) - k.p_W).norm() <= max_radius + 1e-9);
      REQUIRE(k.box.contains(f.map().centerOf(v)));
    }
    REQUIRE(c.find(k.id) == &k);
  }
  REQUIRE(total == f.size());
  REQUIRE(seen.size() == f.size());
}

}  // namespace

TEST_CASE("FrontierClusterOptions validate names the field", "[map][clusters]") {
  FrontierClusterOptions o;
  o.max_radius = 0.0;
  REQUIRE_THROWS_WITH(o.validate(), Catch::Contains("FrontierClusterOptions.max_radius must be > 0, got 0"));
}

TEST_CASE("Clusters partition F_map and stay within max_radius over a frame sequence", "[map][clusters]") {
  const auto boxes = test::roomScene(41, 10);
  OccupancyMapOptions opt;
  opt.bounds = Aabb{Vec3(0.05, 0.05, 0.05), Vec3(11.95, 9.95, 2.95)};
  opt.insertion = GENERATE(InsertionMode::Downsampled, InsertionMode::Exact);
  OccupancyMap map(opt);
  Frontier f(map);
  FrontierClusterOptions copt;
  copt.max_radius = 1.5;
  FrontierClusters clusters(f, copt);
  REQUIRE(clusters.clusters().empty());
  const PinholeCamera cam = PinholeCamera::fromFov(M_PI / 2, 67.5 * M_PI / 180, 80, 60, 6.0);
  std::mt19937 rng(41);
  std::uniform_real_distribution<double> px(1.5, 10.5), py(1.5, 8.5), pz(0.8, 2.2), yaw(-3.1, 3.1);
  for (int frame = 0; frame < 12; ++frame) {
    const Eigen::Isometry3d T_WC = cameraPoseFromBody(Vec3(px(rng), py(rng), pz(rng)), yaw(rng));
    const InsertResult r = map.insertDepthImage(test::renderBoxes(boxes, cam, T_WC), cam, T_WC);
    const ClusterUpdate u = clusters.update(f.update(r.changed));
    requirePartition(f, clusters, copt.max_radius);
    for (const std::uint64_t id : u.removed) REQUIRE(clusters.find(id) == nullptr);
    for (const std::uint64_t id : u.created) REQUIRE((clusters.find(id) != nullptr));
  }
  REQUIRE(clusters.clusters().size() > 3);
  // A from-scratch clustering of the final F_map is a partition too.
  const FrontierClusters fresh(f, copt);
  requirePartition(f, fresh, copt.max_radius);
  // Applying a rebuild dissolves and re-forms everything, still a partition.
  clusters.update(f.rebuild());
  requirePartition(f, clusters, copt.max_radius);
}

TEST_CASE("Large connected frontier is split along its principal axis", "[map][clusters]") {
  // A free slab 6 m long, one voxel thick, with unknown above: one connected frontier sheet.
  GridMap map(Aabb{Vec3(0, 0, 0), Vec3(6, 0.9, 0.6)}, 0.3);
  map.setBox(Aabb{Vec3(0, 0, 0), Vec3(6, 0.9, 0.3)}, Occupancy::Free);
  Frontier f(map);
  REQUIRE(f.size() == 20u * 3u);
  FrontierClusterOptions o;
  o.max_radius = 1.0;
  FrontierClusters c(f, o);
  requirePartition(f, c, 1.0);
  // The sheet spans 5.7 m between centres: a radius of 1 m needs at least three pieces, and a
  // split across the long axis leaves each piece a contiguous run of x.
  REQUIRE(c.clusters().size() >= 3);
  for (const FrontierCluster& k : c.clusters()) REQUIRE(k.box.size().x() <= 2.0 + 1e-9);
}

TEST_CASE("Cluster ids stay stable when an unrelated part of the map changes", "[map][clusters]") {
  GridMap map(Aabb{Vec3(0, 0, 0), Vec3(12, 3, 3)}, 0.3);
  map.setBox(Aabb{Vec3(0.5, 0.5, 0.5), Vec3(2.5, 2.5, 2.5)}, Occupancy::Free);   // region A
  map.setBox(Aabb{Vec3(8.5, 0.5, 0.5), Vec3(10.5, 2.5, 2.5)}, Occupancy::Free);  // region B
  Frontier f(map);
  FrontierClusters c(f);
  requirePartition(f, c, FrontierClusterOptions{}.max_radius);
  std::map<std::uint64_t, std::set<Key>> b_before;
  for (const FrontierCluster& k : c.clusters())
    if (k.p_W.x() > 6.0) for (const VoxelIndex& v : k.cells) b_before[k.id].insert(keyOf(v));
  REQUIRE_FALSE(b_before.empty());

  // Grow region A by one slab: its clusters change, region B's must not.
  std::vector<VoxelIndex> changed;
  for (int y = 1; y <= 8; ++y)
    for (int z = 1; z <= 8; ++z) {
      map.set(VoxelIndex(9, y, z), Occupancy::Free);
      changed.emplace_back(9, y, z);
    }
  const ClusterUpdate u = c.update(f.update(changed));
  REQUIRE_FALSE(u.created.empty());
  requirePartition(f, c, FrontierClusterOptions{}.max_radius);
  for (const auto& [id, cells] : b_before) {
    const FrontierCluster* k = c.find(id);
    REQUIRE(k != nullptr);
    std::set<Key> now;
    for (const VoxelIndex& v : k->cells) now.insert(keyOf(v));
    REQUIRE(now == cells);
  }
}
