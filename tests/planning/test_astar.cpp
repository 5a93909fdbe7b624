#include <catch2/catch.hpp>

#include <limits>
#include <random>
#include <vector>

#include <real/planning/astar.hpp>

#include "fixtures.hpp"

using real::Vec3;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// Reference: textbook O(N^2) Dijkstra without a heap over the same adjacency, from an extra
/// virtual node N joined by `links` (or from node `start` when links is empty).
std::vector<double> referenceDijkstra(const real::PoseGraph& g, std::size_t start,
                                      const std::vector<real::PoseEdge>& links) {
  const std::size_t n = g.size();
  std::vector<double> d(n, kInf);
  std::vector<bool> done(n, false);
  if (links.empty()) {
    d[start] = 0.0;
  } else {
    for (const auto& e : links) d[e.to] = std::min(d[e.to], e.length);
  }
  for (;;) {
    std::size_t u = n;
    for (std::size_t i = 0; i < n; ++i)
      if (!done[i] && d[i] < kInf && (u == n || d[i] < d[u])) u = i;
    if (u == n) break;
    done[u] = true;
    for (const auto& e : g.edges(u)) d[e.to] = std::min(d[e.to], d[u] + e.length);
  }
  return d;
}

/// A path is valid when it starts and ends where asked, consecutive nodes share an edge, and
/// its length is the sum of those edges.
void requireValidPath(const real::PoseGraph& g, const real::GraphPath& p, std::size_t goal) {
  REQUIRE(p.status == real::PathStatus::Found);
  REQUIRE(!p.nodes.empty());
  CHECK(p.nodes.back() == goal);
  double sum = 0.0;
  for (std::size_t i = 1; i < p.nodes.size(); ++i) {
    REQUIRE(g.hasEdge(p.nodes[i - 1], p.nodes[i]));
    sum += (g.node(p.nodes[i - 1]).p_W - g.node(p.nodes[i]).p_W).norm();
  }
  if (p.waypoints_W.size() == p.nodes.size() + 1) {  // a free start position comes first
    sum += (p.waypoints_W[0] - g.node(p.nodes[0]).p_W).norm();
  }
  // Sums of at most a few hundred edge lengths of <= 3 m: rounding stays far below 1e-9.
  CHECK(p.length == Approx(sum).margin(1e-9));
}

/// A random geometric graph: points in a 20 x 20 x 3 m box, edges up to r_max = 2.5 m, so that
/// some seeds leave several components (unreachable goals).
real::PoseGraph randomGraph(std::mt19937& rng, std::size_t n, const real_test::OpenSpace& map) {
  real::PoseGraphOptions o;
  o.r_max = 2.5;
  o.vehicle_radius = 0.2;
  real::PoseGraph g(o);
  for (const Vec3& p : real_test::randomPoints(rng, n, Vec3(1, 1, 0.7), Vec3(19, 19, 2.3))) {
    g.addNode(map, p, 0.0, 0.0);
  }
  return g;
}

}  // namespace

TEST_CASE("A star cost equals Dijkstra on random graphs and its path is valid edge by edge",
          "[planning][astar]") {
  const real_test::OpenSpace map(real::Aabb{Vec3(0, 0, 0), Vec3(20, 20, 3)});
  std::mt19937 rng(20211);
  std::size_t found = 0, unreachable = 0;
  for (int trial = 0; trial < 8; ++trial) {
    const real::PoseGraph g = randomGraph(rng, 250, map);
    std::uniform_int_distribution<std::size_t> pick(0, g.size() - 1);
    for (int q = 0; q < 10; ++q) {
      const std::size_t s = pick(rng), t = pick(rng);
      const std::vector<double> ref = referenceDijkstra(g, s, {});
      const real::GraphPath p = real::findPath(g, s, t);
      if (ref[t] == kInf) {
        CHECK(p.status == real::PathStatus::Unreachable);
        ++unreachable;
        continue;
      }
      requireValidPath(g, p, t);
      CHECK(p.nodes.front() == s);
      CHECK(p.length == Approx(ref[t]).margin(1e-9));  // both sum the same doubles
      ++found;
    }
  }
  // The seed must exercise both outcomes, or the test proves less than it claims.
  CHECK(found > 40);
  CHECK(unreachable > 0);
}

TEST_CASE("A star from a free position through its links matches Dijkstra", "[planning][astar]") {
  const real_test::OpenSpace map(real::Aabb{Vec3(0, 0, 0), Vec3(20, 20, 3)});
  std::mt19937 rng(77);
  const real::PoseGraph g = randomGraph(rng, 300, map);
  for (const Vec3& start : real_test::randomPoints(rng, 20, Vec3(1, 1, 1), Vec3(19, 19, 2))) {
    const std::vector<real::PoseEdge> links = g.connectPosition(map, start);
    if (links.empty()) continue;
    const std::vector<double> ref = referenceDijkstra(g, 0, links);
    const real::ShortestPathTree tree = real::shortestPathTree(g, start, links);
    for (std::size_t t = 0; t < g.size(); t += 7) {
      const real::GraphPath p = real::findPathFrom(g, start, links, t);
      if (ref[t] == kInf) {
        CHECK(p.status == real::PathStatus::Unreachable);
        CHECK_FALSE(tree.reachable(t));
        continue;
      }
      requireValidPath(g, p, t);
      CHECK(p.waypoints_W.front() == start);
      CHECK(p.length == Approx(ref[t]).margin(1e-9));
      CHECK(tree.distance(t) == Approx(ref[t]).margin(1e-9));
      requireValidPath(g, tree.pathTo(g, t), t);
    }
  }
}

TEST_CASE("Dijkstra stopped at its targets reports exact costs for them", "[planning][astar]") {
  const real_test::OpenSpace map(real::Aabb{Vec3(0, 0, 0), Vec3(20, 20, 3)});
  std::mt19937 rng(5);
  const real::PoseGraph g = randomGraph(rng, 300, map);
  const Vec3 start = g.node(0).p_W;
  const auto links = g.connectPosition(map, start);
  const std::vector<double> ref = referenceDijkstra(g, 0, links);
  const std::vector<std::size_t> targets = {3, 10, 42};
  const real::ShortestPathTree tree = real::shortestPathTree(g, start, links, targets);
  for (std::size_t t : targets) {
    if (ref[t] == kInf) {
      CHECK_FALSE(tree.reachable(t));
    } else {
      CHECK(tree.distance(t) == Approx(ref[t]).margin(1e-9));
    }
  }
  // Whatever else it reports is exact too (settled nodes only).
  for (std::size_t k = 0; k < g.size(); ++k) {
    if (tree.reachable(k)) CHECK(tree.distance(k) == Approx(ref[k]).margin(1e-9));
  }
}

TEST_CASE("A star handles one node, no links, and rejects bad indices", "[planning][astar]") {
  const real_test::OpenSpace map(real::Aabb{Vec3(0, 0, 0), Vec3(10, 10, 3)});
  real::PoseGraph g;
  g.addNode(map, Vec3(2, 2, 1), 0.0, 0.0);
  const real::GraphPath self = real::findPath(g, 0, 0);
  REQUIRE(self.status == real::PathStatus::Found);
  CHECK(self.length == 0.0);
  CHECK(self.nodes == std::vector<std::size_t>{0});
  CHECK(real::findPathFrom(g, Vec3(3, 3, 1), {}, 0).status == real::PathStatus::Unreachable);
  // A free start on the node itself is not repeated as a zero-length first segment.
  const real::GraphPath on = real::findPathFrom(g, Vec3(2, 2, 1), g.connectPosition(map, Vec3(2, 2, 1)), 0);
  REQUIRE(on.status == real::PathStatus::Found);
  CHECK(on.waypoints_W == std::vector<Vec3>{Vec3(2, 2, 1)});
  REQUIRE_THROWS_WITH(real::findPath(g, 0, 1),
                      Catch::Contains("PoseGraph.node index must be < 1 (the node count), got 1"));
  REQUIRE_THROWS_WITH(real::findPathFrom(g, Vec3(NAN, 0, 0), {}, 0),
                      Catch::Contains("findPathFrom start_p_W must be finite"));
}
