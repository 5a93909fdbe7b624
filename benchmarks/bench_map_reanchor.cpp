// Map re-anchoring (map/detail/anchored_submaps.hpp): the cost of filing frames under anchors and of
// rebuilding the map when anchors move. 72 frames of the sim's default 160 x 120 camera
// (90 x 67.5 deg, r_max 6 m, 0.3 m voxels) along two loops through roomScene's 12 x 10 x 3 m
// room, three frames per anchor: 24 submaps, as a ~25 m stretch of flight files them.
#include <cmath>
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

/// Every anchor of `anchors_then` moved by a loop closure's kind of correction: 0.2 m and
/// 0.02 rad, growing along the flight.
std::vector<Eigen::Isometry3d> corrected(const std::vector<Eigen::Isometry3d>& anchors_then) {
  std::vector<Eigen::Isometry3d> now;
  for (std::size_t k = 0; k < anchors_then.size(); ++k) {
    const double f = double(k) / double(anchors_then.size());
    Eigen::Isometry3d D = Eigen::Isometry3d::Identity();
    D.linear() = Eigen::AngleAxisd(0.02 * f, Vec3::UnitZ()).toRotationMatrix();
    D.translation() = Vec3(0.2 * f, -0.1 * f, 0.0);
    now.push_back(D * anchors_then[k]);
  }
  return now;
}

/// fuse() + replaceLogOdds() of `submaps` with every anchor corrected,
/// then back to the recorded map for the next iteration (not timed). Counters: submaps, MB,
/// labels changed.
void fuseCorrected(benchmark::State& state, OccupancyMap& map, AnchoredSubmaps& submaps,
                   const std::vector<Eigen::Isometry3d>& anchors_then) {
  const std::vector<Eigen::Isometry3d> now = corrected(anchors_then);
  std::size_t changed = 0;
  for (auto _ : state) {
    const std::vector<float> fused = submaps.fuse([&](std::size_t k) { return now[k]; });
    changed = map.replaceLogOdds(fused).changed.size();
    benchmark::DoNotOptimize(changed);
    state.PauseTiming();
    map.replaceLogOdds(submaps.fuse([&](std::size_t k) { return anchors_then[k]; }));
    state.ResumeTiming();
  }
  state.counters["submaps"] = static_cast<double>(submaps.submaps());
  state.counters["MB"] = static_cast<double>(submaps.memoryBytes()) / 1e6;
  state.counters["changed"] = static_cast<double>(changed);
}

/// fuse() + replaceLogOdds() in the room with every anchor corrected.
void BM_MapReanchorFuse(benchmark::State& state) {
  Recorded& r = Recorded::get();
  fuseCorrected(state, *r.map, *r.submaps, r.anchors_then);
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

/// A mine-scale record: pittsburgh_mine's 150 x 70 x 2.75 m volume cut by a lattice of 3 m
/// drifts (four along x, 20 m apart; eight along y, 20 m apart), each flown once at 1.3 m
/// height with the camera looking along the drift and swinging 35 deg to either side: about
/// 1 km of flight, a frame every 1/3 m and an anchor every metre (MapReanchorOptions'
/// anchor_spacing), so about a thousand submaps.
struct RecordedMine {
  PinholeCamera camera = PinholeCamera::fromFov(M_PI / 2, 67.5 * M_PI / 180, 160, 120, 6.0);
  std::unique_ptr<OccupancyMap> map;
  std::unique_ptr<AnchoredSubmaps> submaps;
  std::vector<Eigen::Isometry3d> anchors_then;
  std::size_t frames = 0;

  RecordedMine() {
    const Vec3 lo(-12.0, -35.0, 0.0), hi(138.0, 35.0, 2.75);
    OccupancyMapOptions o;
    o.bounds = Aabb{lo, hi};
    map = std::make_unique<OccupancyMap>(o);
    submaps = std::make_unique<AnchoredSubmaps>(*map);
    const std::vector<double> x_drifts = {-30.0, -10.0, 10.0, 30.0};  // y of the drifts along x
    std::vector<double> y_drifts;                                      // x of the drifts along y
    for (double x = 0.0; x <= 140.0; x += 20.0) y_drifts.push_back(x);
    const double w = 1.5;
    // Rock between the drifts, the floor and the ceiling.
    std::vector<Aabb> boxes = {{Vec3(lo.x() - 1, lo.y() - 1, -0.5), Vec3(hi.x() + 1, hi.y() + 1, 0.0)},
                               {Vec3(lo.x() - 1, lo.y() - 1, 2.6), Vec3(hi.x() + 1, hi.y() + 1, 3.5)}};
    std::vector<double> ys = {lo.y() - 1.0}, xs = {lo.x() - 1.0};
    for (double y : x_drifts) ys.insert(ys.end(), {y - w, y + w});
    for (double x : y_drifts) xs.insert(xs.end(), {x - w, x + w});
    ys.push_back(hi.y() + 1.0);
    xs.push_back(hi.x() + 1.0);
    for (std::size_t i = 0; i + 1 < xs.size(); i += 2)
      for (std::size_t j = 0; j + 1 < ys.size(); j += 2)
        boxes.push_back({Vec3(xs[i], ys[j], 0.0), Vec3(xs[i + 1], ys[j + 1], 2.6)});
    std::size_t frame = 0;
    const auto fly = [&](const Vec3& from, const Vec3& to) {
      const Vec3 d = to - from;
      const double yaw0 = std::atan2(d.y(), d.x());
      const int n = static_cast<int>(d.norm() * 3.0);
      for (int k = 0; k <= n; ++k, ++frame) {
        const Vec3 p = from + d * (double(k) / n);
        const double yaw = yaw0 + 0.6 * std::sin(0.3 * k);
        const Eigen::Isometry3d T_WC = cameraPoseFromBody(p, yaw);
        const std::size_t anchor = frame / 3;
        if (anchor == anchors_then.size()) anchors_then.push_back(anchorPose(T_WC, yaw, Vec3::Zero()));
        submaps->record(map->insertDepthImage(test::renderBoxes(boxes, camera, T_WC), camera, T_WC), anchor,
                        anchors_then[anchor]);
      }
    };
    for (double y : x_drifts) fly(Vec3(-10.0, y, 1.3), Vec3(136.0, y, 1.3));
    for (double x : y_drifts) fly(Vec3(x, -33.0, 1.3), Vec3(x, 33.0, 1.3));
    frames = frame;
    submaps->close();
  }
  static RecordedMine& get() {
    static RecordedMine r;
    return r;
  }
};

/// BM_MapReanchorFuse at mine scale: every anchor corrected, the whole map re-fused. Its cost is what one loop closure
/// costs after a kilometre; BM_MapReanchorFuse in the same run is the small-map counterpart.
void BM_MapReanchorFuseMine(benchmark::State& state) {
  RecordedMine& r = RecordedMine::get();
  fuseCorrected(state, *r.map, *r.submaps, r.anchors_then);
  state.counters["frames"] = static_cast<double>(r.frames);
}
BENCHMARK(BM_MapReanchorFuseMine)->Unit(benchmark::kMillisecond)->Iterations(5);

/// A loop closure's usual correction: the newest tenth of the anchors moved by up to 0.3 m
/// and 0.01 rad (growing towards the newest), every older one by 5 mm (under min_shift).
std::vector<Eigen::Isometry3d> closedLoop(const std::vector<Eigen::Isometry3d>& anchors_then) {
  std::vector<Eigen::Isometry3d> now;
  const std::size_t n = anchors_then.size(), from = n - n / 10;
  for (std::size_t k = 0; k < n; ++k) {
    const double f = k < from ? 0.0 : double(k - from + 1) / double(n - from);
    Eigen::Isometry3d D = Eigen::Isometry3d::Identity();
    D.linear() = Eigen::AngleAxisd(0.01 * f, Vec3::UnitZ()).toRotationMatrix();
    D.translation() = Vec3(0.005 + 0.3 * f, -0.1 * f, 0.0);
    now.push_back(D * anchors_then[k]);
  }
  return now;
}

/// refuse() + the partial replaceLogOdds() under closedLoop(): the incremental re-anchoring
/// the Explorer does (MapReanchorOptions' default submap_min_shift), then back (not timed). Counters:
/// submaps placed anew, voxels rewritten.
void refuseClosedLoop(benchmark::State& state, OccupancyMap& map, AnchoredSubmaps& submaps,
                      const std::vector<Eigen::Isometry3d>& anchors_then) {
  const std::vector<Eigen::Isometry3d> now = closedLoop(anchors_then);
  const auto then = [&](std::size_t k) { return anchors_then[k]; };
  const double min_shift = MapReanchorOptions{}.submap_min_shift;
  map.replaceLogOdds(submaps.fuse(then));
  std::size_t moved = 0, rewritten = 0;
  for (auto _ : state) {
    const AnchoredSubmaps::Refused r = submaps.refuse([&](std::size_t k) { return now[k]; }, min_shift);
    benchmark::DoNotOptimize(map.replaceLogOdds(r.voxels, r.values).changed.size());
    moved = r.moved;
    rewritten = r.voxels.size();
    state.PauseTiming();
    const AnchoredSubmaps::Refused back = submaps.refuse(then, min_shift);
    map.replaceLogOdds(back.voxels, back.values);
    state.ResumeTiming();
  }
  state.counters["moved"] = static_cast<double>(moved);
  state.counters["submaps"] = static_cast<double>(submaps.submaps());
  state.counters["rewritten"] = static_cast<double>(rewritten);
}

/// The incremental re-anchoring in the room (BM_MapReanchorFuse's record).
void BM_MapReanchorRefuse(benchmark::State& state) {
  Recorded& r = Recorded::get();
  refuseClosedLoop(state, *r.map, *r.submaps, r.anchors_then);
}
BENCHMARK(BM_MapReanchorRefuse)->Unit(benchmark::kMillisecond)->Iterations(20);

/// The incremental re-anchoring at mine scale (BM_MapReanchorFuseMine's record): what a loop
/// closure costs the Explorer after a kilometre.
void BM_MapReanchorRefuseMine(benchmark::State& state) {
  RecordedMine& r = RecordedMine::get();
  refuseClosedLoop(state, *r.map, *r.submaps, r.anchors_then);
}
BENCHMARK(BM_MapReanchorRefuseMine)->Unit(benchmark::kMillisecond)->Iterations(10);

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
