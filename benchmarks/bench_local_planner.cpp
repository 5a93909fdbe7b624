// The local planner's scoring latency (section III.E, eq. 5) in a half-explored maze of the
// small-maze scale: what a user quotes as "how long does one local planning step take".
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include <real/map/grid_map.hpp>
#include <real/planning/local_planner.hpp>

#include "../tests/planning/synthetic_fan.hpp"

namespace {

using real::Aabb;
using real::GridMap;
using real::Occupancy;
using real::Vec3;
using real::VoxelIndex;

/// A 24 × 28 × 3 m maze at 0.3 m (the small maze's bounds): 4 m cells carved by a depth-first
/// search with a fixed seed, walls two voxels (0.6 m) thick and full height. Only x < 13 m is
/// known (as after exploring half of it); the rest is Unknown.
GridMap halfExploredMaze() {
  const double res = 0.3, cell = 4.0;
  const int nx = 6, ny = 7;
  GridMap map(Aabb{Vec3(0, 0, 0), Vec3(24, 28, 3)}, res);
  GridMap truth(Aabb{Vec3(0, 0, 0), Vec3(24, 28, 3)}, res);
  truth.fill(Occupancy::Occupied);
  std::vector<int> visited(nx * ny, 0);
  std::vector<int> stack = {0};
  std::mt19937 rng(5);
  const auto carve = [&](double x0, double y0, double x1, double y1) {
    truth.setBox(Aabb{Vec3(x0 + 0.31, y0 + 0.31, 0), Vec3(x1 - 0.31, y1 - 0.31, 3)},
                 Occupancy::Free);
  };
  visited[0] = 1;
  carve(0, 0, cell, cell);
  while (!stack.empty()) {
    const int c = stack.back(), cx = c % nx, cy = c / nx;
    std::vector<int> next;
    const int dx[] = {1, -1, 0, 0}, dy[] = {0, 0, 1, -1};
    for (int k = 0; k < 4; ++k) {
      const int x = cx + dx[k], y = cy + dy[k];
      if (x >= 0 && x < nx && y >= 0 && y < ny && !visited[y * nx + x]) next.push_back(y * nx + x);
    }
    if (next.empty()) {
      stack.pop_back();
      continue;
    }
    const int n = next[std::uniform_int_distribution<std::size_t>(0, next.size() - 1)(rng)];
    const int ox = n % nx, oy = n / nx;
    visited[n] = 1;
    carve(ox * cell, oy * cell, (ox + 1) * cell, (oy + 1) * cell);
    // The opening between the two cells: the union of both cells' interiors.
    carve(std::min(cx, ox) * cell, std::min(cy, oy) * cell, (std::max(cx, ox) + 1) * cell,
          (std::max(cy, oy) + 1) * cell);
    stack.push_back(n);
  }
  const VoxelIndex lo = map.minVoxel(), hi = map.maxVoxel();
  for (int x = lo.x(); x <= hi.x(); ++x)
    for (int y = lo.y(); y <= hi.y(); ++y)
      for (int z = lo.z(); z <= hi.z(); ++z) {
        const VoxelIndex v(x, y, z);
        if (map.centerOf(v).x() < 13.0) map.set(v, truth.occupancy(v));
      }
  return map;
}

/// F_new as the frame would give it: known free voxels next to an unknown one (eq. 1) within
/// the sensor range r_max = 6 m of the vehicle.
std::vector<Vec3> frontierNear(const GridMap& map, const Vec3& p_W, double range) {
  std::vector<Vec3> out;
  const VoxelIndex lo = map.minVoxel(), hi = map.maxVoxel();
  for (int x = lo.x(); x <= hi.x(); ++x)
    for (int y = lo.y(); y <= hi.y(); ++y)
      for (int z = lo.z(); z <= hi.z(); ++z) {
        const VoxelIndex v(x, y, z);
        if (map.occupancy(v) != Occupancy::Free || (map.centerOf(v) - p_W).norm() > range) continue;
        for (int a = 0; a < 3; ++a) {
          for (int s : {-1, 1}) {
            VoxelIndex u = v;
            u(a) += s;
            if (map.inBounds(u) && map.occupancy(u) == Occupancy::Unknown) {
              out.push_back(map.centerOf(v));
              a = 3;
              break;
            }
          }
        }
      }
  return out;
}

struct Scene {
  GridMap map = halfExploredMaze();
  Vec3 p0_W = Vec3(8.05, 14.05, 1.5);  // 5 m before the unknown half, facing it (+x)
  std::vector<Vec3> f_new = frontierNear(map, p0_W, 6.0);
  real::test::Fan fan = [&] {
    real::test::FanSpec spec;
    spec.p0_W = p0_W;
    spec.curved = true;
    spec.pitches = {-15 * real::test::kDeg, 0.0, 15 * real::test::kDeg};
    spec.yaws.clear();
    for (int j = -3; j <= 3; ++j) spec.yaws.push_back(j * 15 * real::test::kDeg);
    spec.second_yaws.clear();
    for (int b = -2; b <= 2; ++b) spec.second_yaws.push_back(b * 20 * real::test::kDeg);
    return real::test::makeFan(spec);
  }();
};

const Scene& scene() {
  static const Scene s;
  return s;
}

void score(benchmark::State& state, const real::LocalPlannerOptions& options) {
  const Scene& s = scene();
  const real::LocalPlanner planner(options);
  const real::FrontierInViewQuery in_view = [] { return true; };
  real::LocalPlanResult r;
  for (auto _ : state) {
    r = planner.plan(s.map, s.fan.samples, s.f_new, in_view);
    benchmark::DoNotOptimize(r.G_L.data());
  }
  state.counters["entries"] = s.fan.samples.entryCount();
  state.counters["second_steps"] = static_cast<double>(s.fan.samples.second_points_W.size());
  state.counters["f_new"] = static_cast<double>(s.f_new.size());
  state.counters["sphere_checks"] = r.sphere_checks;
  state.counters["clear_entries"] = static_cast<double>((r.Lambda.array() > 0).count());
}

/// One full scoring with the default options (each voxel near the bank read once).
void BM_LocalPlannerScore(benchmark::State& state) { score(state, {}); }
BENCHMARK(BM_LocalPlannerScore)->Unit(benchmark::kMicrosecond);

/// Baseline: the same scoring with MapView::isSphereFree per sample (GridMap's brute force).
void BM_LocalPlannerScoreMapSphereQueries(benchmark::State& state) {
  real::LocalPlannerOptions options;
  options.use_map_sphere_queries = true;
  score(state, options);
}
BENCHMARK(BM_LocalPlannerScoreMapSphereQueries)->Unit(benchmark::kMicrosecond);

}  // namespace
