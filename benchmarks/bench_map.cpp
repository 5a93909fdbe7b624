// Occupancy map, frontier and clusters on realistic frames: 640 x 480 depth images (90 x 67.5
// deg, r_max 6 m, 0.3 m voxels) ray-cast in a 12 x 10 x 3 m room with 14 box obstacles, taken
// along a loop through the room. Every timed insertion is a new frame into a map that already
// holds the earlier frames of the loop (kWarmup of them at least). Maps use the default
// InsertionMode::Downsampled unless a benchmark says otherwise.
#include <memory>
#include <random>

#include <benchmark/benchmark.h>
#include <octomap/OcTree.h>

#include <real/map/detail/dormant_frontier.hpp>
#include <real/map/frontier_clusters.hpp>
#include <real/map/grid_map.hpp>
#include <real/map/occupancy_map.hpp>

#include "../tests/map/box_scene.hpp"

namespace {

using namespace real;
using real::detail::DormantFrontier;

constexpr int kFrames = 36;
constexpr int kWarmup = 4;

struct Scenario {
  PinholeCamera camera = PinholeCamera::fromFov(M_PI / 2, 67.5 * M_PI / 180, 640, 480, 6.0);
  OccupancyMapOptions options;
  std::vector<Eigen::Isometry3d> poses;
  std::vector<DepthImage> images;
  std::vector<octomap::Pointcloud> clouds;

  Scenario() {
    options.bounds = Aabb{Vec3(0.05, 0.05, 0.05), Vec3(11.95, 9.95, 2.95)};
    const auto boxes = test::roomScene(1, 14);
    for (int i = 0; i < kFrames; ++i) {
      poses.push_back(test::roomLoopPose(i, kFrames));
      images.push_back(test::renderBoxes(boxes, camera, poses.back()));
      octomap::Pointcloud cloud;
      for (const Vec3& q : backProjectDepth(images.back(), camera, poses.back()))
        cloud.push_back(float(q.x()), float(q.y()), float(q.z()));
      clouds.push_back(std::move(cloud));
    }
  }
  static const Scenario& get() {
    static const Scenario s;
    return s;
  }
};

/// A map holding frames [0, kWarmup) and the index of the next frame to insert.
struct Session {
  InsertionMode mode = InsertionMode::Downsampled;
  std::unique_ptr<OccupancyMap> map;
  std::unique_ptr<Frontier> frontier;
  std::unique_ptr<FrontierClusters> clusters;
  int next = 0;

  void reset() {
    const Scenario& s = Scenario::get();
    clusters.reset();
    frontier.reset();
    OccupancyMapOptions options = s.options;
    options.insertion = mode;
    map = std::make_unique<OccupancyMap>(options);
    frontier = std::make_unique<Frontier>(*map);
    clusters = std::make_unique<FrontierClusters>(*frontier);
    for (next = 0; next < kWarmup; ++next) step();
  }
  /// Inserts the next frame and updates frontier and clusters.
  InsertResult insertNext() {
    const Scenario& s = Scenario::get();
    return map->insertDepthImage(s.images[next], s.camera, s.poses[next]);
  }
  void step() {
    const InsertResult r = insertNext();
    clusters->update(frontier->update(r.changed));
  }
  /// Restarts (untimed) when the loop is exhausted.
  void wrap(benchmark::State& state) {
    if (next < kFrames) return;
    state.PauseTiming();
    reset();
    state.ResumeTiming();
  }
};

/// Inserts frames in `mode`; counts the rays traced and voxels updated per frame.
void insertFrames(benchmark::State& state, InsertionMode mode) {
  Session s;
  s.mode = mode;
  s.reset();
  double rays = 0, updates = 0;
  for (auto _ : state) {
    s.wrap(state);
    const InsertResult r = s.insertNext();
    rays += double(r.rays);
    updates += double(r.touched.size());
    benchmark::DoNotOptimize(r);
    ++s.next;
  }
  state.counters["rays"] = rays / double(state.iterations());
  state.counters["voxel_updates"] = updates / double(state.iterations());
}

// The default, InsertionMode::Downsampled: one ray per distinct end voxel.
void BM_MapInsertFrame(benchmark::State& state) { insertFrames(state, InsertionMode::Downsampled); }
BENCHMARK(BM_MapInsertFrame)->Unit(benchmark::kMillisecond)->Iterations(64);

// InsertionMode::Exact: every ray, equal to plain insertPointCloud voxel for voxel.
void BM_MapInsertFrameExact(benchmark::State& state) { insertFrames(state, InsertionMode::Exact); }
BENCHMARK(BM_MapInsertFrameExact)->Unit(benchmark::kMillisecond)->Iterations(16);

// Insertion plus bringing the octree up to date (what save() or octree() costs on top).
void BM_MapInsertFrameWithOctreeSync(benchmark::State& state) {
  Session s;
  s.reset();
  for (auto _ : state) {
    s.wrap(state);
    benchmark::DoNotOptimize(s.insertNext());
    benchmark::DoNotOptimize(&s.map->octree());
    ++s.next;
  }
}
BENCHMARK(BM_MapInsertFrameWithOctreeSync)->Unit(benchmark::kMillisecond)->Iterations(64);

void BM_MapInsertFrameOctomapBaseline(benchmark::State& state) {
  const Scenario& sc = Scenario::get();
  std::unique_ptr<octomap::OcTree> tree;
  int next = kFrames;
  for (auto _ : state) {
    if (next >= kFrames) {
      state.PauseTiming();
      tree = std::make_unique<octomap::OcTree>(sc.options.resolution);
      for (next = 0; next < kWarmup; ++next) {
        const Vec3 o = sc.poses[next].translation();
        tree->insertPointCloud(sc.clouds[next], octomap::point3d(float(o.x()), float(o.y()), float(o.z())), 6.0);
      }
      state.ResumeTiming();
    }
    const Vec3 o = sc.poses[next].translation();
    tree->insertPointCloud(sc.clouds[next], octomap::point3d(float(o.x()), float(o.y()), float(o.z())), 6.0);
    ++next;
  }
}
BENCHMARK(BM_MapInsertFrameOctomapBaseline)->Unit(benchmark::kMillisecond)->Iterations(8);

void BM_FrontierUpdate(benchmark::State& state) {
  Session s;
  s.reset();
  std::size_t changed = 0, updates = 0;
  for (auto _ : state) {
    s.wrap(state);
    state.PauseTiming();
    const InsertResult r = s.insertNext();
    ++s.next;
    changed += r.changed.size();
    state.ResumeTiming();
    const FrontierUpdate u = s.frontier->update(r.changed);
    state.PauseTiming();
    s.clusters->update(u);
    ++updates;
    state.ResumeTiming();
  }
  state.counters["changed_voxels"] = double(changed) / double(updates);
  state.counters["F_map"] = double(s.frontier->size());
}
BENCHMARK(BM_FrontierUpdate)->Unit(benchmark::kMicrosecond)->Iterations(64);

void BM_FrontierCluster(benchmark::State& state) {
  Session s;
  s.reset();
  for (auto _ : state) {
    s.wrap(state);
    state.PauseTiming();
    const InsertResult r = s.insertNext();
    ++s.next;
    const FrontierUpdate u = s.frontier->update(r.changed);
    state.ResumeTiming();
    benchmark::DoNotOptimize(s.clusters->update(u));
  }
  state.counters["clusters"] = double(s.clusters->clusters().size());
}
BENCHMARK(BM_FrontierCluster)->Unit(benchmark::kMicrosecond)->Iterations(64);

// DormantFrontier::observe after each frame (640 x 480): the per-frame cost of the dormant-frontier
// test on top of BM_FrontierUpdate. Cells it puts to sleep are applied untimed.
void BM_DormantFrontierObserve(benchmark::State& state) {
  const Scenario& sc = Scenario::get();
  Session s;
  s.reset();
  std::unique_ptr<DormantFrontier> dormant = std::make_unique<DormantFrontier>(*s.frontier);
  std::size_t asleep = 0;
  for (auto _ : state) {
    state.PauseTiming();
    if (s.next >= kFrames) {
      dormant.reset();
      s.reset();
      dormant = std::make_unique<DormantFrontier>(*s.frontier);
    }
    const int k = s.next++;
    const InsertResult r = s.map->insertDepthImage(sc.images[k], sc.camera, sc.poses[k]);
    s.clusters->update(s.frontier->update(r.changed));
    state.ResumeTiming();
    const std::vector<VoxelIndex> cells = dormant->observe(sc.images[k], sc.camera, sc.poses[k], r);
    state.PauseTiming();
    asleep += cells.size();
    s.clusters->update(s.frontier->setDormant(cells));
    state.ResumeTiming();
  }
  state.counters["F_map"] = double(s.frontier->size());
  state.counters["put_to_sleep"] = double(asleep) / double(state.iterations());
}
BENCHMARK(BM_DormantFrontierObserve)->Unit(benchmark::kMicrosecond)->Iterations(64);

/// The map after the whole loop, and 1024 query centres near the path (mostly free space).
struct QueryScene {
  Session session;
  std::vector<Vec3> centres;
  QueryScene() {
    session.reset();
    while (session.next < kFrames) {
      session.step();
      ++session.next;
    }
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> j(-1.0, 1.0);
    const Scenario& sc = Scenario::get();
    for (int i = 0; i < 1024; ++i)
      centres.push_back(sc.poses[i % kFrames].translation() + Vec3(j(rng), j(rng), 0.5 * j(rng)));
  }
  static const QueryScene& get() {
    static const QueryScene q;
    return q;
  }
};

void BM_ClearanceQuery(benchmark::State& state) {
  const QueryScene& q = QueryScene::get();
  std::size_t i = 0, free = 0;
  for (auto _ : state) {
    const bool f = q.session.map->isSphereFree(q.centres[i++ & 1023], 0.4);
    free += f ? 1 : 0;
    benchmark::DoNotOptimize(f);
  }
  state.counters["free_fraction"] = double(free) / double(state.iterations());
}
BENCHMARK(BM_ClearanceQuery)->Unit(benchmark::kNanosecond);

// Alternatives measured for the decision in docs/dependencies.md: MapView's brute force over
// the same states (GridMap), and the same stencil answered by octree look-ups.
void BM_ClearanceQueryBruteForce(benchmark::State& state) {
  const QueryScene& q = QueryScene::get();
  const OccupancyMap& map = *q.session.map;
  GridMap grid(map.bounds(), map.resolution());
  const VoxelIndex lo = map.minVoxel(), hi = map.maxVoxel();
  for (int z = lo.z(); z <= hi.z(); ++z)
    for (int y = lo.y(); y <= hi.y(); ++y)
      for (int x = lo.x(); x <= hi.x(); ++x) grid.set(VoxelIndex(x, y, z), map.occupancy(VoxelIndex(x, y, z)));
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(grid.isSphereFree(q.centres[i++ & 1023], 0.4));
}
BENCHMARK(BM_ClearanceQueryBruteForce)->Unit(benchmark::kNanosecond);

void BM_ClearanceQueryOctreeSearch(benchmark::State& state) {
  const QueryScene& q = QueryScene::get();
  const OccupancyMap& map = *q.session.map;
  const octomap::OcTree& tree = map.octree();
  const double res = map.resolution(), r = 0.4;
  std::size_t i = 0;
  for (auto _ : state) {
    const Vec3 c = q.centres[i++ & 1023];
    const VoxelIndex a = map.voxelOf(c.array() - r), b = map.voxelOf(c.array() + r);
    bool free = true;
    for (int z = a.z(); z <= b.z() && free; ++z)
      for (int y = a.y(); y <= b.y() && free; ++y)
        for (int x = a.x(); x <= b.x() && free; ++x) {
          const Vec3 cmin = Vec3(x, y, z) * res;
          if (detail::distancePointBox(c, cmin, cmin.array() + res) > r) continue;
          const octomap::OcTreeNode* n = tree.search(octomap::OcTreeKey(
              octomap::key_type(x + 32768), octomap::key_type(y + 32768), octomap::key_type(z + 32768)));
          free = n != nullptr && !tree.isNodeOccupied(n) && map.inBounds(VoxelIndex(x, y, z));
        }
    benchmark::DoNotOptimize(free);
  }
}
BENCHMARK(BM_ClearanceQueryOctreeSearch)->Unit(benchmark::kNanosecond);

void BM_CapsuleQuery(benchmark::State& state) {
  const QueryScene& q = QueryScene::get();
  std::size_t i = 0;
  for (auto _ : state) {
    const Vec3 a = q.centres[i & 1023], b = q.centres[(i + 1) & 1023];
    ++i;
    benchmark::DoNotOptimize(q.session.map->isCapsuleFree(a, a + (b - a).normalized() * 2.0, 0.4));
  }
}
BENCHMARK(BM_CapsuleQuery)->Unit(benchmark::kNanosecond);

void BM_FrontierInFrustum(benchmark::State& state) {
  const QueryScene& q = QueryScene::get();
  const Scenario& sc = Scenario::get();
  std::size_t i = 0;
  for (auto _ : state)
    benchmark::DoNotOptimize(q.session.frontier->inFrustum(sc.camera, sc.poses[i++ % kFrames], 6.0));
  state.counters["F_map"] = double(q.session.frontier->size());
}
BENCHMARK(BM_FrontierInFrustum)->Unit(benchmark::kMicrosecond);

}  // namespace
