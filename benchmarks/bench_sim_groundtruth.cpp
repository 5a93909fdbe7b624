// The simulator's per-run and per-step costs outside the camera: ground truth (once per run),
// coverage (at the caller's coverage rate), the flown-path collision check (every step) and a
// loop closure's pose-graph solve. Worlds are the built-in maze (no files needed).
#include <benchmark/benchmark.h>

#include <cmath>

#include <real/map/grid_map.hpp>
#include <real/sim/builtin_worlds.hpp>
#include <real/sim/collision.hpp>
#include <real/sim/ground_truth.hpp>
#include <real/sim/pose_graph_optimizer.hpp>

namespace {

const real::sim::BuiltinWorld& maze() {
  static const real::sim::BuiltinWorld m = real::sim::builtinMaze(1);
  return m;
}

real::sim::GroundTruth mazeTruth() {
  const auto& s = maze().scenario;
  real::sim::GroundTruthOptions o;
  o.resolution = s.resolution;
  return real::sim::GroundTruth(maze().world, s.bounds, s.start_p_W, o);
}

/// Ground truth of the 24 x 28 x 3 m maze at 0.3 m (80 x 93 x 10 voxels).
void BM_SimGroundTruth(benchmark::State& state) {
  for (auto _ : state) {
    auto gt = mazeTruth();
    benchmark::DoNotOptimize(gt.explorableCount());
  }
}
BENCHMARK(BM_SimGroundTruth)->Unit(benchmark::kMillisecond);

/// Coverage of a half-known GridMap against the maze's ground truth.
void BM_SimCoverage(benchmark::State& state) {
  const auto gt = mazeTruth();
  real::GridMap map(gt.bounds(), gt.options().resolution);
  std::size_t i = 0;
  for (const auto& v : gt.explorableFree()) map.set(v, (i++ % 2) ? real::Occupancy::Free : real::Occupancy::Unknown);
  for (auto _ : state) benchmark::DoNotOptimize(gt.coverage(map).coverage);
  state.counters["voxels"] = static_cast<double>(gt.explorableCount());
}
BENCHMARK(BM_SimCoverage)->Unit(benchmark::kMillisecond);

/// One 10 Hz sensor step of flown path (0.1 s at 3.5 m/s, 10 vehicle states) checked in the maze.
void BM_SimCollisionStep(benchmark::State& state) {
  const real::sim::CollisionChecker checker(maze().world);
  std::vector<real::Vec3> path;
  std::vector<double> times;
  for (int k = 0; k <= 10; ++k) {
    path.emplace_back(2.0 + 0.035 * k, 2.0, 1.0);
    times.push_back(0.01 * k);
  }
  for (auto _ : state) benchmark::DoNotOptimize(checker.checkPath(path, times).status);
}
BENCHMARK(BM_SimCollisionStep)->Unit(benchmark::kMicrosecond);

/// A loop closure's solve: `n` keyframes on a drifted circle with one loop edge.
void BM_SimPoseGraph(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  std::vector<real::sim::Pose4> truth, start;
  for (std::size_t i = 0; i < n; ++i) {
    const double a = 6.283185307179586 * static_cast<double>(i) / static_cast<double>(n);
    truth.push_back({real::Vec3(20 * std::cos(a), 20 * std::sin(a), 1), real::wrapAngle(a + 1.5707963)});
  }
  std::vector<real::sim::PoseGraphEdge> edges;
  for (std::size_t i = 0; i + 1 < n; ++i) {
    auto rel = real::sim::relativePose(truth[i], truth[i + 1]);
    rel.yaw += 1e-3;  // a consistent bias: yaw drift
    edges.push_back({i, i + 1, rel, 0.04, 0.005});
  }
  edges.push_back({0, n - 1, real::sim::relativePose(truth[0], truth[n - 1]), 0.05, 0.01});
  start.push_back(truth[0]);
  for (std::size_t i = 0; i + 1 < n; ++i) start.push_back(real::sim::composePose(start[i], edges[i].T_from_to));
  for (auto _ : state) benchmark::DoNotOptimize(real::sim::optimizePoseGraph(start, edges, 0).final_cost);
}
BENCHMARK(BM_SimPoseGraph)->Arg(100)->Arg(1000)->Unit(benchmark::kMillisecond);

}  // namespace
