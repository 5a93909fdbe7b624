#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <random>
#include <vector>

#include <real/map/grid_map.hpp>
#include <real/planning/frontier_tour.hpp>
#include <real/planning/global_planner.hpp>

#include "fixtures.hpp"

using real::Vec3;
using real_test::at;
using real_test::Corridor;

namespace {

const double kInf = std::numeric_limits<double>::infinity();

/// The reference: every permutation, the cheapest (first found on ties in lexicographic order).
real::OpenTour bruteForce(const std::vector<double>& from_start, const std::vector<std::vector<double>>& between,
                          std::optional<std::size_t> first) {
  std::vector<std::size_t> order(from_start.size());
  std::iota(order.begin(), order.end(), 0);
  real::OpenTour best;
  do {
    if (first && order.front() != *first) continue;
    double length = from_start[order.front()];
    for (std::size_t i = 1; i < order.size(); ++i) length += between[order[i - 1]][order[i]];
    if (length < best.length) {
      best.length = length;
      best.order = order;
    }
  } while (std::next_permutation(order.begin(), order.end()));
  return best;
}

double lengthOf(const std::vector<std::size_t>& order, const std::vector<double>& from_start,
                const std::vector<std::vector<double>>& between) {
  double length = from_start[order.front()];
  for (std::size_t i = 1; i < order.size(); ++i) length += between[order[i - 1]][order[i]];
  return length;
}

}  // namespace

TEST_CASE("The open tour is the shortest over every permutation", "[planning][tour]") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> cost(0.0, 20.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int checked = 0;
  for (std::size_t n = 1; n <= 7; ++n) {
    for (int trial = 0; trial < 30; ++trial) {
      std::vector<double> from_start(n);
      std::vector<std::vector<double>> between(n, std::vector<double>(n, 0.0));
      for (std::size_t i = 0; i < n; ++i) {
        from_start[i] = cost(rng);
        for (std::size_t j = 0; j < n; ++j) {
          // Asymmetric costs, and a missing leg now and then.
          if (i != j) between[i][j] = u(rng) < 0.15 ? kInf : cost(rng);
        }
      }
      for (const std::optional<std::size_t> first : {std::optional<std::size_t>(), std::optional<std::size_t>(n / 2)}) {
        const real::OpenTour ref = bruteForce(from_start, between, first);
        const real::OpenTour tour = real::shortestOpenTour(from_start, between, first);
        if (!std::isfinite(ref.length)) {
          CHECK(!std::isfinite(tour.length));
          CHECK(tour.order.empty());
          continue;
        }
        ++checked;
        REQUIRE(tour.order.size() == n);
        std::vector<std::size_t> sorted = tour.order;
        std::sort(sorted.begin(), sorted.end());
        for (std::size_t i = 0; i < n; ++i) CHECK(sorted[i] == i);  // each site once
        if (first) CHECK(tour.order.front() == *first);
        // The same sums in another order: equal to rounding (a few 1e-15 relative).
        CHECK(tour.length == Approx(ref.length).epsilon(1e-12));
        CHECK(lengthOf(tour.order, from_start, between) == Approx(tour.length).epsilon(1e-12));
      }
    }
  }
  CHECK(checked > 300);  // most random instances have a finite tour
}

TEST_CASE("The open tour handles no site, one site and rejects bad input", "[planning][tour]") {
  const real::OpenTour none = real::shortestOpenTour({}, {});
  CHECK(none.order.empty());
  CHECK(none.length == 0.0);
  const real::OpenTour one = real::shortestOpenTour({4.5}, {{0.0}});
  CHECK(one.order == std::vector<std::size_t>{0});
  CHECK(one.length == 4.5);
  REQUIRE_THROWS_WITH(real::shortestOpenTour({1.0, 2.0}, {{0.0, 1.0}}),
                      Catch::Contains("between must have 2 rows, got 1"));
  REQUIRE_THROWS_WITH(real::shortestOpenTour({1.0, 2.0}, {{0.0, 1.0}, {1.0}}),
                      Catch::Contains("between[1] must have 2 entries, got 1"));
  REQUIRE_THROWS_WITH(real::shortestOpenTour({1.0, NAN}, {{0.0, 1.0}, {1.0, 0.0}}),
                      Catch::Contains("from_start[1] must be >= 0"));
  REQUIRE_THROWS_WITH(real::shortestOpenTour({1.0, 2.0}, {{0.0, -1.0}, {1.0, 0.0}}),
                      Catch::Contains("between[0][1] must be >= 0"));
  REQUIRE_THROWS_WITH(real::shortestOpenTour({1.0}, {{0.0}}, 1), Catch::Contains("first must be < 1, got 1"));
  const std::vector<double> many(real::kMaxTourSites + 1, 1.0);
  REQUIRE_THROWS_WITH(real::shortestOpenTour(many, {}), Catch::Contains("at most 12 sites, got 13"));
}

// On a line the shortest open tour goes to the nearer *end* first, not to the nearest cluster:
// from x = 11 with clusters at x = 8, 13 and 21, left first costs 3 + 13 = 16 m, right first
// at best 2 + 5 + 13 = 20 m (13, 8, 21), although x = 13 is the nearest (2 m against 3 m).
TEST_CASE("The tour flies to the nearer end of a corridor; eq. 6 to the nearest cluster", "[planning][global][tour]") {
  Corridor c;
  const std::vector<real::FrontierTarget> clusters = {
      {1, Vec3(13, 3.5, 1.2), 20.0, {}},
      {2, Vec3(8, 3.5, 1.2), 20.0, {}},
      {3, Vec3(21, 3.5, 1.2), 20.0, {}},
  };
  const real::FlatState s = at(Vec3(11, 2, 1.2));
  real::GlobalPlannerOptions gain;
  const real::GlobalPlanResult greedy = real::planGlobal(c.map, c.graph, s, clusters, gain);
  REQUIRE(greedy.status == real::GlobalPlanStatus::Found);
  CHECK(greedy.target_cluster_id == 1);
  CHECK(greedy.tour_cluster_ids.empty());

  real::GlobalPlannerOptions tour = gain;
  tour.choice = real::TargetChoice::Tour;
  const real::GlobalPlanResult planned = real::planGlobal(c.map, c.graph, s, clusters, tour);
  REQUIRE(planned.status == real::GlobalPlanStatus::Found);
  CHECK(planned.target_cluster_id == 2);
  CHECK(planned.tour_cluster_ids == std::vector<int>{2, 1, 3});
  // Sums of unit edges along the node line: exact to rounding.
  CHECK(planned.tour_length == Approx(16.0).margin(1e-9));
  CHECK(!planned.kept_commitment);
  CHECK(planned.path.nodes.back() == 7);  // node index 7 sits at x = 8
  CHECK(planned.path.waypoints_W.back() == c.graph.node(7).p_W);

  SECTION("a committed target is kept within the hysteresis, and only then") {
    // The best tour that starts with cluster 1 (x = 13) is 20 m (13, 8, 21) against 16 m.
    const std::optional<Vec3> committed = Vec3(13.4, 3.3, 1.2);  // the same cluster, its centre moved
    tour.keep_ratio = 1.3;
    tour.keep_margin = 0.0;  // 20 <= 20.8: kept
    const real::GlobalPlanResult kept = real::planGlobal(c.map, c.graph, s, clusters, tour, committed);
    CHECK(kept.target_cluster_id == 1);
    CHECK(kept.kept_commitment);
    CHECK(kept.tour_length == Approx(20.0).margin(1e-9));
    CHECK(kept.tour_cluster_ids == std::vector<int>{1, 2, 3});
    tour.keep_ratio = 1.2;  // 20 > 19.2: the better tour wins
    const real::GlobalPlanResult dropped = real::planGlobal(c.map, c.graph, s, clusters, tour, committed);
    CHECK(dropped.target_cluster_id == 2);
    CHECK(!dropped.kept_commitment);
    tour.keep_ratio = 1.3;
    tour.keep_radius = 0.3;  // the committed centre is 0.45 m from cluster 1: no longer the same
    const real::GlobalPlanResult other = real::planGlobal(c.map, c.graph, s, clusters, tour, committed);
    CHECK(other.target_cluster_id == 2);
    CHECK(!other.kept_commitment);
  }
  SECTION("gain-then-tour flies eq. 6 while more clusters are reachable than the tour orders") {
    real::GlobalPlannerOptions hybrid = gain;
    hybrid.choice = real::TargetChoice::GainThenTour;
    hybrid.tour_sites = 3;  // all three fit: the tour
    const real::GlobalPlanResult all_fit = real::planGlobal(c.map, c.graph, s, clusters, hybrid);
    CHECK(all_fit.target_cluster_id == 2);
    CHECK(all_fit.tour_cluster_ids == std::vector<int>{2, 1, 3});
    hybrid.tour_sites = 2;  // three reachable, two sites: eq. 6, as with Gain
    const real::GlobalPlanResult greedy_again = real::planGlobal(c.map, c.graph, s, clusters, hybrid);
    CHECK(greedy_again.target_cluster_id == greedy.target_cluster_id);
    CHECK(greedy_again.tour_cluster_ids.empty());
  }
  SECTION("a tour over one site is the nearest cluster") {
    tour.tour_sites = 1;
    const real::GlobalPlanResult nearest = real::planGlobal(c.map, c.graph, s, clusters, tour);
    CHECK(nearest.target_cluster_id == 1);
    CHECK(nearest.tour_cluster_ids == std::vector<int>{1});
  }
}

TEST_CASE("Tour options are validated naming the field", "[planning][global][tour]") {
  Corridor c;
  const real::FlatState s = at(Vec3(1, 2, 1.2));
  real::GlobalPlannerOptions o;
  o.tour_sites = 0;
  REQUIRE_THROWS_WITH(real::planGlobal(c.map, c.graph, s, {}, o),
                      Catch::Contains("GlobalPlannerOptions.tour_sites must be in [1, 12], got 0"));
  o = {};
  o.keep_ratio = 0.5;
  REQUIRE_THROWS_WITH(real::planGlobal(c.map, c.graph, s, {}, o),
                      Catch::Contains("GlobalPlannerOptions.keep_ratio must be >= 1, got 0.5"));
  o = {};
  o.keep_margin = -1.0;
  REQUIRE_THROWS_WITH(real::planGlobal(c.map, c.graph, s, {}, o),
                      Catch::Contains("GlobalPlannerOptions.keep_margin must be >= 0"));
  REQUIRE_THROWS_WITH(real::planGlobal(c.map, c.graph, s, {}, {}, Vec3(NAN, 0, 0)),
                      Catch::Contains("planGlobal committed_W must be finite"));
}
