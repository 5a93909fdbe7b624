#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "real/sim/agent.hpp"
#include "real/sim/collision.hpp"
#include "real/sim/depth_camera.hpp"
#include "real/sim/pose_estimator.hpp"
#include "real/sim/replay.hpp"
#include "real/sim/run_record.hpp"
#include "real/sim/scenario.hpp"
#include "real/sim/vehicle.hpp"
#include "real/sim/world.hpp"

namespace real {
struct ExplorerOptions;
}

namespace real::sim {

/// How planning compute time relates to simulated time (docs/simulation.md).
enum class TimeMode {
  /// Planning costs no simulated time: runs are deterministic (bit-identical metrics apart
  /// from the wall-clock fields wall_time_s and planning_ms).
  Deterministic,
  /// The compute time of every plan() (measured, or SimulationOptions::compute_time) is
  /// charged to simulated time: the vehicle keeps flying the trajectory it was on for that
  /// long, then switches to the new one, as on a real vehicle. The new trajectory starts from
  /// the state at plan time, so the switch is continuous up to jerk (the two differ by
  /// O(compute^4)). The next plan() comes no earlier than the switch.
  ChargeCompute,
};

/// Which frame the planner's world frame is (docs/simulation.md, "Planner frame").
enum class PlannerFrame {
  /// The estimator's reported pose, loop closures included, as a host feeds a planner the
  /// loop-fused output of VINS-Fusion (the paper's setup). At a loop closure the frame jumps:
  /// the setpoint is moved with it and Agent::correctPoses() is called, and the agent replans
  /// from the corrected state before the vehicle flies on.
  Estimate,
  /// The estimator's odometry (no loop closures): the frame never jumps, and the map drifts
  /// with the whole flight.
  Odometry,
};

/// [s] The compute time a plan() call is charged, given what it decided and its measured wall
/// time `measured_s`: a latency model that makes TimeMode::ChargeCompute runs reproducible.
/// Must return a finite value >= 0.
using ComputeTime = std::function<double(const AgentStep& step, double measured_s)>;

/// Options of one simulated exploration (docs/simulation.md, "Simulation options").
struct SimulationOptions {
  double max_time = 1200.0;       ///< [s] simulated; the run ends as "timeout" after it
  double sensor_rate = 10.0;      ///< [Hz] depth frames
  double step = 0.02;             ///< [s] vehicle, estimator and collision step
  double timeline_period = 1.0;   ///< [s] coverage / pose-error sampling
  double stuck_time = 300.0;      ///< [s] no coverage progress for this long = stuck (paper IV.B)
  /// [-] coverage gain that counts as progress; it replaces MetricsOptions.min_progress (1e-3)
  double stuck_progress = 0.002;
  TimeMode time_mode = TimeMode::Deterministic;
  /// The compute time recorded as planning latency and, under TimeMode::ChargeCompute, charged
  /// to simulated time; empty: the measured wall time of each plan() call.
  ComputeTime compute_time;
  /// Where the agent's diagnostic lines go, each prefixed with the simulated time ("t 12.30
  /// [explorer] ..."); empty (default): nowhere. The simulator never prints.
  std::function<void(const std::string&)> log;
  PlannerFrame planner_frame = PlannerFrame::Estimate;
  /// How the true vehicle follows the agent's setpoints. Empty (default): exactly, position
  /// and yaw, at every `step`. Set: a Vehicle with these options (tracking lag, yaw-rate
  /// limit, its own integration step) flies them, and the flown path is what the camera,
  /// the estimator, the metrics and the collision check see.
  std::optional<VehicleOptions> vehicle;
  double body_radius = 0.3;       ///< [m] physical body sphere for ground-truth collision
  double clearance = 0.4;         ///< [m] planner clearance: defines the explorable volume
  std::uint64_t seed = 1;         ///< seeds the estimator drift and the depth noise
  /// [m] of flight after a loop-closing flight ends (the agent's mode leaves "loop-closing")
  /// within which a loop closure still counts as active (docs/usage.md, loop_closures_active):
  /// two keyframe spacings, so the keyframe taken on arrival counts.
  double active_closure_window = 2.0;
  DepthCameraOptions camera;      ///< the simulated sensor (its PinholeCamera must be the planner's)
  PoseEstimatorOptions estimator;  ///< drift and loop closures; perfect_odometry switches them off
  /// Asked once per `step`; when it returns true the run ends there as Outcome::Interrupted,
  /// with everything measured until then (a host's Ctrl-C). Empty: never. It must not change
  /// anything else, so an uninterrupted run is the same with or without it.
  std::function<bool()> stop;
  /// Record the frames of a replay (RunRecord::replay) at replay->rate; none: no recording,
  /// and nothing of it runs.
  std::optional<ReplayOptions> replay;
  /// Throws real::Error naming the first invalid field.
  void validate() const;
};

/// The world and task of one run.
struct SimulationTask {
  std::string world_name;
  const World* world = nullptr;  ///< not owned
  Aabb bounds;                   ///< exploration volume V
  Vec3 start_W = Vec3::Zero();   ///< [m] take-off position
  double start_yaw = 0.0;        ///< [rad]
  double resolution = 0.3;       ///< [m] map resolution (ground truth uses the same)
  double v_max = 1.5;            ///< [m/s] recorded in the run
};

/// The task of exploring `scenario` in `world` (its geometry, loadScenarioWorld) at `v_max`:
/// the scenario's name, bounds V, start pose and map resolution. The task points at `world`,
/// which must outlive it.
SimulationTask scenarioTask(const Scenario& scenario, const World& world, double v_max);

/// Simulation options that match the planner `planner` drives with: the simulated camera is
/// its camera and the clearance that defines the explorable volume is its vehicle radius.
/// Everything else keeps SimulationOptions' defaults.
SimulationOptions plannerSimulationOptions(const ExplorerOptions& planner);

/// Progress of a running simulation, for a live display.
struct Progress {
  double t = 0.0;          ///< [s] simulated
  double coverage = 0.0;   ///< [0, 1]
  std::string mode;
  double speed = 0.0;      ///< [m/s]
};
using ProgressCallback = std::function<void(const Progress&)>;

/// Runs one exploration of `task` by `agent` and records everything real-explore writes.
///
/// The planner's world frame P is the estimator's (options.planner_frame): frames are
/// integrated at the estimated camera pose, the setpoints the agent hands out are tracked *in
/// P* (exactly, or by options.vehicle from the estimated pose), and the true vehicle is where
/// the drift puts it. With
/// PlannerFrame::Estimate a loop closure moves P (and the current setpoint) by the
/// estimator's correction and hands the correction to Agent::correctPoses(); the agent must
/// then replan from the corrected setpoint (real::Error otherwise). Ground-truth collision of
/// the true (flown) path ends the run as "collision" at the time of first contact.
///
/// Throws real::Error before simulating when the start is outside the bounds, too close to the
/// world for the clearance or the body, or inside a solid of the world (solidContaining(): the
/// centre of a thick block is far from every surface, yet no place to start).
RunRecord simulate(const SimulationTask& task, Agent& agent, const SimulationOptions& options,
                   const ProgressCallback& progress = {});

}  // namespace real::sim
