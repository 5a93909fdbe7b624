#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include <real/map/grid_map.hpp>
#include <real/planning/astar.hpp>
#include <real/planning/pose_graph.hpp>

#include "fixtures.hpp"

using real::Occupancy;
using real::Vec3;
using real::VoxelIndex;

namespace {

using EdgeSet = std::set<std::pair<std::size_t, std::size_t>>;

EdgeSet edgeSet(const real::PoseGraph& g) {
  EdgeSet out;
  for (std::size_t a = 0; a < g.size(); ++a)
    for (const auto& e : g.edges(a)) out.emplace(std::min(a, e.to), std::max(a, e.to));
  return out;
}

/// Reference: the edges the graph must hold, by scanning every pair (quadratic) with the map's
/// own clearance query.
EdgeSet bruteForceEdges(const real::PoseGraph& g, const real::MapView& map) {
  EdgeSet out;
  for (std::size_t a = 0; a < g.size(); ++a)
    for (std::size_t b = a + 1; b < g.size(); ++b) {
      const Vec3& pa = g.node(a).p_W;
      const Vec3& pb = g.node(b).p_W;
      if ((pa - pb).norm() <= g.options().r_max &&
          map.isCapsuleFree(pa, pb, g.options().vehicle_radius)) {
        out.emplace(a, b);
      }
    }
  return out;
}

/// Independent dense check: points every 1 cm along the edge, each against every voxel that is
/// not Free (outside V included: it reads Unknown) near the edge. A point of the segment within
/// the radius of such a voxel proves the capsule touches it, so every distance must exceed it.
double minDistanceToNonFree(const real::GridMap& map, const Vec3& a, const Vec3& b, double r) {
  const double res = map.resolution();
  const VoxelIndex lo = map.voxelOf(a.cwiseMin(b).array() - r - res);
  const VoxelIndex hi = map.voxelOf(a.cwiseMax(b).array() + r + res);
  std::vector<std::pair<Vec3, Vec3>> boxes;
  for (int x = lo.x(); x <= hi.x(); ++x)
    for (int y = lo.y(); y <= hi.y(); ++y)
      for (int z = lo.z(); z <= hi.z(); ++z) {
        const VoxelIndex v(x, y, z);
        if (map.occupancy(v) == Occupancy::Free) continue;
        const Vec3 cmin = v.cast<double>() * res;
        boxes.emplace_back(cmin, cmin.array() + res);
      }
  const int steps = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 0.01)));
  double best = 1e9;
  for (int i = 0; i <= steps; ++i) {
    const Vec3 p = a + (b - a) * (static_cast<double>(i) / steps);
    for (const auto& [cmin, cmax] : boxes) {
      const Vec3 d = (cmin - p).cwiseMax(p - cmax).cwiseMax(Vec3::Zero());
      best = std::min(best, d.norm());
    }
  }
  return best;
}

/// A 9 x 6 x 2.4 m room: free, with an occupied pillar, an unknown pocket, and unknown beyond V.
real::GridMap roomWithClutter() {
  real::GridMap map(real::Aabb{Vec3(0, 0, 0), Vec3(9, 6, 2.4)}, 0.3);
  map.fill(Occupancy::Free);
  map.setBox(real::Aabb{Vec3(4.0, 2.0, 0.0), Vec3(5.0, 3.0, 2.4)}, Occupancy::Occupied);
  map.setBox(real::Aabb{Vec3(1.0, 4.0, 0.0), Vec3(2.5, 5.0, 2.4)}, Occupancy::Unknown);
  return map;
}

real::PoseGraphOptions smallGraph() {
  real::PoseGraphOptions o;
  o.r_max = 4.0;
  o.vehicle_radius = 0.4;
  return o;
}

}  // namespace

TEST_CASE("Edges are exactly the clear pairs within r_max and keep the vehicle radius",
          "[planning][graph]") {
  const real::GridMap map = roomWithClutter();
  real::PoseGraph g(smallGraph());
  std::mt19937 rng(3);
  for (const Vec3& p : real_test::randomPoints(rng, 60, Vec3(0.5, 0.5, 0.5), Vec3(8.5, 5.5, 1.9))) {
    if (map.isSphereFree(p, 0.4)) g.addNode(map, p, 0.0, 0.0);
  }
  REQUIRE(g.size() > 30);
  const EdgeSet edges = edgeSet(g);
  CHECK(edges == bruteForceEdges(g, map));  // the spatial hash misses no neighbour
  CHECK(edges.size() == g.edgeCount());
  REQUIRE(edges.size() > 100);
  for (const auto& [a, b] : edges) {
    const Vec3& pa = g.node(a).p_W;
    const Vec3& pb = g.node(b).p_W;
    CHECK((pa - pb).norm() <= 4.0);
    CHECK(minDistanceToNonFree(map, pa, pb, 0.4) > 0.4);
  }
  // The pillar and the pocket do block pairs, or the scene tests nothing.
  std::size_t blocked = 0;
  for (std::size_t a = 0; a < g.size(); ++a)
    for (std::size_t b = a + 1; b < g.size(); ++b)
      if ((g.node(a).p_W - g.node(b).p_W).norm() <= 4.0 && !g.hasEdge(a, b)) ++blocked;
  CHECK(blocked > 20);
}

TEST_CASE("Scattered changed voxels remove exactly the edges they block, and only nearby edges are re-checked",
          "[planning][graph]") {
  // Twenty rooms of random nodes; in each, 12 random voxels turn Occupied or Unknown (one by one,
  // in small blobs, in columns) and 10 listed voxels stay Free. Afterwards the graph must hold
  // exactly the edges it held that are still clear, whatever the grouping skipped.
  std::size_t removed = 0, checked = 0, edges = 0;
  for (unsigned seed = 1; seed <= 20; ++seed) {
    real::GridMap map(real::Aabb{Vec3(0, 0, 0), Vec3(12, 9, 2.4)}, 0.3);
    map.fill(Occupancy::Free);
    real::PoseGraph g(smallGraph());
    std::mt19937 rng(seed);
    for (const Vec3& p : real_test::randomPoints(rng, 70, Vec3(0.6, 0.6, 0.6), Vec3(11.4, 8.4, 1.8))) {
      g.addNode(map, p, 0.0, 0.0);
    }
    const EdgeSet before = edgeSet(g);
    std::uniform_int_distribution<int> x(0, 39), y(0, 29), z(0, 7), kind(0, 2);
    std::vector<VoxelIndex> changed;
    for (int k = 0; k < 12; ++k) {
      const VoxelIndex v(x(rng), y(rng), z(rng));
      const Occupancy to = kind(rng) == 0 ? Occupancy::Unknown : Occupancy::Occupied;
      const int shape = kind(rng);
      for (int d = 0; d < (shape == 0 ? 1 : 3); ++d) {
        const VoxelIndex w = shape == 2 ? VoxelIndex(v.x(), v.y(), d) : v + VoxelIndex(d, d % 2, 0);
        if ((w.array() < 0).any() || (w.array() >= map.dims().array()).any()) continue;
        map.set(w, to);
        changed.push_back(w);
      }
    }
    for (int k = 0; k < 10; ++k) {
      const VoxelIndex v(x(rng), y(rng), z(rng));
      if (map.occupancy(v) == Occupancy::Free) changed.push_back(v);
    }
    const real::GraphUpdateResult r = g.revalidateVoxels(map, changed);
    EdgeSet expected;
    const EdgeSet clear = bruteForceEdges(g, map);
    for (const auto& e : before) {
      if (clear.count(e) != 0) expected.insert(e);
    }
    CHECK(edgeSet(g) == expected);
    CHECK(r.edges_removed == before.size() - expected.size());
    removed += r.edges_removed;
    checked += r.edges_checked;
    edges += before.size();
  }
  CHECK(removed > 100);
  CHECK(checked < edges / 3);  // most edges pass no changed voxel and are not re-checked
}

TEST_CASE("An obstacle revealed later removes exactly the edges it blocks", "[planning][graph]") {
  real::GridMap map(real::Aabb{Vec3(0, 0, 0), Vec3(9, 6, 2.4)}, 0.3);
  map.fill(Occupancy::Free);
  real::PoseGraph g(smallGraph());
  std::mt19937 rng(11);
  for (const Vec3& p : real_test::randomPoints(rng, 40, Vec3(0.6, 0.6, 0.6), Vec3(8.4, 5.4, 1.8))) {
    g.addNode(map, p, 0.0, 0.0);
  }
  const EdgeSet before = edgeSet(g);

  SECTION("as a list of changed voxels") {
    std::vector<VoxelIndex> changed;
    for (int z = 0; z < 8; ++z) changed.emplace_back(15, 10, z);  // a thin column at (4.5, 3)
    for (const auto& v : changed) map.set(v, Occupancy::Occupied);
    changed.emplace_back(2, 2, 2);  // a voxel that changed but is still free: harmless
    const real::GraphUpdateResult r = g.revalidateVoxels(map, changed);
    const EdgeSet expected = bruteForceEdges(g, map);  // no new pairs can appear here
    CHECK(edgeSet(g) == expected);
    CHECK(r.edges_removed == before.size() - expected.size());
    CHECK(r.edges_removed > 0);
    CHECK(r.edges_checked < before.size());  // only edges near the column were re-checked
  }
  SECTION("as a region") {
    map.setBox(real::Aabb{Vec3(6.0, 0.0, 0.0), Vec3(6.6, 6.0, 2.4)}, Occupancy::Occupied);
    const real::GraphUpdateResult r =
        g.revalidateRegion(map, real::Aabb{Vec3(6.0, 0.0, 0.0), Vec3(6.6, 6.0, 2.4)});
    CHECK(edgeSet(g) == bruteForceEdges(g, map));
    CHECK(r.edges_removed > 0);
  }
}

TEST_CASE("A pose update moves nodes, drops edges made invalid and adds new ones",
          "[planning][graph]") {
  // Corridor split by a wall at x in [4, 5]; a door at y in [0, 1.5].
  real::GridMap map(real::Aabb{Vec3(0, 0, 0), Vec3(9, 6, 2.4)}, 0.3);
  map.fill(Occupancy::Free);
  map.setBox(real::Aabb{Vec3(4.0, 1.5, 0.0), Vec3(5.0, 6.0, 2.4)}, Occupancy::Occupied);
  real::PoseGraph g(smallGraph());
  const std::size_t a = g.addNode(map, Vec3(3.0, 0.75, 1.2), 0.0, 0.0);
  const std::size_t b = g.addNode(map, Vec3(6.0, 0.75, 1.2), 0.0, 1.0);  // through the door
  const std::size_t c = g.addNode(map, Vec3(2.0, 4.0, 1.2), 0.0, 2.0);
  const std::size_t d = g.addNode(map, Vec3(8.5, 4.0, 1.2), 0.0, 3.0);  // 4.1 m from b
  REQUIRE(g.hasEdge(a, b));
  REQUIRE(g.hasEdge(a, c));
  REQUIRE_FALSE(g.hasEdge(c, d));  // wall
  REQUIRE_FALSE(g.hasEdge(b, d));  // beyond r_max
  // The estimator says b was actually behind the wall, up at y = 3.5: edge a-b now crosses it.
  const real::GraphUpdateResult r = g.updateNodePoses(map, {{b, Vec3(6.0, 3.5, 1.2), 0.3}});
  CHECK(g.node(b).p_W == Vec3(6.0, 3.5, 1.2));
  CHECK(g.node(b).yaw == Approx(0.3));
  CHECK_FALSE(g.hasEdge(a, b));
  CHECK(g.hasEdge(b, d));  // now within reach and clear
  CHECK(edgeSet(g) == bruteForceEdges(g, map));
  CHECK(r.edges_removed == 1);
  CHECK(r.edges_added == 1);
  // Kept edges carry the new length.
  g.updateNodePoses(map, {{d, Vec3(6.5, 3.0, 1.2), 0.0}});
  for (const auto& e : g.edges(d)) {
    if (e.to == b) CHECK(e.length == Approx((Vec3(6.5, 3.0, 1.2) - g.node(b).p_W).norm()));
  }
  CHECK(edgeSet(g) == bruteForceEdges(g, map));
  // The spatial hash followed the moves.
  CHECK(g.nodesWithin(Vec3(6.5, 3.0, 1.2), 0.1) == std::vector<std::size_t>{d});
  CHECK(g.nodesWithin(Vec3(8.5, 4.0, 1.2), 0.5).empty());
}

TEST_CASE("A correction within correction_tolerance moves a node without re-checking its edges",
          "[planning][graph]") {
  // Two nodes either side of a 0.3 m gap between wall boxes. A correction of 4 cm keeps the
  // edges as they are, however the map changed, and counts the node; one of 0.3 m, or a
  // re-check with the node's own pose, re-checks them.
  real::GridMap map(real::Aabb{Vec3(0, 0, 0), Vec3(9, 6, 2.4)}, 0.3);
  map.fill(Occupancy::Free);
  real::PoseGraphOptions o = smallGraph();
  o.correction_tolerance = 0.05;
  real::PoseGraph g(o);
  const std::size_t a = g.addNode(map, Vec3(2.0, 3.0, 1.2), 0.0, 0.0);
  const std::size_t b = g.addNode(map, Vec3(5.0, 3.0, 1.2), 0.0, 1.0);
  REQUIRE(g.hasEdge(a, b));
  map.setBox(real::Aabb{Vec3(3.3, 0.0, 0.0), Vec3(3.6, 6.0, 2.4)}, Occupancy::Occupied);  // a wall between them
  const real::GraphUpdateResult small = g.updateNodePoses(map, {{b, Vec3(5.04, 3.0, 1.2), 0.1}});
  CHECK(small.nodes_within_tolerance == 1);
  CHECK(small.edges_checked == 0);
  CHECK(g.node(b).p_W == Vec3(5.04, 3.0, 1.2));  // moved all the same
  CHECK(g.node(b).yaw == Approx(0.1));
  CHECK(g.nodesWithin(Vec3(5.04, 3.0, 1.2), 0.01) == std::vector<std::size_t>{b});
  CHECK(g.hasEdge(a, b));  // left for revalidateVoxels, which the wall's voxels would trigger
  // The node's own pose: a repair, re-checked whatever the tolerance.
  const real::GraphUpdateResult same = g.updateNodePoses(map, {{b, Vec3(5.04, 3.0, 1.2), 0.1}});
  CHECK(same.nodes_within_tolerance == 0);
  CHECK(same.edges_removed == 1);
  CHECK_FALSE(g.hasEdge(a, b));
  CHECK(edgeSet(g) == bruteForceEdges(g, map));
  // Tolerance 0: every moved node is re-checked (the wall gone, the edge comes back).
  map.setBox(real::Aabb{Vec3(3.3, 0.0, 0.0), Vec3(3.6, 6.0, 2.4)}, Occupancy::Free);
  o.correction_tolerance = 0.0;
  real::PoseGraph strict(o);
  strict.addNode(map, Vec3(2.0, 3.0, 1.2), 0.0, 0.0);
  strict.addNode(map, Vec3(5.0, 3.0, 1.2), 0.0, 1.0);
  map.setBox(real::Aabb{Vec3(3.3, 0.0, 0.0), Vec3(3.6, 6.0, 2.4)}, Occupancy::Occupied);
  const real::GraphUpdateResult checked = strict.updateNodePoses(map, {{1, Vec3(5.01, 3.0, 1.2), 0.0}});
  CHECK(checked.nodes_within_tolerance == 0);
  CHECK(checked.edges_removed == 1);
}

TEST_CASE("A pose update that stretches an edge beyond r_max drops it in free space",
          "[planning][graph]") {
  const real_test::OpenSpace map(real::Aabb{Vec3(0, 0, 0), Vec3(20, 10, 3)});
  real::PoseGraph g(smallGraph());  // r_max 4 m
  g.addNode(map, Vec3(2, 5, 1.5), 0.0, 0.0);
  g.addNode(map, Vec3(5, 5, 1.5), 0.0, 1.0);
  REQUIRE(g.hasEdge(0, 1));
  // Far across a cell boundary of the hash (cells are r_max = 4 m).
  const real::GraphUpdateResult r = g.updateNodePoses(map, {{1, Vec3(6.5, 5, 1.5), 0.0}});
  CHECK_FALSE(g.hasEdge(0, 1));
  CHECK(r.edges_removed == 1);
  CHECK(g.edgeCount() == 0);
  g.updateNodePoses(map, {{1, Vec3(5.9, 5, 1.5), 0.0}});  // back within 4 m: joined again
  CHECK(g.hasEdge(0, 1));
  CHECK(g.nodesWithin(Vec3(5.9, 5, 1.5), 0.01) == std::vector<std::size_t>{1});
}

TEST_CASE("observe adds a node per node_spacing of path length travelled", "[planning][graph]") {
  const real_test::OpenSpace map(real::Aabb{Vec3(0, 0, 0), Vec3(10, 10, 3)});
  real::PoseGraphOptions o;
  o.node_spacing = 1.0;
  real::PoseGraph g(o);
  real::FlatState s;
  s.p_W = Vec3(5, 5, 1);
  CHECK(g.observe(map, s) == std::optional<std::size_t>(0));  // the first state is a node
  // Back and forth by 0.25 m (exact in binary): 12 steps = 3 m of travel, though the vehicle
  // is never more than 0.25 m from the first node. A node is due after every 4 steps.
  std::size_t added = 0;
  for (int i = 1; i <= 12; ++i) {
    s.p_W.x() = 5.0 + (i % 2) * 0.25;
    s.time = i;
    if (g.observe(map, s)) ++added;
  }
  CHECK(added == 3);
  CHECK(g.size() == 4);
}

TEST_CASE("Pose graph rejects bad input and leaves its state intact", "[planning][graph]") {
  const real_test::OpenSpace map(real::Aabb{Vec3(0, 0, 0), Vec3(10, 10, 3)});
  real::PoseGraphOptions bad;
  bad.r_max = 0.0;
  REQUIRE_THROWS_WITH(real::PoseGraph(bad), Catch::Contains("PoseGraphOptions.r_max must be > 0, got 0"));
  bad = {};
  bad.node_spacing = NAN;
  REQUIRE_THROWS_WITH(real::PoseGraph(bad), Catch::Contains("PoseGraphOptions.node_spacing must be > 0"));
  bad = {};
  bad.vehicle_radius = -0.1;
  REQUIRE_THROWS_WITH(real::PoseGraph(bad), Catch::Contains("PoseGraphOptions.vehicle_radius must be >= 0, got -0.1"));
  bad = real::PoseGraphOptions{};
  bad.correction_tolerance = -0.01;
  REQUIRE_THROWS_WITH(real::PoseGraph(bad), Catch::Contains("PoseGraphOptions.correction_tolerance must be >= 0, got -0.01"));
  bad.correction_tolerance = NAN;
  REQUIRE_THROWS_WITH(real::PoseGraph(bad), Catch::Contains("PoseGraphOptions.correction_tolerance must be finite"));

  real::PoseGraph g;
  g.addNode(map, Vec3(2, 2, 1), 0.0, 0.0);
  g.addNode(map, Vec3(3, 2, 1), 0.0, 1.0);
  REQUIRE_THROWS_WITH(g.addNode(map, Vec3(NAN, 2, 1), 0.0, 2.0),
                      Catch::Contains("PoseGraph.addNode p_W must be finite, got (nan, 2, 1)"));
  REQUIRE_THROWS_WITH(g.addNode(map, Vec3(4, 2, 1), INFINITY, 2.0),
                      Catch::Contains("PoseGraph.addNode yaw must be finite"));
  real::FlatState s;
  s.v_W.x() = NAN;
  REQUIRE_THROWS_WITH(g.observe(map, s), Catch::Contains("PoseGraph.observe state.v_W must be finite"));
  CHECK(g.size() == 2);
  CHECK(g.edgeCount() == 1);
  // One bad correction among good ones: nothing moves.
  REQUIRE_THROWS_WITH(g.updateNodePoses(map, {{0, Vec3(5, 5, 1), 0.0}, {7, Vec3(1, 1, 1), 0.0}}),
                      Catch::Contains("NodePoseCorrection.index must be < 2 (the node count), got 7"));
  REQUIRE_THROWS_WITH(g.updateNodePoses(map, {{0, Vec3(5, 5, 1), 0.0}, {1, Vec3(1, NAN, 1), 0.0}}),
                      Catch::Contains("NodePoseCorrection.p_W of node 1 must be finite"));
  CHECK(g.node(0).p_W == Vec3(2, 2, 1));
  CHECK(g.hasEdge(0, 1));
  REQUIRE_THROWS_WITH(g.node(2), Catch::Contains("PoseGraph.node index must be < 2"));
  REQUIRE_THROWS_WITH(g.revalidateRegion(map, real::Aabb{Vec3(1, 1, 1), Vec3(0, 2, 2)}),
                      Catch::Contains("PoseGraph.revalidateRegion region.max must exceed .min"));
}

TEST_CASE("observe keeps a path flown round a wall end connected, where chords cut the corner",
          "[planning][graph]") {
  // A wall ends at x = 5.1; the vehicle flies east along its south side, round its end on a
  // half circle of radius 0.9 m about (5.1, 4.95) (0.45 m from the wall's corners, clear by the
  // 0.4 m radius) and back west along the north side, observed every quarter node spacing as
  // the Explorer does. Nodes one spacing apart on that half circle are joined by chords that
  // pass within 0.32 m of a corner: without a node in between, the north half was cut off.
  real::GridMap map(real::Aabb{Vec3(0, 0, 0), Vec3(10, 10, 3)}, 0.3);
  map.fill(Occupancy::Free);
  map.setBox(real::Aabb{Vec3(0.0, 4.5, 0.0), Vec3(5.1, 5.4, 3.0)}, Occupancy::Occupied);
  const Vec3 centre(5.1, 4.95, 1.5);
  const double radius = 0.9;
  std::vector<Vec3> path;
  for (double x = 2.0; x < centre.x(); x += 0.25) path.emplace_back(x, centre.y() - radius, 1.5);
  const double kPi = 3.14159265358979323846;
  for (double a = -0.5 * kPi; a <= 0.5 * kPi + 1e-9; a += 0.25 / radius) {
    path.push_back(centre + radius * Vec3(std::cos(a), std::sin(a), 0.0));
  }
  for (double x = centre.x(); x > 2.0; x -= 0.25) path.emplace_back(x, centre.y() + radius, 1.5);
  for (std::size_t k = 1; k < path.size(); ++k) REQUIRE(map.isCapsuleFree(path[k - 1], path[k], 0.4));

  for (const double phase : {0.0, 0.1, 0.2}) {  // where along the path the first node falls
    CAPTURE(phase);
    real::PoseGraph g(real::PoseGraphOptions{});
    real::FlatState s;
    s.p_W = path.front() - Vec3(phase, 0.0, 0.0);
    g.observe(map, s);
    for (std::size_t k = 0; k < path.size(); ++k) {
      s.p_W = path[k];
      s.time = 0.1 * static_cast<double>(k + 1);
      g.observe(map, s);
    }
    REQUIRE(g.size() >= 8);
    int north = 0;
    for (std::size_t k = 0; k < g.size(); ++k) {
      CHECK(map.isSphereFree(g.node(k).p_W, 0.4));  // every node is a flown position
      if (g.node(k).p_W.y() < 5.4) continue;
      ++north;
      CHECK(real::findPath(g, 0, k).status == real::PathStatus::Found);
    }
    CHECK(north >= 3);
  }
}
