// The graph bridge (recovery, not in the paper) on a map of the paper's small-map scale:
// 24 x 28 x 3 m at 0.3 m, free except one wall across the middle (y = 14) with a 1.5 m opening
// at its east end. The graph holds one node on each side at the west end, 6 m apart, so the
// search crosses most of the south half, goes through the opening and comes back west.
// The graph is copied in each iteration (the bridge adds nodes to it); the copy is measured
// alone in BM_GraphBridgeCopyOnly for the ratio.
#include <benchmark/benchmark.h>

#include <real/map/grid_map.hpp>
#include <real/planning/detail/graph_bridge.hpp>

namespace {

using real::Aabb;
using real::Occupancy;
using real::Vec3;

struct BridgeScene {
  BridgeScene() : map(Aabb{Vec3(0, 0, 0), Vec3(24, 28, 3)}, 0.3) {
    map.fill(Occupancy::Free);
    map.setBox(Aabb{Vec3(0, 13.8, 0), Vec3(22.5, 14.2, 3)}, Occupancy::Occupied);
    graph.addNode(map, Vec3(2, 11, 1.5), 0.0, 0.0);
    target = graph.addNode(map, Vec3(2, 17, 1.5), 0.0, 1.0);
  }
  real::GridMap map;
  real::PoseGraph graph;
  std::size_t target = 0;
};

void BM_GraphBridge(benchmark::State& state) {
  const BridgeScene scene;
  std::size_t voxels = 0, added = 0;
  for (auto _ : state) {
    real::PoseGraph g = scene.graph;
    const real::detail::GraphBridgeResult r = real::detail::bridgeGraph(scene.map, g, Vec3(2, 11, 1.5), {scene.target}, 2.0);
    voxels = r.voxels_searched;
    added = r.added.size();
    benchmark::DoNotOptimize(r.added.data());
  }
  state.counters["voxels_searched"] = static_cast<double>(voxels);
  state.counters["nodes_added"] = static_cast<double>(added);
}
BENCHMARK(BM_GraphBridge)->Unit(benchmark::kMillisecond);

void BM_GraphBridgeCopyOnly(benchmark::State& state) {
  const BridgeScene scene;
  for (auto _ : state) {
    real::PoseGraph g = scene.graph;
    benchmark::DoNotOptimize(&g);
  }
}
BENCHMARK(BM_GraphBridgeCopyOnly)->Unit(benchmark::kMillisecond);

}  // namespace
