// Trajectory core: building and placing the Peacock bank (section III.D), refinement (III.H).
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include <real/explorer/explorer_options.hpp>
#include <real/trajectory/detail/heading_limit.hpp>
#include <real/trajectory/peacock_bank.hpp>
#include <real/trajectory/refinement.hpp>

namespace {

// The default bank from scratch: 35 first and 175 second steps, solved and sampled.
void BM_PeacockBankBuild(benchmark::State& state) {
  const real::PeacockOptions options;
  for (auto _ : state) {
    real::PeacockBank bank(options);
    benchmark::DoNotOptimize(bank.maxGap());
  }
}
BENCHMARK(BM_PeacockBankBuild);

// Placing the default bank at a pose (rigid transform of first steps and their samples).
void BM_PeacockBankPlace(benchmark::State& state) {
  const real::PeacockBank bank;
  const real::Vec3 p(3.0, -2.0, 1.5);
  double yaw = 0.3;
  for (auto _ : state) {
    real::PlacedPeacockBank placed = bank.place(p, yaw);
    benchmark::DoNotOptimize(placed.endPoint_W(2, 3));
    yaw += 1e-3;
  }
}
BENCHMARK(BM_PeacockBankPlace);

// The bank re-solved from a moving start (what the Explorer does every local plan): v_max
// pitched 0.3 rad up, the end of a climbing first step, where most entries bend enough to
// need the speed-bound stretch (bisection per entry).
void BM_PeacockBankPlaceFrom(benchmark::State& state) {
  const real::PeacockBank bank;
  real::FlatState start;
  start.p_W = real::Vec3(3.0, -2.0, 1.5);
  start.v_W = bank.options().v_max * real::PeacockBank::direction(0.3, 0.0);
  for (auto _ : state) {
    real::PlacedPeacockBank placed = bank.placeFrom(start);
    benchmark::DoNotOptimize(placed.endPoint_W(2, 3));
  }
}
BENCHMARK(BM_PeacockBankPlaceFrom);

// The bank the Explorer flies by default (ExplorerOptions::resolved: the leading yaw, its
// wider fan), built from scratch.
void BM_PeacockBankBuildExplorer(benchmark::State& state) {
  const real::PeacockOptions options = real::ExplorerOptions{}.resolved().peacock;
  for (auto _ : state) {
    real::PeacockBank bank(options);
    benchmark::DoNotOptimize(bank.maxGap());
  }
}
BENCHMARK(BM_PeacockBankBuildExplorer);

// That bank re-solved from the start of BM_PeacockBankPlaceFrom with the camera 0.3 rad off the
// velocity and turning at half the yaw-rate limit: every first step also gets its leadYaw profile.
void BM_PeacockBankPlaceFromExplorer(benchmark::State& state) {
  const real::PeacockBank bank(real::ExplorerOptions{}.resolved().peacock);
  real::FlatState start;
  start.p_W = real::Vec3(3.0, -2.0, 1.5);
  start.v_W = bank.options().v_max * real::PeacockBank::direction(0.3, 0.0);
  start.yaw = 0.3;
  start.yaw_rate = 0.5 * bank.options().yaw_rate_max;
  for (auto _ : state) {
    real::PlacedPeacockBank placed = bank.placeFrom(start);
    benchmark::DoNotOptimize(placed.endPoint_W(2, 3));
  }
}
BENCHMARK(BM_PeacockBankPlaceFromExplorer);

}  // namespace

namespace {

// A fixed random zig-zag of `segments` segments, 2 m forward each, timed at 1.5 m/s (eq. 10).
void zigZag(int segments, std::vector<real::Vec3>& points, std::vector<double>& durations) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  points.assign(1, real::Vec3::Zero());
  durations.clear();
  for (int i = 0; i < segments; ++i) {
    points.push_back(points.back() + real::Vec3(2.0, 2.0 * u(rng), 0.5 * u(rng)));
    durations.push_back((points.back() - points[points.size() - 2]).norm() / 1.5);
  }
}

// The multi-segment solve of eq. 10 alone (coefficients of every segment), through
// state.range(0) segments of a fixed random zig-zag, from a moving start to rest.
void BM_MinSnapRefine(benchmark::State& state) {
  const int segments = static_cast<int>(state.range(0));
  std::vector<real::Vec3> points;
  std::vector<double> durations;
  zigZag(segments, points, durations);
  real::BoundaryState<3> start = real::BoundaryState<3>::Zero(), end = real::BoundaryState<3>::Zero();
  start.row(1) << 1.5, 0.0, 0.0;
  end.row(0) = points.back().transpose();
  for (auto _ : state) {
    auto solution = real::solveMinimumSnap(start, points, end, durations);
    benchmark::DoNotOptimize(solution.data());
  }
}
BENCHMARK(BM_MinSnapRefine)->Arg(2)->Arg(10)->Arg(100);

// The heading limit on a refined flight (what every global, loop-closing and home flight
// gets): the zig-zag of BM_MinSnapRefine from rest to rest, state.range(0) segments, whose
// heading turns faster than 1 rad/s at every point, so the profile is built and checked.
// Compare with BM_MinSnapRefine of the same size, measured in the same run.
void BM_LimitHeadingRate(benchmark::State& state) {
  const int segments = static_cast<int>(state.range(0));
  std::vector<real::Vec3> points;
  std::vector<double> durations;
  zigZag(segments, points, durations);
  real::BoundaryState<3> start = real::BoundaryState<3>::Zero(), end = real::BoundaryState<3>::Zero();
  start.row(0) = points.front().transpose();
  end.row(0) = points.back().transpose();
  real::Trajectory flight(0.0);
  for (const auto& s : real::solveMinimumSnap(start, points, end, durations)) {
    flight.append(s, real::YawPlan::followVelocity(0.0));
  }
  const double yaw0 = flight.sample(0.0).yaw;
  bool changed = true;
  for (auto _ : state) {
    real::detail::HeadingLimitResult r = real::detail::limitHeadingRate(flight, 1.0, yaw0, 0.0);
    changed = changed && r.changed;
    benchmark::DoNotOptimize(r.peak_yaw_rate);
  }
  if (!changed) state.SkipWithError("the heading kept the limit: nothing was measured");
}
BENCHMARK(BM_LimitHeadingRate)->Arg(10);

}  // namespace
