#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <vector>

#include <real/map/grid_map.hpp>
#include <real/planning/global_planner.hpp>

#include "fixtures.hpp"

using real::CandidateStatus;
using real::GlobalPlanStatus;
using real::Occupancy;
using real::Vec3;
using real_test::at;
using real_test::Corridor;

TEST_CASE("Global gain trades cluster size against path length as eq. 6 says",
          "[planning][global]") {
  Corridor c;
  const std::vector<real::FrontierTarget> clusters = {
      {1, Vec3(4, 3.5, 1.2), 10.0, {}},    // small, 3 m away along the graph
      {2, Vec3(19, 3.5, 1.2), 100.0, {}},  // large, 18 m away
  };
  // Hand computation: each centre pairs with the node straight below it (1.5 m, the nearest),
  // and l_tot is the distance along the corridor from x = 1.
  const double l1 = 3.0, l2 = 18.0;
  for (const double zeta : {0.05, 0.5}) {
    real::GlobalPlannerOptions o;
    o.zeta = zeta;
    const real::GlobalPlanResult plan = real::planGlobal(c.map, c.graph, at(Vec3(1, 2, 1.2)), clusters, o);
    REQUIRE(plan.status == GlobalPlanStatus::Found);
    REQUIRE(plan.candidates.size() == 2);
    const double g1 = 10.0 * std::exp(-zeta * l1), g2 = 100.0 * std::exp(-zeta * l2);
    // Lengths are sums of at most 18 unit edges: exact to rounding.
    CHECK(plan.candidates[0].path_length == Approx(l1).margin(1e-9));
    CHECK(plan.candidates[1].path_length == Approx(l2).margin(1e-9));
    CHECK(plan.candidates[0].node == 3);
    CHECK(plan.candidates[1].node == 18);
    CHECK(plan.candidates[0].sight_length == Approx(1.5));
    CHECK(plan.candidates[0].gain == Approx(g1).epsilon(1e-12));
    CHECK(plan.candidates[1].gain == Approx(g2).epsilon(1e-12));
    // zeta = 0.05: 8.6 vs 40.7, the large cluster; zeta = 0.5: 2.2 vs 0.012, the near one.
    const int expected = g1 > g2 ? 1 : 2;
    CHECK(expected == (zeta == 0.05 ? 2 : 1));
    CHECK(plan.target_cluster_id == expected);
    const std::size_t n_w = expected == 1 ? 3 : 18;
    CHECK(plan.path.nodes.back() == n_w);
    CHECK(plan.path.waypoints_W.front() == Vec3(1, 2, 1.2));
    CHECK(plan.path.waypoints_W.back() == c.graph.node(n_w).p_W);
    for (std::size_t i = 1; i < plan.path.waypoints_W.size(); ++i) {  // every straight edge is clear
      CHECK(c.map.isCapsuleFree(plan.path.waypoints_W[i - 1], plan.path.waypoints_W[i], c.graph.options().vehicle_radius));
    }
    CHECK(plan.final_yaw == Approx(std::atan2(1.5, 0.0)));  // the centres sit at +y
  }
}

TEST_CASE("Pairing takes the nearest node with line of sight, even if the centre is unknown",
          "[planning][global]") {
  real::GridMap map(real::Aabb{Vec3(0, 0, 0), Vec3(10, 6, 2.4)}, 0.3);
  map.fill(Occupancy::Free);
  map.setBox(real::Aabb{Vec3(4.5, 0.0, 0.0), Vec3(5.1, 3.0, 2.4)}, Occupancy::Occupied);  // wall
  map.setBox(real::Aabb{Vec3(8.7, 0.0, 0.0), Vec3(10, 2.0, 2.4)}, Occupancy::Unknown);    // pocket
  real::PoseGraph g;
  g.addNode(map, Vec3(4, 1, 1.2), 0.0, 0.0);    // 0: 2 m from the centre, but behind the wall
  g.addNode(map, Vec3(4, 4.5, 1.2), 0.0, 1.0);  // 1: round the wall's end
  g.addNode(map, Vec3(6, 4.5, 1.2), 0.0, 2.0);  // 2: 3.5 m from the centre, clear view
  REQUIRE(g.hasEdge(0, 1));
  REQUIRE(g.hasEdge(1, 2));
  const real::FrontierTarget behind{7, Vec3(6, 1, 1.2), 50.0, {}};
  const real::FrontierTarget in_unknown{8, Vec3(8.85, 1.0, 1.2), 50.0, {}};  // 0.15 m deep

  real::GlobalPlanResult plan = real::planGlobal(map, g, at(Vec3(4, 1, 1.2)), {behind, in_unknown});
  REQUIRE(plan.status == GlobalPlanStatus::Found);
  CHECK(plan.candidates[0].node == 2);
  CHECK(plan.candidates[0].sight_length == Approx(3.5));
  CHECK(plan.candidates[0].path_length == Approx(3.5 + 2.0));
  // The unknown centre: node 2 sees it once the last 0.45 m are left unchecked.
  CHECK(plan.candidates[1].status == CandidateStatus::Reachable);
  CHECK(plan.candidates[1].node == 2);

  real::GlobalPlannerOptions strict;
  strict.sight_stop_distance = 0.0;  // now the sight line must reach into unknown space
  plan = real::planGlobal(map, g, at(Vec3(4, 1, 1.2)), {behind, in_unknown}, strict);
  CHECK(plan.candidates[0].status == CandidateStatus::Reachable);
  CHECK(plan.candidates[1].status == CandidateStatus::NoNodeInSight);
}

TEST_CASE("A cluster whose centre no node sees is paired through a member cell in view",
          "[planning][global]") {
  Corridor c;
  // A solid block at the corridor's side; the cluster's centre lies 0.5 m inside it (the mean
  // of cells wrapped round the block), its cells on the block's free face.
  c.map.setBox(real::Aabb{Vec3(9, 3, 0), Vec3(11, 4, 2.4)}, Occupancy::Occupied);
  real::FrontierTarget t{3, Vec3(10, 3.5, 1.2), 20.0, {}};
  const real::FlatState s = at(Vec3(1, 2, 1.2));
  real::GlobalPlanResult plan = real::planGlobal(c.map, c.graph, s, {t});
  REQUIRE(plan.candidates[0].status == CandidateStatus::NoNodeInSight);  // the paper's rule

  t.sight_points_W = {Vec3(9.45, 2.85, 1.2), Vec3(10.05, 2.85, 1.2), Vec3(10.65, 2.85, 1.2)};
  plan = real::planGlobal(c.map, c.graph, s, {t});
  REQUIRE(plan.status == GlobalPlanStatus::Found);
  const real::GlobalCandidate& k = plan.candidates[0];
  REQUIRE(k.status == CandidateStatus::Reachable);
  // Reference: the paired node is within r_max of the point it sees and has a clear sight line
  // to it, and that point is one of the sight points; the node nearest to the centre that can
  // see any sight point is x = 10 (1.5 m below the centre), which sees (10.05, 2.85) 0.85 m away.
  CHECK(c.graph.node(k.node).p_W.isApprox(Vec3(10, 2, 1.2)));
  CHECK(k.seen_W.isApprox(Vec3(10.05, 2.85, 1.2)));
  CHECK(k.sight_length == Approx((Vec3(10.05, 2.85, 1.2) - Vec3(10, 2, 1.2)).norm()));
  CHECK(real::detail::hasLineOfSight(c.map, c.graph.node(k.node).p_W, k.seen_W, 0.1, 0.0));
  CHECK(k.path_length == Approx(9.0));  // x = 1 to x = 10 along the corridor nodes
  CHECK(plan.final_yaw == Approx(std::atan2(0.85, 0.05)));  // faces the point seen

  real::GlobalPlannerOptions none;
  none.sight_point_nodes = 0;  // no node tries sight points: back to the paper's rule
  CHECK(real::planGlobal(c.map, c.graph, s, {t}, none).candidates[0].status == CandidateStatus::NoNodeInSight);
  none.sight_point_nodes = -1;
  CHECK_THROWS_WITH(none.validate(), Catch::Contains("GlobalPlannerOptions.sight_point_nodes must be >= 0, got -1"));
}

TEST_CASE("A large cluster whose centre is beyond r_max of every node is paired through its cells",
          "[planning][global]") {
  // A free strip y < 7.2 with nodes along y = 2, and an unknown room beyond it: the cluster's
  // cells line the room's edge, its centre lies 8 m into the room, 13 m from the nearest node
  // (r_max 6 m). The nodes round the cells see them; those round the centre are none.
  real::GridMap map(real::Aabb{Vec3(0, 0, 0), Vec3(12, 24, 2.4)}, 0.3);
  map.fill(Occupancy::Free);
  map.setBox(real::Aabb{Vec3(0, 7.2, 0), Vec3(12, 24, 2.4)}, Occupancy::Unknown);
  real::PoseGraph g;
  for (int x = 1; x <= 10; ++x) g.addNode(map, Vec3(x, 2, 1.2), 0.0, x);
  real::FrontierTarget room{4, Vec3(6, 15, 1.2), 200.0, {}};
  const real::FlatState s = at(Vec3(1, 2, 1.2));
  REQUIRE(g.nodesWithin(room.centre_W, g.options().r_max).empty());
  REQUIRE(real::planGlobal(map, g, s, {room}).candidates[0].status == CandidateStatus::NoNodeInSight);

  room.sight_points_W = {Vec3(2.55, 7.05, 1.2), Vec3(6.15, 7.05, 1.2), Vec3(9.45, 7.05, 1.2)};
  const real::GlobalPlanResult plan = real::planGlobal(map, g, s, {room});
  REQUIRE(plan.status == GlobalPlanStatus::Found);
  const real::GlobalCandidate& k = plan.candidates[0];
  REQUIRE(k.status == CandidateStatus::Reachable);
  // Reference: the node nearest to any cell is x = 6 (5.05 m below (6.15, 7.05); x = 3 and 9 are
  // 5.07 m from theirs), whose sight line to it runs through free space.
  CHECK(g.node(k.node).p_W.isApprox(Vec3(6, 2, 1.2)));
  CHECK(k.seen_W.isApprox(Vec3(6.15, 7.05, 1.2)));
  CHECK(k.sight_length == Approx((Vec3(6.15, 7.05, 1.2) - Vec3(6, 2, 1.2)).norm()));
  CHECK(k.path_length == Approx(5.0));  // x = 1 to x = 6 along the nodes
}

TEST_CASE("Global planner reports unreachable clusters, exploration finished and a lost start",
          "[planning][global]") {
  real::GridMap map(real::Aabb{Vec3(0, 0, 0), Vec3(12, 4, 2.4)}, 0.3);
  map.fill(Occupancy::Free);
  map.setBox(real::Aabb{Vec3(5.7, 0.0, 0.0), Vec3(6.3, 4.0, 2.4)}, Occupancy::Occupied);  // sealed
  real::PoseGraph g;
  for (double x : {1.0, 3.0, 5.0, 7.0, 9.0, 11.0}) g.addNode(map, Vec3(x, 2, 1.2), 0.0, x);
  const real::FrontierTarget near{1, Vec3(3, 3, 1.2), 5.0, {}};
  const real::FrontierTarget sealed{2, Vec3(9, 3, 1.2), 500.0, {}};  // huge but behind the wall

  real::GlobalPlanResult plan = real::planGlobal(map, g, at(Vec3(1, 2, 1.2)), {sealed, near});
  REQUIRE(plan.status == GlobalPlanStatus::Found);
  CHECK(plan.candidates[0].status == CandidateStatus::Unreachable);
  CHECK(plan.candidates[0].gain == 0.0);
  CHECK(plan.target_cluster_id == 1);

  plan = real::planGlobal(map, g, at(Vec3(1, 2, 1.2)), {sealed});
  CHECK(plan.status == GlobalPlanStatus::NoReachableCluster);
  plan = real::planGlobal(map, g, at(Vec3(1, 2, 1.2)), {});
  CHECK(plan.status == GlobalPlanStatus::NoReachableCluster);
  CHECK(plan.candidates.empty());
  map.setBox(real::Aabb{Vec3(0, 0, 0), Vec3(2, 4, 2.4)}, Occupancy::Unknown);
  plan = real::planGlobal(map, g, at(Vec3(0.5, 2, 1.2)), {near});
  CHECK(plan.status == GlobalPlanStatus::StartNotConnected);
}

TEST_CASE("One Dijkstra and one A star per cluster give the same plan", "[planning][global]") {
  const real_test::OpenSpace map(real::Aabb{Vec3(0, 0, 0), Vec3(30, 30, 3)});
  std::mt19937 rng(99);
  real::PoseGraphOptions go;
  go.r_max = 3.0;
  real::PoseGraph g(go);
  for (const Vec3& p : real_test::randomPoints(rng, 400, Vec3(1, 1, 1), Vec3(29, 29, 2))) {
    g.addNode(map, p, 0.0, 0.0);
  }
  std::vector<real::FrontierTarget> clusters;
  int id = 0;
  std::uniform_real_distribution<double> size(1.0, 200.0);
  for (const Vec3& p : real_test::randomPoints(rng, 30, Vec3(1, 1, 1), Vec3(29, 29, 2))) {
    clusters.push_back({id++, p, size(rng), {}});
  }
  real::GlobalPlannerOptions a, b;
  a.search = real::GlobalSearch::SingleDijkstra;
  b.search = real::GlobalSearch::AStarPerCluster;
  const real::FlatState s = at(g.node(0).p_W);
  const real::GlobalPlanResult pa = real::planGlobal(map, g, s, clusters, a);
  const real::GlobalPlanResult pb = real::planGlobal(map, g, s, clusters, b);
  REQUIRE(pa.status == GlobalPlanStatus::Found);
  REQUIRE(pb.status == GlobalPlanStatus::Found);
  std::size_t reachable = 0;
  for (std::size_t w = 0; w < clusters.size(); ++w) {
    REQUIRE(pa.candidates[w].status == pb.candidates[w].status);
    if (pa.candidates[w].status != CandidateStatus::Reachable) continue;
    ++reachable;
    CHECK(pa.candidates[w].path_length == Approx(pb.candidates[w].path_length).margin(1e-9));
  }
  CHECK(reachable > 10);
  CHECK(pa.target_cluster_id == pb.target_cluster_id);
  CHECK(pa.path.length == Approx(pb.path.length).margin(1e-9));
}

TEST_CASE("Global planner rejects bad input naming it", "[planning][global]") {
  Corridor c;
  const real::FlatState s = at(Vec3(1, 2, 1.2));
  REQUIRE_THROWS_WITH(real::planGlobal(c.map, c.graph, s, {{4, Vec3(NAN, 0, 0), 1.0, {}}}),
                      Catch::Contains("FrontierTarget 4 centre_W must be finite"));
  REQUIRE_THROWS_WITH(real::planGlobal(c.map, c.graph, s, {{5, Vec3(3, 3, 1), 0.0, {}}}),
                      Catch::Contains("FrontierTarget 5 size must be > 0, got 0"));
  real::GlobalPlannerOptions o;
  o.zeta = -1.0;
  REQUIRE_THROWS_WITH(real::planGlobal(c.map, c.graph, s, {}, o),
                      Catch::Contains("GlobalPlannerOptions.zeta must be >= 0, got -1"));
  real::FlatState bad = s;
  bad.yaw = NAN;
  REQUIRE_THROWS_WITH(real::planGlobal(c.map, c.graph, bad, {}),
                      Catch::Contains("planGlobal current.yaw must be finite"));
}


// The sight line's ball pre-checks only ever answer what the capsule would: over random maps
// of free, occupied and unknown voxels and random segments, hasLineOfSight equals the capsule
// (or, closer than `stop`, the ball at the node) exactly, for lines that pass and lines that fail.
TEST_CASE("Line of sight gives exactly the capsule's answer", "[planning][global]") {
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  real::GridMap map(real::Aabb{Vec3(0, 0, 0), Vec3(9, 9, 3)}, 0.3);
  map.fill(Occupancy::Free);
  for (int k = 0; k < 40; ++k) {  // small boxes, occupied or unknown
    const Vec3 lo(8.5 * u(rng), 8.5 * u(rng), 2.5 * u(rng));
    map.setBox(real::Aabb{lo, lo + Vec3(0.3 + u(rng), 0.3 + u(rng), 0.3 + u(rng))},
               k % 2 == 0 ? Occupancy::Occupied : Occupancy::Unknown);
  }
  int free = 0, blocked = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const Vec3 p(9 * u(rng), 9 * u(rng), 3 * u(rng));
    const Vec3 c(9 * u(rng), 9 * u(rng), 3 * u(rng));
    const double radius = 0.3 * u(rng), stop = trial % 3 == 0 ? 0.0 : 0.45;
    const Vec3 d = c - p;
    const bool expected = d.norm() <= stop ? map.isSphereFree(p, radius)
                                           : map.isCapsuleFree(p, c - d * (stop / d.norm()), radius);
    REQUIRE(real::detail::hasLineOfSight(map, p, c, radius, stop) == expected);
    (expected ? free : blocked)++;
  }
  CHECK(free > 100);     // both answers are exercised
  CHECK(blocked > 100);
}

TEST_CASE("With an elevation limit a floor cluster pairs with a node that has it in view", "[planning][global]") {
  // Frontier on the floor at x = 10 is in line of sight from the node right above it (0.9 m up)
  // but 90 degrees below the horizontal, outside a level camera's view; the nearest nodes
  // within 33.75 degrees (half of Table I's 67.5 degree vertical FoV) are 2 m away.
  Corridor c;
  const real::FrontierTarget floor{5, Vec3(10, 2, 0.3), 20.0, {}};
  const real::FlatState s = at(Vec3(1, 2, 1.2));
  const real::GlobalPlanResult plain = real::planGlobal(c.map, c.graph, s, {floor});
  REQUIRE(plain.status == GlobalPlanStatus::Found);
  CHECK(plain.candidates[0].node == 9);  // x = 10, straight above

  real::GlobalPlannerOptions in_view;
  in_view.sight_elevation_limit = 0.5890486225480862;
  const real::GlobalPlanResult viewed = real::planGlobal(c.map, c.graph, s, {floor}, in_view);
  REQUIRE(viewed.status == GlobalPlanStatus::Found);
  const real::GlobalCandidate& k = viewed.candidates[0];
  const Vec3 d = floor.centre_W - c.graph.node(k.node).p_W;
  CHECK(std::abs(std::atan2(d.z(), std::hypot(d.x(), d.y()))) <= *in_view.sight_elevation_limit);
  CHECK(std::abs(d.x()) == Approx(2.0));  // the nearest in view (x = 8 or 12), not x = 11 at 1 m
  CHECK(k.sight_length == Approx(std::hypot(2.0, 0.9)));
  CHECK(k.path_length == Approx(7.0));  // x = 1 to x = 8 along the nodes
  // No node in view within r_max: the nearest with line of sight still pairs, as without a limit.
  in_view.sight_elevation_limit = 0.1;  // in view from 9 m away or more, beyond r_max = 6 m
  const real::GlobalPlanResult fallback = real::planGlobal(c.map, c.graph, s, {floor}, in_view);
  CHECK(fallback.candidates[0].node == 9);
  CHECK(fallback.candidates[0].status == CandidateStatus::Reachable);
  in_view.sight_elevation_limit = 0.0;
  CHECK_THROWS_WITH(in_view.validate(),
                    Catch::Contains("GlobalPlannerOptions.sight_elevation_limit must be in (0, pi/2], got 0"));
}
