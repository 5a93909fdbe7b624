#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <vector>

#include <real/map/grid_map.hpp>
#include <real/planning/loop_closing.hpp>

#include "fixtures.hpp"

using real::LoopCandidateVerdict;
using real::LoopClosingStatus;
using real::Occupancy;
using real::Vec3;

namespace {

constexpr double kPi = 3.14159265358979323846;

/// A 12 x 12 m room with a 6 x 6 m block in the middle; nodes every metre around the block on
/// the square with corners (1.5, 1.5) and (10.5, 10.5), heading along the loop. The first side
/// carries yaws 0.1 (i - 4) for i = 0 ... 8, so exactly one node matches a given heading best.
/// Node K = 38 is the second pass at (3.5, 1.5), 38 m of flight after node 0.
struct LoopAroundBlock {
  real::GridMap map{real::Aabb{Vec3(0, 0, 0), Vec3(12, 12, 2.4)}, 0.3};
  real::PoseGraph graph;
  static Vec3 onLoop(int s) {
    const double a = s % 36;
    if (a < 9) return Vec3(1.5 + a, 1.5, 1.2);
    if (a < 18) return Vec3(10.5, 1.5 + (a - 9), 1.2);
    if (a < 27) return Vec3(10.5 - (a - 18), 10.5, 1.2);
    return Vec3(1.5, 10.5 - (a - 27), 1.2);
  }
  static double yawOnLoop(int s) {
    const int a = s % 36;
    if (a < 9) return 0.1 * (a - 4);
    if (a < 18) return kPi / 2;
    if (a < 27) return kPi;
    return -kPi / 2;
  }
  explicit LoopAroundBlock(int last = 38, double last_yaw = 0.12) {
    map.fill(Occupancy::Free);
    map.setBox(real::Aabb{Vec3(3, 3, 0), Vec3(9, 9, 2.4)}, Occupancy::Occupied);
    for (int s = 0; s < last; ++s) graph.addNode(map, onLoop(s), s < 36 ? yawOnLoop(s) : 0.0, s);
    graph.addNode(map, onLoop(last), last_yaw, last);
  }
};

const real::LoopCandidate& candidate(const real::LoopClosingResult& lc, std::size_t node) {
  for (const auto& c : lc.candidates)
    if (c.node == node) return c;
  FAIL("node " << node << " is not a candidate");
  return lc.candidates.front();
}

}  // namespace

TEST_CASE("Loop closing around a block matches a hand computation of eq. 7 to 9",
          "[planning][loop]") {
  LoopAroundBlock scene;
  const std::size_t K = 38;
  real::LoopClosingSelector selector;  // v_max 1.5: tau = 1 / (0.03 + 0.02) = 20, kappa = 0.35
  REQUIRE(selector.options().tau() == Approx(20.0));
  REQUIRE(selector.options().kappa() == Approx(0.35));
  const real::LoopClosingResult lc = selector.evaluate(scene.graph, K);
  REQUIRE(lc.status == LoopClosingStatus::Found);
  // By hand: within 6 m of (3.5, 1.5) are nodes 0 ... 8 (first side, x <= 9.5), 31 ... 35
  // (x = 1.5, y <= 1.5 + sqrt(32) = 7.16) and 36, 37. Only 0 ... 8 are more than tau = 20 nodes back; their
  // f = exp(-|0.12 - 0.1 (i - 4)|) > 0.35 for all, largest at i = 5 (difference 0.02).
  CHECK(lc.target_node == 5);
  CHECK(lc.target_yaw == Approx(0.1));
  std::vector<std::size_t> nodes;
  for (const auto& c : lc.candidates) nodes.push_back(c.node);
  std::vector<std::size_t> expected = {0, 1, 2, 3, 4, 5, 6, 7, 8, 31, 32, 33, 34, 35, 36, 37};
  CHECK(nodes == expected);
  for (std::size_t i = 0; i <= 8; ++i) {
    const auto& c = candidate(lc, i);
    CHECK(c.likelihood == Approx(std::exp(-std::abs(0.12 - 0.1 * (static_cast<double>(i) - 4)))));
    CHECK(c.verdict == LoopCandidateVerdict::Accepted);
  }
  for (std::size_t i = 31; i <= 37; ++i) {
    CHECK(candidate(lc, i).likelihood == 0.0);
    CHECK(candidate(lc, i).verdict == LoopCandidateVerdict::GeodesicallyNear);
  }
  // The path is an A* path over the graph from n_K to n_LC*.
  REQUIRE(lc.path.status == real::PathStatus::Found);
  CHECK(lc.path.nodes.front() == K);
  CHECK(lc.path.nodes.back() == 5);
  CHECK(lc.path.length == Approx(3.0));  // straight along the first side
}

TEST_CASE("A yaw difference lowers the likelihood and can drop a node below kappa",
          "[planning][loop]") {
  // Heading 0.12 + 1.2 at K: node 5 (yaw 0.1) now differs by 1.22 rad, f = 0.295 < 0.35.
  LoopAroundBlock turned(38, 0.12 + 1.2);
  const real::LoopClosingResult lc = real::LoopClosingSelector().evaluate(turned.graph, 38);
  REQUIRE(lc.status == LoopClosingStatus::Found);
  // Now node 8 (yaw 0.4) is closest in yaw: difference 0.92, f = exp(-0.92) = 0.40 > 0.35.
  CHECK(lc.target_node == 8);
  CHECK(candidate(lc, 5).likelihood == Approx(std::exp(-1.22)));
  CHECK(candidate(lc, 5).verdict == LoopCandidateVerdict::BelowThreshold);
  // f falls monotonically with the yaw difference, and the difference is wrapped.
  double previous = 2.0;
  for (double d = 0.0; d < kPi; d += 0.1) {
    const double f = real::loopLikelihood(40, d, 0, 0.0, 20.0);
    CHECK(f < previous);
    previous = f;
  }
  CHECK(real::loopLikelihood(40, kPi - 0.05, 0, -kPi + 0.05, 20.0) == Approx(std::exp(-0.1)));
  CHECK(real::loopLikelihood(20, 0.0, 0, 0.0, 20.0) == 0.0);  // H(0) = 0
  CHECK(real::loopLikelihood(21, 0.0, 0, 0.0, 20.0) == 1.0);
}

TEST_CASE("Geodesically near nodes are never chosen", "[planning][loop]") {
  // A random walk in open space that keeps returning near its own recent nodes with the same
  // heading: the perfect loop if only distance and yaw counted.
  const real_test::OpenSpace map(real::Aabb{Vec3(0, 0, 0), Vec3(14, 14, 3)});
  real::PoseGraph g;
  real::LoopClosingSelector selector;
  const double tau = selector.options().tau();
  std::mt19937 rng(4);
  std::normal_distribution<double> step(0.0, 0.7);
  Vec3 p(7, 7, 1.5);
  std::size_t found = 0;
  for (int k = 0; k < 300; ++k) {
    p += Vec3(step(rng), step(rng), 0.0);
    p = p.cwiseMax(Vec3(1, 1, 1.5)).cwiseMin(Vec3(13, 13, 1.5));
    const std::size_t K = g.addNode(map, p, 0.0, k);
    const real::LoopClosingResult lc = selector.evaluate(g, K);
    for (const auto& c : lc.candidates) {
      if (c.verdict == LoopCandidateVerdict::Accepted) CHECK(static_cast<double>(K - c.node) > tau);
    }
    if (lc.status == LoopClosingStatus::Found) {
      ++found;
      CHECK(static_cast<double>(K - lc.target_node) > tau);
    }
  }
  CHECK(found > 100);  // closures do happen, or the check above proved nothing
}

TEST_CASE("With loop closing off nothing is chosen", "[planning][loop]") {
  LoopAroundBlock scene;
  real::LoopClosingOptions off;
  off.enabled = false;
  real::LoopClosingSelector selector(off);
  const real::LoopClosingResult lc = selector.select(scene.graph, 38);
  CHECK(lc.status == LoopClosingStatus::Disabled);
  CHECK(lc.candidates.empty());
  CHECK(lc.path.nodes.empty());
  CHECK(selector.closedTargets().empty());
}

TEST_CASE("The same loop is not closed again and again", "[planning][loop]") {
  LoopAroundBlock scene;
  real::LoopClosingSelector selector;
  REQUIRE(selector.select(scene.graph, 38).status == LoopClosingStatus::Found);
  // The vehicle flies to node 5 and hovers there, adding nodes 39 ... 60 with node 5's yaw.
  for (int k = 39; k <= 60; ++k) {
    const std::size_t K = scene.graph.addNode(scene.map, Vec3(6.5, 1.5, 1.2), 0.1, k);
    const real::LoopClosingResult lc = selector.select(scene.graph, K);
    if (K - 38 <= 20) {
      CHECK(lc.status == LoopClosingStatus::Refractory);
    } else {
      // Nodes 0 ... 8 lie within tau of the target 5, node 38 is the closure's other end, and
      // nodes 39 ... are geodesically near: nothing left.
      CHECK(lc.status == LoopClosingStatus::NoCandidate);
      CHECK(candidate(lc, 5).verdict == LoopCandidateVerdict::AlreadyClosed);
      CHECK(candidate(lc, 38).verdict == LoopCandidateVerdict::AlreadyClosed);
    }
  }
  CHECK(selector.closedTargets() == std::vector<std::size_t>{5});
  // Without the guard the hovering would close to node 5 again at once.
  real::LoopClosingOptions unguarded;
  unguarded.suppress_repeats = false;
  const real::LoopClosingResult again = real::LoopClosingSelector(unguarded).evaluate(scene.graph, 60);
  CHECK(again.status == LoopClosingStatus::Found);
}

TEST_CASE("Loop closing reports unreachable candidates and rejects bad options",
          "[planning][loop]") {
  // Two nodes 3 m apart with a wall between: physically near, far in index, not connected.
  real::GridMap map(real::Aabb{Vec3(0, 0, 0), Vec3(16, 4, 2.4)}, 0.3);
  map.fill(Occupancy::Free);
  map.setBox(real::Aabb{Vec3(3.6, 0, 0), Vec3(4.4, 4, 2.4)}, Occupancy::Occupied);
  real::PoseGraph g;
  g.addNode(map, Vec3(2.5, 2, 1.2), 0.0, 0.0);
  for (int k = 1; k <= 30; ++k) g.addNode(map, Vec3(14, 2, 1.2), 0.0, k);  // beyond r_max
  g.addNode(map, Vec3(5.5, 2, 1.2), 0.0, 31.0);
  const real::LoopClosingResult lc = real::LoopClosingSelector().evaluate(g, 31);
  CHECK(lc.status == LoopClosingStatus::Unreachable);
  CHECK(candidate(lc, 0).verdict == LoopCandidateVerdict::Accepted);

  real::LoopClosingOptions bad;
  bad.v_max = 0.0;
  REQUIRE_THROWS_WITH(real::LoopClosingSelector(bad),
                      Catch::Contains("LoopClosingOptions.v_max must be > 0, got 0"));
  bad = {};
  bad.tau_slope = 0.0;
  bad.tau_offset = 0.0;
  REQUIRE_THROWS_WITH(real::LoopClosingSelector(bad),
                      Catch::Contains("LoopClosingOptions.tau_slope * v_max + tau_offset must be > 0"));
  bad = {};
  bad.kappa_offset = NAN;
  REQUIRE_THROWS_WITH(real::LoopClosingSelector(bad),
                      Catch::Contains("LoopClosingOptions.kappa_offset must be finite"));
  REQUIRE_THROWS_WITH(real::LoopClosingSelector().evaluate(g, 99),
                      Catch::Contains("PoseGraph.node index must be < 32"));
}

TEST_CASE("Only a committed closure starts the repeat guard", "[planning][loop]") {
  LoopAroundBlock scene;
  real::LoopClosingSelector selector;
  // Found but not flown (say its flight had no clear trajectory): nothing is recorded, and the
  // next node may choose a closure at once.
  const real::LoopClosingResult first = selector.evaluate(scene.graph, 38);
  REQUIRE(first.status == LoopClosingStatus::Found);
  CHECK(selector.closedTargets().empty());
  const std::size_t K = scene.graph.addNode(scene.map, Vec3(6.5, 1.5, 1.2), 0.1, 39);
  CHECK(selector.evaluate(scene.graph, K).status == LoopClosingStatus::Found);
  // Committed: recorded with its two ends, and the following node is refractory.
  selector.commit(first);
  CHECK(selector.closedTargets() == std::vector<std::size_t>{first.target_node});
  CHECK(selector.closedAt() == std::vector<std::size_t>{38});
  CHECK(selector.evaluate(scene.graph, K).status == LoopClosingStatus::Refractory);
  // A result that is not Found is ignored.
  real::LoopClosingResult none;
  none.status = LoopClosingStatus::NoCandidate;
  selector.commit(none);
  CHECK(selector.closedTargets().size() == 1);
}
