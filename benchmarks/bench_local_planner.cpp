// The local planner's scoring latency (section III.E, eq. 5) in a half-explored maze of the
// small-maze scale: what a user quotes as "how long does one local planning step take".
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include <real/explorer/explorer_options.hpp>
#include <real/map/grid_map.hpp>
#include <real/planning/local_planner.hpp>
#include <real/trajectory/peacock_bank.hpp>

#include <nanoflann.hpp>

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
/// `range` of the vehicle.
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
  // In a room of the known half, facing (+x) the unknown half 5.4 m ahead: 17 of the 35
  // first steps keep a clear continuation (scanned positions range from 0 to 21).
  Vec3 p0_W = Vec3(7.55, 22.05, 1.5);
  // F_new: the frontier within 7 m (r_max = 6 m plus the cells at the edge of the view).
  std::vector<Vec3> f_new = frontierNear(map, p0_W, 7.0);
  real::PeacockBank bank;  // the default bank: 5 pitch x 7 yaw x 5 second steps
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
    const real::PlacedPeacockBank placed = s.bank.place(s.p0_W, 0.0);
    r = planner.plan(s.map, placed, s.f_new, in_view);
    benchmark::DoNotOptimize(r.G_L.data());
  }
  state.counters["entries"] = s.bank.pitchCount() * s.bank.yawCount();
  state.counters["second_steps"] = s.bank.pitchCount() * s.bank.yawCount() * s.bank.secondYawCount();
  state.counters["samples_per_step"] = s.bank.firstSampleCount();
  state.counters["f_new"] = static_cast<double>(s.f_new.size());
  state.counters["sphere_checks"] = r.sphere_checks;
  state.counters["clear_entries"] = static_cast<double>((r.Lambda.array() > 0).count());
}

/// One full scoring with the default options: placing the default bank, Λ with every sphere
/// test (each voxel near the bank read once), Γ, G_L and the argmax.
void BM_LocalPlannerScore(benchmark::State& state) { score(state, {}); }
BENCHMARK(BM_LocalPlannerScore)->Unit(benchmark::kMicrosecond);

/// The scoring the Explorer makes by default: its own bank (ExplorerOptions::resolved: the
/// leading yaw, the wider fan) re-solved from a start at v_max along +x (placeFrom, every
/// first step with its yaw profile), scored with its LocalPlannerOptions (the yaw-rate check).
void BM_LocalPlannerScoreExplorerBank(benchmark::State& state) {
  const Scene& s = scene();
  const real::ExplorerOptions explorer = real::ExplorerOptions{}.resolved();
  const real::PeacockBank bank(explorer.peacock);
  const real::LocalPlanner planner(explorer.local);
  const real::FrontierInViewQuery in_view = [] { return true; };
  real::FlatState start;
  start.p_W = s.p0_W;
  start.v_W = Vec3(bank.options().v_max, 0.0, 0.0);
  real::LocalPlanResult r;
  for (auto _ : state) {
    const real::PlacedPeacockBank placed = bank.placeFrom(start);
    r = planner.plan(s.map, placed, s.f_new, in_view);
    benchmark::DoNotOptimize(r.G_L.data());
  }
  state.counters["entries"] = bank.pitchCount() * bank.yawCount();
  state.counters["sphere_checks"] = r.sphere_checks;
  state.counters["clear_entries"] = static_cast<double>((r.Lambda.array() > 0).count());
}
BENCHMARK(BM_LocalPlannerScoreExplorerBank)->Unit(benchmark::kMicrosecond);

/// Baseline: the same scoring with MapView::isSphereFree per sample (GridMap's brute force).
void BM_LocalPlannerScoreMapSphereQueries(benchmark::State& state) {
  real::LocalPlannerOptions options;
  options.use_map_sphere_queries = true;
  score(state, options);
}
BENCHMARK(BM_LocalPlannerScoreMapSphereQueries)->Unit(benchmark::kMicrosecond);

/// Γ alone (what the planner does): each F_new cell against every first-step end.
void BM_LocalPlannerGammaBruteForce(benchmark::State& state) {
  const Scene& s = scene();
  const real::PlacedPeacockBank placed = s.bank.place(s.p0_W, 0.0);
  std::vector<Vec3> ends;
  for (int i = 0; i < placed.pitchCount(); ++i)
    for (int j = 0; j < placed.yawCount(); ++j) ends.push_back(placed.endPoint_W(i, j));
  std::vector<int> votes(ends.size());
  for (auto _ : state) {
    std::fill(votes.begin(), votes.end(), 0);
    for (const Vec3& p : s.f_new) {
      double best = 1e300;
      std::size_t best_e = 0;
      for (std::size_t e = 0; e < ends.size(); ++e) {
        const double d2 = (ends[e] - p).squaredNorm();
        if (d2 < best) {
          best = d2;
          best_e = e;
        }
      }
      ++votes[best_e];
    }
    benchmark::DoNotOptimize(votes.data());
  }
}
BENCHMARK(BM_LocalPlannerGammaBruteForce)->Unit(benchmark::kMicrosecond);

/// Γ with a nanoflann k-d tree over the ends, built per plan (the ends move with the vehicle).
void BM_LocalPlannerGammaKdTree(benchmark::State& state) {
  const Scene& s = scene();
  const real::PlacedPeacockBank placed = s.bank.place(s.p0_W, 0.0);
  using Points = Eigen::Matrix<double, Eigen::Dynamic, 3>;
  Points ends(placed.pitchCount() * placed.yawCount(), 3);
  for (int i = 0; i < placed.pitchCount(); ++i)
    for (int j = 0; j < placed.yawCount(); ++j)
      ends.row(i * placed.yawCount() + j) = placed.endPoint_W(i, j).transpose();
  std::vector<int> votes(static_cast<std::size_t>(ends.rows()));
  for (auto _ : state) {
    const nanoflann::KDTreeEigenMatrixAdaptor<Points> tree(3, std::cref(ends), 10);
    std::fill(votes.begin(), votes.end(), 0);
    for (const Vec3& p : s.f_new) {
      Eigen::Index index = 0;
      double d2 = 0.0;
      tree.query(p.data(), 1, &index, &d2);
      ++votes[static_cast<std::size_t>(index)];
    }
    benchmark::DoNotOptimize(votes.data());
  }
}
BENCHMARK(BM_LocalPlannerGammaKdTree)->Unit(benchmark::kMicrosecond);

}  // namespace
