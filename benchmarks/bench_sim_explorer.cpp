// One step of the whole Explorer, as a host runs it at the camera rate: integrate a 640 x 480
// depth frame, then plan. The built-in maze (no files needed) is rendered by the simulator's
// camera, and the vehicle follows the Explorer's own trajectory exactly, so the map, the
// frontier, the graph and the mode are those of a real exploration in progress.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <ctime>
#include <filesystem>
#include <vector>

#include <real/explorer.hpp>
#include <real/sim/agent.hpp>
#include <real/sim/builtin_worlds.hpp>
#include <real/sim/depth_camera.hpp>
#include <real/sim/scenario.hpp>

namespace {

/// A closed loop Explorer <-> simulated camera, with perfect tracking and odometry.
class ExplorationLoop {
 public:
  ExplorationLoop(const real::sim::World& world, const real::sim::Scenario& scenario, int width, int height,
                  double v_max)
      : explorer_(options(scenario, width, height, v_max)), camera_(world, cameraOptions(explorer_.options())) {
    state_.p_W = scenario.start_p_W;
    state_.yaw = scenario.start_yaw;
  }

  /// Advances the clock by dt, moves the vehicle along the current trajectory and renders
  /// the frame it sees (the part a host's sensor does, not timed).
  void advance(double dt) {
    time_ += dt;
    const real::Trajectory& trajectory = explorer_.trajectory();
    if (!trajectory.empty()) {
      state_ = trajectory.sample(std::min(time_, trajectory.endTime()));
    }
    state_.time = time_;
    T_WC_ = real::cameraPoseFromBody(state_.p_W, state_.yaw);
    image_ = camera_.render(T_WC_);
  }

  /// The host's step: integrate the frame, then plan (the part that is timed).
  real::PlanResult step() {
    explorer_.integrate(image_, T_WC_, time_);
    return explorer_.plan(state_);
  }

  const real::Explorer& explorer() const { return explorer_; }

 private:
  static real::ExplorerOptions options(const real::sim::Scenario& scenario, int width, int height, double v_max) {
    real::ExplorerOptions o = real::sim::scenarioExplorerOptions(scenario, width, height);
    o.v_max = v_max;
    return o;
  }
  static real::sim::DepthCameraOptions cameraOptions(const real::ExplorerOptions& o) {
    real::sim::DepthCameraOptions c;
    c.camera = o.camera;
    return c;
  }

  real::Explorer explorer_;
  real::sim::DepthCamera camera_;
  real::FlatState state_;
  Eigen::Isometry3d T_WC_ = Eigen::Isometry3d::Identity();
  real::DepthImage image_;
  double time_ = 0.0;
};

/// [s] CPU time of this thread: the machine is shared, so wall time would measure the load.
double threadSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double percentile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  const auto k = static_cast<std::size_t>(q * static_cast<double>(values.size() - 1) + 0.5);
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
  return values[k];
}

/// Times `iterations` host steps at the 30 Hz camera rate after `warmup` steps `warmup_dt` [s]
/// apart (not timed). The reported time is the thread's CPU time of the step (rendering
/// excluded). Counters: p50_ms / p99_ms / max_ms of the steps, plans_new (the fraction of steps
/// that handed out a new trajectory), and the frontier and graph sizes at the end.
void timeSteps(benchmark::State& state, ExplorationLoop& loop, int warmup, double warmup_dt) {
  for (int k = 0; k < warmup; ++k) {
    loop.advance(warmup_dt);
    loop.step();
  }
  std::vector<double> step_ms;
  int new_plans = 0;
  for (auto _ : state) {
    loop.advance(1.0 / 30.0);
    const double begin = threadSeconds();
    const real::PlanResult result = loop.step();
    const double seconds = threadSeconds() - begin;
    state.SetIterationTime(seconds);
    step_ms.push_back(1e3 * seconds);
    new_plans += result.status == real::PlanStatus::NewTrajectory ? 1 : 0;
    benchmark::DoNotOptimize(result);
  }
  state.counters["p50_ms"] = percentile(step_ms, 0.50);
  state.counters["p99_ms"] = percentile(step_ms, 0.99);
  state.counters["max_ms"] = step_ms.empty() ? 0.0 : *std::max_element(step_ms.begin(), step_ms.end());
  state.counters["plans_new"] = step_ms.empty() ? 0.0 : static_cast<double>(new_plans) / static_cast<double>(step_ms.size());
  state.counters["frontier"] = static_cast<double>(loop.explorer().diagnostics().frontier_cells);
  state.counters["nodes"] = static_cast<double>(loop.explorer().diagnostics().nodes);
  state.counters["voxels"] = static_cast<double>(loop.explorer().map().grid().size());
}

/// integrate() of one 640 x 480 frame plus plan(), mid-exploration: 30 s of exploration at
/// 1.5 m/s in the built-in maze (start-up turn included; frames at 5 Hz to keep the set-up
/// short) come first, then each iteration is one 30 Hz camera period.
void BM_ExplorerStep(benchmark::State& state) {
  const real::sim::BuiltinWorld maze = real::sim::builtinMaze(1);
  ExplorationLoop loop(maze.world, maze.scenario, 640, 480, 1.5);
  timeSteps(state, loop, 150, 0.2);
}
BENCHMARK(BM_ExplorerStep)->UseManualTime()->Iterations(90)->Unit(benchmark::kMillisecond);

/// BM_ExplorerStep at mine scale: pittsburgh_mine (../shared/worlds; skipped when absent),
/// 2.5 m/s, after 240 s of exploration (frames at 2 Hz in the set-up, so the map, the frontier
/// and the graph are those of a few hundred metres into the mine), in its 150 x 70 x 2.75 m
/// volume at 0.3 m voxels, 14 times the maze's. Perfect tracking and odometry, as above.
void BM_ExplorerStepMine(benchmark::State& state) {
  namespace fs = std::filesystem;
  const fs::path scenario_path = fs::path(REAL_SHARED_DIR) / "worlds" / "pittsburgh_mine" / "scenario.yaml";
  if (!fs::exists(scenario_path)) return state.SkipWithError("../shared/worlds/pittsburgh_mine is absent");
  const real::sim::Scenario scenario = real::sim::loadScenario(scenario_path.string());
  const real::sim::World world = real::sim::loadScenarioWorld(scenario);
  ExplorationLoop loop(world, scenario, 640, 480, 2.5);
  timeSteps(state, loop, 480, 0.5);
}
BENCHMARK(BM_ExplorerStepMine)->UseManualTime()->Iterations(90)->Unit(benchmark::kMillisecond);

}  // namespace
