// Pose graph, A*, global planner and loop-closing selection (issue 6) on graphs laid out like
// an exploration: nodes every metre along a lattice of 3 m wide corridors, edges up to r_max.
//
// The map here is an analytic corridor world whose clearance query is a few box tests, so the
// numbers are the planners' own cost; a production map backend adds its query time per
// clearance query (reported as counters).
//
// Results are kept alive through a const reference (std::as_const): passing DoNotOptimize a
// non-const double, as BM_GlobalPlan did with plan.path.length, makes it an in-out asm operand,
// and with GCC -O3 the value read back afterwards was garbage (path_m = 1.3e-321 or 0 while the
// planner's path was 10.7 m; google/benchmark issue 903 describes GCC mishandling such operands).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <utility>
#include <vector>

#include <real/map/occupancy_map.hpp>
#include <real/planning/astar.hpp>
#include <real/planning/frontier_tour.hpp>
#include <real/planning/global_planner.hpp>
#include <real/planning/graph_flight.hpp>
#include <real/planning/loop_closing.hpp>
#include <real/planning/pose_graph.hpp>

namespace {

using real::Vec3;

/// Free space is a union of axis-aligned corridor boxes; everything else is occupied. A capsule
/// is reported free only when it lies inside one box shrunk by one voxel diagonal: conservative
/// (corners are never cut), and what the graph of a corridor network needs.
class CorridorWorld final : public real::MapView {
 public:
  CorridorWorld(int lines, double spacing) {
    const double w = 1.5, h_lo = 0.0, h_hi = 3.0, len = (lines - 1) * spacing;
    for (int i = 0; i < lines; ++i) {
      const double c = i * spacing;
      boxes_.push_back({Vec3(-w, c - w, h_lo), Vec3(len + w, c + w, h_hi)});  // along x
      boxes_.push_back({Vec3(c - w, -w, h_lo), Vec3(c + w, len + w, h_hi)});  // along y
    }
    bounds_ = {Vec3(-w, -w, h_lo), Vec3(len + w, len + w, h_hi)};
  }
  double resolution() const override { return 0.3; }
  const real::Aabb& bounds() const override { return bounds_; }
  real::Occupancy occupancy(const real::VoxelIndex& v) const override {
    const Vec3 c = centerOf(v);
    for (const auto& b : boxes_)
      if (b.contains(c)) return real::Occupancy::Free;
    return real::Occupancy::Occupied;
  }
  bool isCapsuleFree(const Vec3& a, const Vec3& b, double r) const override {
    const double m = r + 0.52;
    for (const auto& box : boxes_) {
      const auto in = [&](const Vec3& p) {
        return (p.array() - m >= box.min.array()).all() && (p.array() + m <= box.max.array()).all();
      };
      if (in(a) && in(b)) return true;
    }
    return false;
  }
  bool isSphereFree(const Vec3& c, double r) const override { return isCapsuleFree(c, c, r); }

 private:
  std::vector<real::Aabb> boxes_;
  real::Aabb bounds_;
};

/// `n` nodes 1 m apart, flown corridor after corridor (x-corridors, then y-corridors) at 1.5 m
/// height, heading along the corridor: the order in which an exploration would add them.
struct Scene {
  CorridorWorld map;
  real::PoseGraph graph;
  static int linesFor(std::size_t n, double spacing) {
    int lines = 2;
    while (2.0 * lines * (lines - 1) * spacing < static_cast<double>(n)) ++lines;
    return lines;
  }
  explicit Scene(std::size_t n, double spacing = 10.0)
      : map(linesFor(n, spacing), spacing), graph(real::PoseGraphOptions{}) {
    const int lines = linesFor(n, spacing);
    const double len = (lines - 1) * spacing;
    for (int axis = 0; axis < 2 && graph.size() < n; ++axis)
      for (int i = 0; i < lines && graph.size() < n; ++i)
        for (double s = 0.0; s <= len && graph.size() < n; s += 1.0) {
          const bool forward = i % 2 == 0;  // boustrophedon
          const double along = forward ? s : len - s;
          const Vec3 p = axis == 0 ? Vec3(along, i * spacing, 1.5) : Vec3(i * spacing, along, 1.5);
          const double yaw = (axis == 0 ? 0.0 : 1.5707963267948966) + (forward ? 0.0 : 3.14159265);
          graph.addNode(map, p, yaw, static_cast<double>(graph.size()));
        }
  }
  std::size_t nearestNode(const Vec3& p) const {
    std::size_t best = 0;
    for (std::size_t k = 1; k < graph.size(); ++k)
      if ((graph.node(k).p_W - p).norm() < (graph.node(best).p_W - p).norm()) best = k;
    return best;
  }
};

void BM_AStar(benchmark::State& state) {
  const Scene scene(static_cast<std::size_t>(state.range(0)));
  // Corner to opposite corner: the longest query of the layout.
  const std::size_t start = scene.nearestNode(Vec3(0, 0, 1.5));
  const std::size_t goal = scene.nearestNode(Vec3(1e4, 1e4, 1.5));
  real::GraphPath path;
  for (auto _ : state) {
    path = real::findPath(scene.graph, start, goal);
    benchmark::DoNotOptimize(std::as_const(path));
  }
  state.counters["nodes"] = static_cast<double>(scene.graph.size());
  state.counters["edges"] = static_cast<double>(scene.graph.edgeCount());
  state.counters["expanded"] = static_cast<double>(path.expanded);
  state.counters["path_m"] = path.length;
}
BENCHMARK(BM_AStar)->Arg(1000)->Arg(10000)->Unit(benchmark::kMicrosecond);

/// `count` clusters beside random nodes, 1 m into the corridor's side, sizes 10 ... 500 voxels.
std::vector<real::FrontierTarget> clustersFor(const Scene& scene, std::size_t count) {
  std::mt19937 rng(6);
  std::uniform_int_distribution<std::size_t> pick(0, scene.graph.size() - 1);
  std::uniform_real_distribution<double> size(10.0, 500.0);
  std::vector<real::FrontierTarget> out;
  for (std::size_t w = 0; w < count; ++w) {
    const real::PoseNode& n = scene.graph.node(pick(rng));
    out.push_back({static_cast<int>(w), n.p_W + Vec3(0.0, 0.0, 1.0), size(rng), {}});
  }
  return out;
}

void globalPlan(benchmark::State& state, real::GlobalSearch search, std::size_t nodes = 2000, double spacing = 10.0,
                std::size_t cluster_count = 100, real::TargetChoice choice = real::TargetChoice::Gain) {
  const Scene scene(nodes, spacing);
  const std::vector<real::FrontierTarget> clusters = clustersFor(scene, cluster_count);
  real::FlatState current;
  current.p_W = scene.graph.node(scene.graph.size() / 2).p_W + Vec3(0.3, 0.2, 0.0);
  real::GlobalPlannerOptions options;
  options.search = search;
  options.choice = choice;
  real::GlobalPlanResult plan;
  real::GraphFlightResult flight;
  // A global planning step as the Explorer makes it: eq. 6, then the chosen path refined (III.H).
  for (auto _ : state) {
    plan = real::planGlobal(scene.map, scene.graph, current, clusters, options);
    flight = real::planGraphFlight(scene.map, scene.graph, current, plan.path, plan.final_yaw);
    benchmark::DoNotOptimize(std::as_const(plan));
    benchmark::DoNotOptimize(std::as_const(flight));
  }
  if (plan.status != real::GlobalPlanStatus::Found) state.SkipWithError("no plan");
  if (flight.method != real::GraphFlightMethod::Refined) state.SkipWithError("path not refined");
  state.counters["nodes"] = static_cast<double>(scene.graph.size());
  state.counters["sight_queries"] = static_cast<double>(plan.sight_queries);
  state.counters["path_m"] = plan.path.length;
  state.counters["refined_points"] = static_cast<double>(flight.waypoints_W.size());
  state.counters["repair_rounds"] = static_cast<double>(flight.repair_iterations);
  if (choice == real::TargetChoice::Tour) state.counters["tour_m"] = plan.tour_length;
}
void BM_GlobalPlan(benchmark::State& state) { globalPlan(state, real::GlobalSearch::SingleDijkstra); }
BENCHMARK(BM_GlobalPlan)->Unit(benchmark::kMicrosecond);
/// The same step with the tour over the 8 nearest clusters (docs/architecture.md, "Global
/// target: a tour"): one Dijkstra per site and the exact open tour on top of BM_GlobalPlan.
void BM_GlobalPlanTour(benchmark::State& state) {
  globalPlan(state, real::GlobalSearch::SingleDijkstra, 2000, 10.0, 100, real::TargetChoice::Tour);
}
BENCHMARK(BM_GlobalPlanTour)->Unit(benchmark::kMicrosecond);
void BM_GlobalPlanTourMine(benchmark::State& state) {
  globalPlan(state, real::GlobalSearch::SingleDijkstra, 3000, 20.0, 300, real::TargetChoice::Tour);
}
BENCHMARK(BM_GlobalPlanTourMine)->Unit(benchmark::kMicrosecond);

/// The exact open tour alone over random symmetric costs: the default 8 sites (tour_sites) and
/// the largest size, kMaxTourSites = 12.
void BM_OpenTour(benchmark::State& state) {
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> cost(1.0, 30.0);
  const auto n = static_cast<std::size_t>(state.range(0));
  std::vector<double> from_start(n);
  std::vector<std::vector<double>> between(n, std::vector<double>(n, 0.0));
  for (std::size_t i = 0; i < n; ++i) {
    from_start[i] = cost(rng);
    for (std::size_t j = 0; j < i; ++j) between[i][j] = between[j][i] = cost(rng);
  }
  real::OpenTour tour;
  for (auto _ : state) {
    tour = real::shortestOpenTour(from_start, between);
    benchmark::DoNotOptimize(std::as_const(tour));
  }
  state.counters["tour_m"] = tour.length;
}
BENCHMARK(BM_OpenTour)->Arg(8)->Arg(real::kMaxTourSites)->Unit(benchmark::kMicrosecond);
/// At mine scale: the graph of a 3 km flight (3,000 nodes 1 m apart on a lattice of drifts
/// 20 m apart, about pittsburgh_mine's 150 x 70 m) and 300 clusters. BM_GlobalPlan, in the
/// same run, is its small-map counterpart.
void BM_GlobalPlanMine(benchmark::State& state) {
  globalPlan(state, real::GlobalSearch::SingleDijkstra, 3000, 20.0, 300);
}
BENCHMARK(BM_GlobalPlanMine)->Unit(benchmark::kMicrosecond);
/// Sight lines of the global planner's pairing (detail::hasLineOfSight) to a cluster no node
/// sees: in pittsburgh_mine three quarters of the clusters are such, their cells in a free
/// pocket behind a wall a median 0.8 m short of them. Here an occupancy map (0.3 m voxels) free
/// up to a wall at x = 9.0-9.3 m, a free pocket behind it to 10.5 m, unknown beyond; ten nodes at
/// 1.5-6 m along the corridor look at a cell of the pocket: the balls at the far end and middle
/// are free, the capsule is not. The planner walks the capsule from the far end;
/// BM_SightLineHiddenFromNode, in the same run, is the walk from the node it did before.
struct HiddenCluster {
  std::unique_ptr<real::OccupancyMap> map;
  std::vector<Vec3> nodes;
  Vec3 cell{10.05, 3.05, 1.55};
  HiddenCluster() {
    real::OccupancyMapOptions o;
    o.bounds = real::Aabb{Vec3(0, 0, 0), Vec3(12, 6, 3)};
    map = std::make_unique<real::OccupancyMap>(o);
    std::vector<float> log_odds(map->grid().size());
    for (std::size_t i = 0; i < log_odds.size(); ++i) {
      const double x = map->centerOf(map->grid().voxel(i)).x();
      log_odds[i] = x > 10.5 ? std::nanf("") : (x > 9.0 && x < 9.3) ? 2.0f : -2.0f;
    }
    map->replaceLogOdds(log_odds);
    for (int k = 0; k < 10; ++k) nodes.emplace_back(1.55 + 0.5 * k, 3.05, 1.55);
  }
};

void BM_SightLineHidden(benchmark::State& state) {
  const HiddenCluster h;
  int seen = 0;
  for (auto _ : state) {
    for (const Vec3& p : h.nodes) seen += real::detail::hasLineOfSight(*h.map, p, h.cell, 0.1, 0.0) ? 1 : 0;
  }
  if (seen != 0) state.SkipWithError("a sight line through the wall");
  state.counters["lines"] = static_cast<double>(h.nodes.size());
}
BENCHMARK(BM_SightLineHidden)->Unit(benchmark::kMicrosecond);

void BM_SightLineHiddenFromNode(benchmark::State& state) {
  const HiddenCluster h;
  int seen = 0;
  for (auto _ : state) {
    for (const Vec3& p : h.nodes) {
      const bool clear = h.map->isSphereFree(h.cell, 0.1) && h.map->isSphereFree(0.5 * (p + h.cell), 0.1) &&
                         h.map->isCapsuleFree(p, h.cell, 0.1);
      seen += clear ? 1 : 0;
    }
  }
  if (seen != 0) state.SkipWithError("a sight line through the wall");
  state.counters["lines"] = static_cast<double>(h.nodes.size());
}
BENCHMARK(BM_SightLineHiddenFromNode)->Unit(benchmark::kMicrosecond);

/// Baseline for the choice above: the paper's one A* per paired node.
void BM_GlobalPlanAStarPerCluster(benchmark::State& state) {
  globalPlan(state, real::GlobalSearch::AStarPerCluster);
}
BENCHMARK(BM_GlobalPlanAStarPerCluster)->Unit(benchmark::kMicrosecond);

void BM_LoopClosureSelect(benchmark::State& state) {
  Scene scene(2000);
  // The new node: back at the first corridor, 1,999 nodes after it was flown, same heading.
  const std::size_t K = scene.graph.addNode(scene.map, Vec3(20.2, 0.1, 1.5), 0.05, 2000.0);
  const real::LoopClosingSelector selector;
  real::LoopClosingResult lc;
  for (auto _ : state) {
    lc = selector.evaluate(scene.graph, K);
    benchmark::DoNotOptimize(lc.target_node);
  }
  if (lc.status != real::LoopClosingStatus::Found) state.SkipWithError("no loop found");
  state.counters["candidates"] = static_cast<double>(lc.candidates.size());
}
BENCHMARK(BM_LoopClosureSelect)->Unit(benchmark::kMicrosecond);

/// Neighbour search of the pose graph (spatial hash) against a linear scan of all nodes.
std::vector<Vec3> nodeQueries(const Scene& scene) {
  std::mt19937 rng(1);
  std::uniform_int_distribution<std::size_t> pick(0, scene.graph.size() - 1);
  std::vector<Vec3> queries;
  for (int i = 0; i < 64; ++i) queries.push_back(scene.graph.node(pick(rng)).p_W);
  return queries;
}

void BM_PoseGraphNodesWithin(benchmark::State& state) {
  const Scene scene(10000);
  const std::vector<Vec3> queries = nodeQueries(scene);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(scene.graph.nodesWithin(queries[i++ % queries.size()], 6.0));
  }
}
BENCHMARK(BM_PoseGraphNodesWithin)->Unit(benchmark::kMicrosecond);

void BM_PoseGraphNodesWithinLinearScan(benchmark::State& state) {
  const Scene scene(10000);
  const std::vector<Vec3> queries = nodeQueries(scene);
  std::size_t i = 0;
  for (auto _ : state) {
    const Vec3& q = queries[i++ % queries.size()];
    std::vector<std::size_t> out;
    for (std::size_t k = 0; k < scene.graph.size(); ++k)
      if ((scene.graph.node(k).p_W - q).squaredNorm() <= 36.0) out.push_back(k);
    benchmark::DoNotOptimize(out);
  }
}
BENCHMARK(BM_PoseGraphNodesWithinLinearScan)->Unit(benchmark::kMicrosecond);

/// Adding one node (neighbour search + clearance queries) to a 10,000-node graph.
void BM_PoseGraphAddNode(benchmark::State& state) {
  Scene scene(10000);
  std::size_t k = 0;
  for (auto _ : state) {
    const Vec3 p = scene.graph.node(k++ % 10000).p_W + Vec3(0.1, 0.1, 0.0);
    benchmark::DoNotOptimize(scene.graph.addNode(scene.map, p, 0.0, 0.0));
  }
}
BENCHMARK(BM_PoseGraphAddNode)->Unit(benchmark::kMicrosecond)->Iterations(2000);

}  // namespace
