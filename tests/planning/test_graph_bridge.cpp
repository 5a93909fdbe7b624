#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include <real/map/grid_map.hpp>
#include <real/planning/astar.hpp>
#include <real/planning/global_planner.hpp>
#include <real/planning/detail/graph_bridge.hpp>

using real::Aabb;
using real::detail::GraphBridgeStatus;
using real::Occupancy;
using real::Vec3;

namespace {

// A 10 x 6 x 3 m room split by a wall at x = 5 from y = 0 up to `wall_end`; free elsewhere.
// Two nodes face each other through the wall, 6 m apart (r_max): no straight edge joins them.
struct SplitRoom {
  explicit SplitRoom(double wall_end) : map(Aabb{Vec3(0, 0, 0), Vec3(10, 6, 3)}, 0.3) {
    map.fill(Occupancy::Free);
    map.setBox(Aabb{Vec3(4.8, 0, 0), Vec3(5.2, wall_end, 3)}, Occupancy::Occupied);
    a = graph.addNode(map, Vec3(2, 1, 1.5), 0.0, 0.0);
    b = graph.addNode(map, Vec3(8, 1, 1.5), 0.0, 1.0);
  }
  real::GridMap map;
  real::PoseGraph graph;
  std::size_t a = 0, b = 0;
};

}  // namespace

TEST_CASE("The bridge joins two graph parts round a wall through the map", "[planning][bridge]") {
  SplitRoom room(4.5);  // a 1.5 m opening at the north end
  REQUIRE(real::findPath(room.graph, room.a, room.b).status == real::PathStatus::Unreachable);
  const real::detail::GraphBridgeResult r = real::detail::bridgeGraph(room.map, room.graph, Vec3(2, 1, 1.5), {room.b}, 5.0);
  REQUIRE(r.status == GraphBridgeStatus::Bridged);
  REQUIRE(!r.added.empty());
  CHECK(real::findPath(room.graph, room.a, room.b).status == real::PathStatus::Found);
  // The way goes round the wall end: some bridge node is north of it.
  bool north = false;
  for (std::size_t k : r.added) north = north || room.graph.node(k).p_W.y() > 4.5;
  CHECK(north);
  // Every edge the graph now holds is clear by its radius, as addNode's are (the map check is
  // the same query, so this holds exactly), and every added node is in free space.
  const double radius = room.graph.options().vehicle_radius;
  for (std::size_t k = 0; k < room.graph.size(); ++k) {
    CHECK(room.map.isSphereFree(room.graph.node(k).p_W, radius));
    for (const real::PoseEdge& e : room.graph.edges(k)) {
      CHECK(room.map.isCapsuleFree(room.graph.node(k).p_W, room.graph.node(e.to).p_W, radius));
    }
  }
  // Consecutive bridge nodes are joined to each other (the walk's rule), not only via others.
  for (std::size_t i = 1; i < r.added.size(); ++i) CHECK(room.graph.hasEdge(r.added[i - 1], r.added[i]));
  CHECK(room.graph.node(r.added.front()).time == 5.0);
}

TEST_CASE("The bridge adds nothing when the map has no way through", "[planning][bridge]") {
  SplitRoom closed(6.0);  // the wall spans the room
  const std::size_t nodes = closed.graph.size();
  const real::detail::GraphBridgeResult r = real::detail::bridgeGraph(closed.map, closed.graph, Vec3(2, 1, 1.5), {closed.b}, 5.0);
  CHECK(r.status == GraphBridgeStatus::NotConnected);
  CHECK(r.added.empty());
  CHECK(closed.graph.size() == nodes);
  CHECK(r.voxels_searched > 0);

  // Unknown space is never free: an opening the camera never saw is no way either.
  SplitRoom unseen(4.5);
  unseen.map.setBox(Aabb{Vec3(4.0, 4.2, 0), Vec3(6.0, 6, 3)}, Occupancy::Unknown);
  CHECK(real::detail::bridgeGraph(unseen.map, unseen.graph, Vec3(2, 1, 1.5), {unseen.b}, 5.0).status ==
        GraphBridgeStatus::NotConnected);
  CHECK(unseen.graph.size() == nodes);
}

TEST_CASE("The bridge leaves a connected graph alone and rejects bad input by name", "[planning][bridge]") {
  SplitRoom room(4.5);
  CHECK(real::detail::bridgeGraph(room.map, room.graph, Vec3(2, 1, 1.5), {room.a}, 5.0).status ==
        GraphBridgeStatus::AlreadyConnected);
  CHECK(real::detail::bridgeGraph(room.map, room.graph, Vec3(2, 1, 1.5), {}, 5.0).status == GraphBridgeStatus::AlreadyConnected);
  CHECK(room.graph.size() == 2);
  REQUIRE_THROWS_WITH(real::detail::bridgeGraph(room.map, room.graph, Vec3(2, 1, 1.5), {7}, 5.0),
                      "bridgeGraph target node must be < 2 (the node count), got 7");
  REQUIRE_THROWS_WITH(real::detail::bridgeGraph(room.map, room.graph, Vec3(NAN, 1, 1.5), {room.b}, 5.0),
                      Catch::Contains("bridgeGraph start_W"));
  real::detail::GraphBridgeOptions bad;
  bad.join_distance = 0.0;
  REQUIRE_THROWS_WITH(real::detail::bridgeGraph(room.map, room.graph, Vec3(2, 1, 1.5), {room.b}, 5.0, bad),
                      Catch::Contains("GraphBridgeOptions.join_distance"));
  CHECK(room.graph.size() == 2);
}

TEST_CASE("bridgeToView extends the graph to a place that sees cells no node sees", "[planning][bridge]") {
  // The SplitRoom's map with one node, west of the wall; the cells lie east of it, 6 m and more
  // from the node (beyond r_max) and behind the wall: no node can be paired with their cluster.
  SplitRoom room(4.5);
  real::PoseGraph graph;
  graph.addNode(room.map, Vec3(2, 1, 1.5), 0.0, 0.0);
  const std::vector<Vec3> cells = {Vec3(8.25, 1.05, 1.65), Vec3(8.55, 1.35, 1.65)};
  real::FrontierTarget t{1, Vec3(8.4, 1.2, 1.65), 10.0, cells};
  const real::FlatState s = [] {
    real::FlatState x;
    x.p_W = Vec3(2, 1, 1.5);
    return x;
  }();
  REQUIRE(real::planGlobal(room.map, graph, s, {t}).candidates[0].status == real::CandidateStatus::NoNodeInSight);

  const real::detail::GraphBridgeResult r = real::detail::bridgeToView(room.map, graph, Vec3(2, 1, 1.5), cells, 5.0);
  REQUIRE(r.status == GraphBridgeStatus::Bridged);
  REQUIRE(!r.added.empty());
  // The last node sees a cell within view_distance (2 m) through free space; the way went round
  // the wall's end (north of y = 4.5), and every node and edge is clear by the graph's radius.
  const Vec3 last = graph.node(r.added.back()).p_W;
  bool sees = false;
  for (const Vec3& q : cells) sees = sees || ((q - last).norm() <= 2.0 && room.map.isCapsuleFree(last, q, 0.1));
  CHECK(sees);
  bool north = false;
  for (std::size_t k : r.added) north = north || graph.node(k).p_W.y() > 4.5;
  CHECK(north);
  const double radius = graph.options().vehicle_radius;
  for (std::size_t k = 0; k < graph.size(); ++k) {
    CHECK(room.map.isSphereFree(graph.node(k).p_W, radius));
    for (const real::PoseEdge& e : graph.edges(k)) CHECK(room.map.isCapsuleFree(graph.node(k).p_W, graph.node(e.to).p_W, radius));
  }
  // Now the global planner pairs the cluster and reaches it along the new nodes.
  const real::GlobalPlanResult plan = real::planGlobal(room.map, graph, s, {t});
  REQUIRE(plan.candidates[0].status == real::CandidateStatus::Reachable);
  CHECK(plan.status == real::GlobalPlanStatus::Found);
}

TEST_CASE("bridgeToView adds nothing without a way to a view and rejects bad input by name", "[planning][bridge]") {
  SplitRoom closed(6.0);  // the wall spans the room: nothing west of it sees the east half
  real::PoseGraph graph;
  graph.addNode(closed.map, Vec3(2, 1, 1.5), 0.0, 0.0);
  const std::vector<Vec3> cells = {Vec3(8.25, 1.05, 1.65)};
  const real::detail::GraphBridgeResult r = real::detail::bridgeToView(closed.map, graph, Vec3(2, 1, 1.5), cells, 5.0);
  CHECK(r.status == GraphBridgeStatus::NotConnected);
  CHECK(r.added.empty());
  CHECK(graph.size() == 1);
  CHECK(r.voxels_searched > 0);
  CHECK(real::detail::bridgeToView(closed.map, graph, Vec3(2, 1, 1.5), {}, 5.0).status == GraphBridgeStatus::AlreadyConnected);
  REQUIRE_THROWS_WITH(real::detail::bridgeToView(closed.map, graph, Vec3(2, 1, 1.5), {Vec3(1, NAN, 1)}, 5.0),
                      Catch::Contains("bridgeToView cells_W[0]"));
  REQUIRE_THROWS_WITH(real::detail::bridgeToView(closed.map, graph, Vec3(2, 1, INFINITY), cells, 5.0),
                      Catch::Contains("bridgeToView start_W"));
  real::detail::GraphBridgeOptions bad;
  bad.view_distance = -1.0;
  REQUIRE_THROWS_WITH(real::detail::bridgeToView(closed.map, graph, Vec3(2, 1, 1.5), cells, 5.0, bad),
                      Catch::Contains("GraphBridgeOptions.view_distance"));
  CHECK(graph.size() == 1);
}

TEST_CASE("isEnclosed tells a vehicle its map walls in from one with a way out", "[planning][bridge]") {
  // A 0.3 m map, free but for a shell of occupied voxels round the cell at (3.15, 3.15, 1.35).
  real::GridMap map(Aabb{Vec3(0, 0, 0), Vec3(6, 6, 3)}, 0.3);
  map.fill(Occupancy::Free);
  const Vec3 inside(3.15, 3.15, 1.35);
  const double radius = 0.35;  // the graph's edge radius
  // Reference: the bridges' search leaves a voxel towards a face neighbour whose ball of
  // radius + 0.15 m is free; in open space it reaches far more than 200 such voxels.
  CHECK_FALSE(real::detail::isEnclosed(map, inside, radius));
  map.setBox(Aabb{Vec3(2.4, 2.4, 0.6), Vec3(3.9, 3.9, 2.1)}, Occupancy::Occupied);
  map.setBox(Aabb{Vec3(3.0, 3.0, 1.2), Vec3(3.3, 3.3, 1.5)}, Occupancy::Free);  // the vehicle's cell
  CHECK(real::detail::isEnclosed(map, inside, radius));
  // One voxel wide of free space beside it is not enough for the ball either ...
  map.setBox(Aabb{Vec3(3.3, 3.0, 1.2), Vec3(3.9, 3.3, 1.5)}, Occupancy::Free);
  CHECK(real::detail::isEnclosed(map, inside, radius));
  // ... open space beyond a neighbour is.
  map.setBox(Aabb{Vec3(2.4, 2.4, 0.6), Vec3(3.9, 3.9, 2.1)}, Occupancy::Free);
  map.setBox(Aabb{Vec3(2.1, 2.4, 0.6), Vec3(2.4, 3.9, 2.1)}, Occupancy::Occupied);  // a wall 0.6 m to -x
  CHECK_FALSE(real::detail::isEnclosed(map, inside, radius));  // the +x neighbour's 0.5 m ball is clear
  // Unknown is never free: a vehicle in a pocket of known space inside unknown is walled in.
  map.fill(Occupancy::Unknown);
  map.setBox(Aabb{Vec3(3.0, 3.0, 1.2), Vec3(3.3, 3.3, 1.5)}, Occupancy::Free);
  CHECK(real::detail::isEnclosed(map, inside, radius));
  // A free 1.8 m cube inside occupied space: the ball (0.5 m) fits round 2 x 2 x 2 voxel
  // centres of it, 8 < 200 voxels, a pocket; with pocket_voxels 5 it counts as a way out.
  map.fill(Occupancy::Occupied);
  map.setBox(Aabb{Vec3(2.1, 2.1, 0.3), Vec3(3.9, 3.9, 2.1)}, Occupancy::Free);
  CHECK(real::detail::isEnclosed(map, inside, radius));
  CHECK_FALSE(real::detail::isEnclosed(map, inside, radius, 5));
  REQUIRE_THROWS_WITH(real::detail::isEnclosed(map, inside, radius, 0), Catch::Contains("isEnclosed pocket_voxels"));
  REQUIRE_THROWS_WITH(real::detail::isEnclosed(map, Vec3(NAN, 0, 0), radius), Catch::Contains("isEnclosed p_W"));
  REQUIRE_THROWS_WITH(real::detail::isEnclosed(map, inside, -1.0), Catch::Contains("isEnclosed radius"));
}

TEST_CASE("reachableNodes counts the nodes the map connects to the vehicle", "[planning][bridge]") {
  // Reference: in the SplitRoom with an opening both nodes are connected through free space; a
  // wall across the whole room leaves the vehicle with the node on its own side only.
  SplitRoom open(4.5), closed(6.0);
  CHECK(real::detail::reachableNodes(open.map, open.graph, Vec3(2, 1, 1.5)) == 2);
  CHECK(real::detail::reachableNodes(closed.map, closed.graph, Vec3(2, 1, 1.5)) == 1);
  CHECK(real::detail::reachableNodes(closed.map, closed.graph, Vec3(8, 2, 1.5)) == 1);
  // Unknown is never free: an unseen opening connects nothing.
  SplitRoom unseen(4.5);
  unseen.map.setBox(Aabb{Vec3(4.0, 4.2, 0), Vec3(6.0, 6, 3)}, Occupancy::Unknown);
  CHECK(real::detail::reachableNodes(unseen.map, unseen.graph, Vec3(2, 1, 1.5)) == 1);
  // Walled in: the flood holds the vehicle's own voxel only, so only a node right there counts.
  closed.map.setBox(Aabb{Vec3(0, 0, 0), Vec3(4.8, 6, 3)}, Occupancy::Occupied);
  CHECK(real::detail::reachableNodes(closed.map, closed.graph, Vec3(2, 1, 1.5)) == 1);  // node a's position
  CHECK(real::detail::reachableNodes(closed.map, closed.graph, Vec3(2, 4, 1.5)) == 0);
  REQUIRE_THROWS_WITH(real::detail::reachableNodes(open.map, open.graph, Vec3(2, NAN, 1.5)), Catch::Contains("reachableNodes p_W"));
}

// The room of the tests above with two nodes west of the wall, 1.5 m apart, whose edge a
// passing obstacle removed: revalidation only removes edges, so a and a2 stay apart after the
// voxel is free again, and b east of the wall was never joined by a straight edge.
TEST_CASE("repairGraph bridges when re-joined straight edges leave every target out of reach", "[planning][bridge]") {
  SplitRoom room(4.5);
  const std::size_t a2 = room.graph.addNode(room.map, Vec3(3.5, 1, 1.5), 0.0, 2.0);
  REQUIRE(room.graph.hasEdge(room.a, a2));
  const real::Aabb obstacle{Vec3(2.5, 0.7, 1.2), Vec3(2.9, 1.3, 1.8)};  // voxel centres x 2.55, 2.85
  std::vector<real::VoxelIndex> changed;
  for (const double x : {2.55, 2.85}) {
    for (const double y : {0.75, 1.05}) {
      for (const double z : {1.35, 1.65}) changed.push_back(room.map.voxelOf(Vec3(x, y, z)));
    }
  }
  room.map.setBox(obstacle, Occupancy::Occupied);
  for (const real::VoxelIndex& v : changed) REQUIRE(room.map.occupancy(v) == Occupancy::Occupied);
  room.graph.revalidateVoxels(room.map, changed);
  REQUIRE(!room.graph.hasEdge(room.a, a2));
  room.map.setBox(obstacle, Occupancy::Free);
  const Vec3 start(2, 1, 1.5);

  SECTION("a target the straight edges reach needs no bridge") {
    const std::size_t before = room.graph.size();
    const real::detail::GraphRepairResult r = real::detail::repairGraph(room.map, room.graph, start, {a2}, 12.0, 5.0);
    CHECK(r.edges_added >= 1);
    CHECK(r.joined);
    CHECK(!r.bridge_tried);
    CHECK(room.graph.size() == before);  // no node added
    CHECK(room.graph.hasEdge(room.a, a2));
  }
  SECTION("edges re-joined inside the start's own part do not end the repair") {
    const real::detail::GraphRepairResult r = real::detail::repairGraph(room.map, room.graph, start, {room.b}, 12.0, 5.0);
    CHECK(r.edges_added >= 1);  // a - a2 again, which does not lead to b
    CHECK(r.bridge_tried);
    CHECK(r.bridge.status == GraphBridgeStatus::Bridged);
    CHECK(r.joined);
    CHECK(real::findPath(room.graph, room.a, room.b).status == real::PathStatus::Found);
  }
  SECTION("no way through the map: not joined, and said so") {
    room.map.setBox(Aabb{Vec3(4.8, 0, 0), Vec3(5.2, 6, 3)}, Occupancy::Occupied);  // close the opening
    const real::detail::GraphRepairResult r = real::detail::repairGraph(room.map, room.graph, start, {room.b}, 12.0, 5.0);
    CHECK(r.bridge_tried);
    CHECK(r.bridge.status == GraphBridgeStatus::NotConnected);
    CHECK(!r.joined);
  }
  REQUIRE_THROWS_WITH(real::detail::repairGraph(room.map, room.graph, start, {room.b}, -1.0, 5.0),
                      Catch::Contains("repairGraph radius must be finite and >= 0, got -1"));
  REQUIRE_THROWS_WITH(real::detail::repairGraph(room.map, room.graph, Vec3(NAN, 0, 0), {room.b}, 1.0, 5.0),
                      Catch::Contains("repairGraph start_W must be finite"));
}
