// Map re-anchoring (map/detail/anchored_submaps.hpp): the cost of filing frames under anchors and of
// rebuilding the map when anchors move. 72 frames of the sim's default 160 x 120 camera
// (90 x 67.5 deg, r_max 6 m, 0.3 m voxels) along two loops through roomScene's 12 x 10 x 3 m
// room, three frames per anchor: 24 submaps, as a ~25 m stretch of flight files them.
#include <memory>
#include <vector>

#include <benchmark/benchmark.h>

#include <real/map/detail/anchored_submaps.hpp>
#include <real/map/occupancy_map.hpp>

#include "../tests/map/box_scene.hpp"

namespace {

using namespace real;
using real::detail::AnchoredSubmaps;

constexpr int kFrames = 72;
constexpr int kFramesPerAnchor = 3;

Eigen::Isometry3d anchorPose(const Eigen::Isometry3d& T_WC, double yaw, const Vec3& shift) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = T_WC.translation() + shift;
  T.linear() = Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix();
  return T;
}

struct Recorded {
  PinholeCamera camera = PinholeCamera::fromFov(M_PI / 2, 67.5 * M_PI / 180, 160, 120, 6.0);
  std::unique_ptr<OccupancyMap> map;
  std::unique_ptr<AnchoredSubmaps> submaps;
  std::vector<Eigen::Isometry3d> anchors_then;  ///< per anchor, as recorded
  std::vector<InsertResult> frames;             ///< what each frame's insertion returned

  Recorded() {
    OccupancyMapOptions o;
    o.bounds = Aabb{Vec3(0.05, 0.05, 0.05), Vec3(11.95, 9.95, 2.95)};
    map = std::make_unique<OccupancyMap>(o);
    submaps = std::make_unique<AnchoredSubmaps>(*map);
    const auto boxes = test::roomScene(1, 14);
    for (int i = 0; i < kFrames; ++i) {
      const Eigen::Isometry3d T_WC = test::roomLoopPose(i, kFrames / 2);
      const std::size_t anchor = static_cast<std::size_t>(i / kFramesPerAnchor);
      if (anchor == anchors_then.size()) anchors_then.push_back(anchorPose(T_WC, 0.0, Vec3::Zero()));
      frames.push_back(map->insertDepthImage(test::renderBoxes(boxes, camera, T_WC), camera, T_WC));
      submaps->record(frames.back(), anchor, anchors_then[anchor]);
    }
    submaps->close();
  }
  static Recorded& get() {
    static Recorded r;
    return r;
  }
};

/// fuse() + replaceLogOdds() with every anchor moved by a loop closure's kind of correction
/// (0.2 m and 0.02 rad, growing along the loop): every submap is resampled.
void BM_MapReanchorFuse(benchmark::State& state) {
  Recorded& r = Recorded::get();
  std::vector<Eigen::Isometry3d> now;
  for (std::size_t k = 0; k < r.anchors_then.size(); ++k) {
    const double f = double(k) / double(r.anchors_then.size());
    Eigen::Isometry3d D = Eigen::Isometry3d::Identity();
    D.linear() = Eigen::AngleAxisd(0.02 * f, Vec3::UnitZ()).toRotationMatrix();
    D.translation() = Vec3(0.2 * f, -0.1 * f, 0.0);
    now.push_back(D * r.anchors_then[k]);
  }
  std::size_t changed = 0;
  for (auto _ : state) {
    const std::vector<float> fused = r.submaps->fuse([&](std::size_t k) { return now[k]; });
    changed = r.map->replaceLogOdds(fused).changed.size();
    benchmark::DoNotOptimize(changed);
    // Back to the recorded map for the next iteration (unmoved: the identity path).
    state.PauseTiming();
    r.map->replaceLogOdds(r.submaps->fuse([&](std::size_t k) { return r.anchors_then[k]; }));
    state.ResumeTiming();
  }
  state.counters["submaps"] = static_cast<double>(r.submaps->submaps());
  state.counters["MB"] = static_cast<double>(r.submaps->memoryBytes()) / 1e6;
  state.counters["changed"] = static_cast<double>(changed);
}
BENCHMARK(BM_MapReanchorFuse)->Unit(benchmark::kMillisecond)->Iterations(20);

/// Baseline for the ratio: the same fuse() + replaceLogOdds() with no anchor moved (each
/// submap copied, no resampling).
void BM_MapReanchorFuseUnmoved(benchmark::State& state) {
  Recorded& r = Recorded::get();
  for (auto _ : state) {
    const std::vector<float> fused = r.submaps->fuse([&](std::size_t k) { return r.anchors_then[k]; });
    benchmark::DoNotOptimize(r.map->replaceLogOdds(fused).changed.size());
  }
}
BENCHMARK(BM_MapReanchorFuseUnmoved)->Unit(benchmark::kMillisecond)->Iterations(20);

/// record() of one frame's updates into a fresh submap: the per-frame cost re-anchoring adds to
/// Explorer::integrate.
void BM_MapReanchorRecord(benchmark::State& state) {
  Recorded& r = Recorded::get();
  std::size_t i = 0, touched = 0;
  for (auto _ : state) {
    state.PauseTiming();
    AnchoredSubmaps fresh(*r.map);
    const InsertResult& frame = r.frames[i++ % r.frames.size()];
    touched += frame.touched.size();
    state.ResumeTiming();
    fresh.record(frame, 0, Eigen::Isometry3d::Identity());
    benchmark::DoNotOptimize(fresh.submaps());
  }
  state.counters["touched"] = static_cast<double>(touched) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_MapReanchorRecord)->Unit(benchmark::kMicrosecond)->Iterations(200);

}  // namespace
