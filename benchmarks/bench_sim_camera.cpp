// The simulated depth camera: Embree ray casting against the world's triangles, and a
// brute-force ray-triangle loop over the same triangles as the baseline that justifies Embree.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <map>
#include <limits>
#include <optional>

#include <real/sim/depth_camera.hpp>
#include <real/sim/world_loader.hpp>

namespace {

namespace fs = std::filesystem;
constexpr double kDeg = 3.14159265358979323846 / 180.0;

/// A shared world loaded once per process (empty when ../shared is absent).
const std::optional<real::sim::World>& sharedWorld(const std::string& folder, const std::string& file) {
  static std::map<std::string, std::optional<real::sim::World>> cache;
  auto it = cache.find(file);
  if (it == cache.end()) {
    const fs::path dir = fs::path(REAL_SHARED_DIR) / "worlds" / folder;
    std::optional<real::sim::World> world;
    if (fs::exists(dir / file)) world = real::sim::loadWorld((dir / file).string(), {(dir / "models").string()});
    it = cache.emplace(file, std::move(world)).first;
  }
  return it->second;
}

real::sim::DepthCameraOptions options(int width, int height, double max_range) {
  real::sim::DepthCameraOptions o;
  o.camera = real::PinholeCamera::fromFov(90.0 * kDeg, 67.5 * kDeg, width, height, max_range);
  return o;
}

/// The small maze seen from the scenario's start, looking along the first corridor.
const Eigen::Isometry3d kMazeView = real::cameraPoseFromBody(real::Vec3(2.0, 2.0, 1.0), 0.0);

void renderFrames(benchmark::State& state, const real::sim::World& world, const Eigen::Isometry3d& T_WC,
                  int width, int height, double max_range) {
  real::sim::DepthCamera camera(world, options(width, height, max_range));
  for (auto _ : state) {
    real::DepthImage image = camera.render(T_WC);
    benchmark::DoNotOptimize(image.depth.data());
  }
  state.counters["rays/s"] = benchmark::Counter(static_cast<double>(width) * height, benchmark::Counter::kIsIterationInvariantRate);
}

/// One 640 x 480 frame of the small maze (the fixed benchmark).
void BM_SimDepthFrame(benchmark::State& state) {
  const auto& world = sharedWorld("small_maze", "small_maze.world");
  if (!world) return state.SkipWithError("../shared/worlds/small_maze is absent");
  renderFrames(state, *world, kMazeView, 640, 480, 6.0);
}
BENCHMARK(BM_SimDepthFrame)->Unit(benchmark::kMillisecond);

/// The simulator's default 160 x 120 frame of the small maze.
void BM_SimDepthFrameDefaultSize(benchmark::State& state) {
  const auto& world = sharedWorld("small_maze", "small_maze.world");
  if (!world) return state.SkipWithError("../shared/worlds/small_maze is absent");
  renderFrames(state, *world, kMazeView, 160, 120, 6.0);
}
BENCHMARK(BM_SimDepthFrameDefaultSize)->Unit(benchmark::kMillisecond);

/// One 640 x 480 frame in the 13,834-triangle mine, at its scenario's start (r_max = 8 m).
void BM_SimDepthFrameMine(benchmark::State& state) {
  const auto& world = sharedWorld("pittsburgh_mine", "pittsburgh_mine.world");
  if (!world) return state.SkipWithError("../shared/worlds/pittsburgh_mine is absent");
  renderFrames(state, *world, real::cameraPoseFromBody(real::Vec3(0.0, 0.0, 1.3), 0.0), 640, 480, 8.0);
}
BENCHMARK(BM_SimDepthFrameMine)->Unit(benchmark::kMillisecond);

/// Baseline: the same 640 x 480 small-maze frame, every ray tested against every triangle
/// (Moller-Trumbore in double), what a simulator without an acceleration structure does.
void BM_SimDepthFrameBruteForce(benchmark::State& state) {
  const auto& world = sharedWorld("small_maze", "small_maze.world");
  if (!world) return state.SkipWithError("../shared/worlds/small_maze is absent");
  const real::PinholeCamera cam = options(640, 480, 6.0).camera;
  const Eigen::Isometry3d T_WC = kMazeView;
  const real::Vec3 o = T_WC.translation();
  for (auto _ : state) {
    real::DepthImage image(cam.width, cam.height);
    for (int v = 0; v < cam.height; ++v) {
      for (int u = 0; u < cam.width; ++u) {
        const real::Vec3 ray_C = cam.ray(u, v);
        const real::Vec3 d = T_WC.linear() * ray_C.normalized();
        double best = cam.max_range;
        bool hit = false;
        for (const Eigen::Vector3i& t : world->triangles) {
          const real::Vec3& a = world->vertices[t(0)];
          const real::Vec3 e1 = world->vertices[t(1)] - a, e2 = world->vertices[t(2)] - a;
          const real::Vec3 pv = d.cross(e2);
          const double det = e1.dot(pv);
          if (std::abs(det) < 1e-12) continue;
          const real::Vec3 tv = o - a;
          const double bu = tv.dot(pv) / det;
          if (bu < 0.0 || bu > 1.0) continue;
          const real::Vec3 qv = tv.cross(e1);
          const double bv = d.dot(qv) / det;
          if (bv < 0.0 || bu + bv > 1.0) continue;
          const double dist = e2.dot(qv) / det;
          if (dist >= 0.0 && dist <= best) {
            best = dist;
            hit = true;
          }
        }
        if (hit) image.at(u, v) = static_cast<float>(best / ray_C.norm());
      }
    }
    benchmark::DoNotOptimize(image.depth.data());
  }
  state.counters["rays/s"] = benchmark::Counter(640.0 * 480.0, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_SimDepthFrameBruteForce)->Unit(benchmark::kMillisecond);

}  // namespace
