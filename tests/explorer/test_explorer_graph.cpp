#include <catch2/catch.hpp>

#include <algorithm>

#include <real/explorer.hpp>
#include <real/planning/astar.hpp>
#include <real/planning/graph_flight.hpp>
#include <real/planning/trajectory_check.hpp>

#include "toy_host.hpp"

using real::ExplorerMode;
using real::Vec3;
using real::test::Box;
using real::test::PlanRecord;
using real::test::ToyHost;
using real::test::ToyWorld;

namespace {

// The mode the vehicle flew in at time t: that of the last plan made before t.
ExplorerMode modeAt(const std::vector<PlanRecord>& plans, double t) {
  ExplorerMode m = ExplorerMode::Startup;
  for (const PlanRecord& p : plans) {
    if (p.t >= t) break;
    m = p.result.mode;
  }
  return m;
}

bool localThroughout(const std::vector<PlanRecord>& plans, double t0, double t1) {
  if (modeAt(plans, t0) != ExplorerMode::Local) return false;
  return std::all_of(plans.begin(), plans.end(), [&](const PlanRecord& p) {
    return p.t < t0 || p.t >= t1 || p.result.mode == ExplorerMode::Local;
  });
}

// [m] path length of the flown states with time in [t0, t1].
double flownLength(const std::vector<real::FlatState>& flown, double t0, double t1) {
  double length = 0.0;
  for (std::size_t i = 1; i < flown.size(); ++i) {
    if (flown[i - 1].time >= t0 - 1e-9 && flown[i].time <= t1 + 1e-9) length += (flown[i].p_W - flown[i - 1].p_W).norm();
  }
  return length;
}

}  // namespace

// III.C: nodes are placed at regular intervals of travel. Plans come one Peacock step (l_traj =
// 2.5 m here) apart; nodes placed only at the plan positions were that far apart, and on a curve
// round a wall end the chord between two of them cut the corner, so the graph lost the route
// the vehicle had flown (small_maze seed 1 ended with 22 clusters out of reach behind one gap).
TEST_CASE("Local exploration places graph nodes along the flown path at the node spacing", "[explorer][graph]") {
  // A 12 x 9 m room split by a wall with a 3 m opening at its east end: the vehicle has to fly
  // round the wall end to explore the north half.
  const ToyWorld world{real::Aabb{Vec3(0, 0, 0), Vec3(12, 9, 3)}, {Box{Vec3(0, 4.3, 0), Vec3(9, 4.7, 3)}}};
  real::ExplorerOptions options = real::test::toyOptions(world.room);
  options.map.insertion = real::InsertionMode::Exact;
  real::Explorer explorer(options);
  ToyHost host{world, explorer};
  host.run(real::test::restAt(Vec3(2, 2, 1.5)), 300.0);

  const real::PoseGraph& graph = explorer.graph();
  const double spacing = options.graph.node_spacing;
  int local_pairs = 0;
  double longest = 0.0;
  for (std::size_t k = 1; k < graph.size(); ++k) {
    const double t0 = graph.node(k - 1).time, t1 = graph.node(k).time;
    if (!localThroughout(host.plans, t0, t1)) continue;
    ++local_pairs;
    longest = std::max(longest, flownLength(host.flown, t0, t1));
  }
  // Enough consecutive nodes within local flight for the bound to mean something.
  CHECK(local_pairs >= 10);
  // A node once the path since the last reaches the spacing, observed every quarter spacing at
  // up to 1.1 v_max (0.275 spacings), plus 5 cm for the host's 0.05 s sampling of the path.
  CHECK(longest <= 1.275 * spacing + 0.05);
  // The graph joins the north half to the start: every node north of the wall is reachable
  // from the first node (there is at least one).
  int north = 0, north_reached = 0;
  for (std::size_t k = 0; k < graph.size(); ++k) {
    if (graph.node(k).p_W.y() <= 5.0) continue;
    ++north;
    north_reached += real::findPath(graph, 0, k).status == real::PathStatus::Found;
  }
  CHECK(north > 0);
  CHECK(north_reached == north);
  CHECK(host.min_clearance >= options.vehicle_radius - 1e-6);
}

// A graph path is only worth finding if it can be flown: the last fallback of a graph flight is
// stop-and-go along the straight edges, handed out only when isTrajectoryClear passes (balls of
// radius + 0.505 gap + 1 mm at samples). Edges clear by the bare radius failed it next to walls,
// and the Explorer gave up reachable clusters one by one (small_maze seed 4 ended at 68 % known).
TEST_CASE("Every pose graph edge can be flown stop-and-go under the flight check", "[explorer][graph]") {
  const ToyWorld world{real::Aabb{Vec3(0, 0, 0), Vec3(12, 9, 3)}, {Box{Vec3(0, 4.3, 0), Vec3(9, 4.7, 3)}}};
  real::ExplorerOptions options = real::test::toyOptions(world.room);
  real::Explorer explorer(options);
  ToyHost host{world, explorer};
  host.run(real::test::restAt(Vec3(2, 2, 1.5)), 300.0);

  const real::PoseGraph& graph = explorer.graph();
  std::size_t edges = 0, flyable = 0;
  for (std::size_t a = 0; a < graph.size(); ++a) {
    for (const real::PoseEdge& e : graph.edges(a)) {
      if (e.to < a) continue;
      ++edges;
      const real::Trajectory leg = real::stopAndGoTrajectory(real::test::restAt(graph.node(a).p_W, graph.node(a).yaw),
                                                             {graph.node(e.to).p_W}, graph.node(e.to).yaw,
                                                             options.v_max, options.yaw_rate_max);
      flyable += real::isTrajectoryClear(explorer.map(), leg, options.vehicle_radius) ? 1 : 0;
    }
  }
  REQUIRE(edges >= 50);
  CHECK(flyable == edges);
}
