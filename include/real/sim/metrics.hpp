#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "real/core/types.hpp"
#include "real/sim/ground_truth.hpp"
#include "real/sim/run_record.hpp"

namespace real::sim {

/// Options of the run metrics (docs/simulation.md, Metrics).
struct MetricsOptions {
  /// [s] no progress for this long is "stuck" (IV.B: 5 min). Progress is a rise of the coverage
  /// or of the known fraction (recordCoverage): under pose drift the coverage (voxels labelled
  /// right) can stall or fall while the map still learns new parts of V, which is exploration
  /// going on, not a stuck vehicle.
  double stuck_time = 300.0;
  /// [fraction of the explorable volume] a rise smaller than this since the last progress is not
  /// progress (a voxel flickering at a wall must not keep a run alive).
  double min_progress = 1e-3;
  /// [m/s] a speed below this is rest (Metrics::rest_time_s, stops, turn_in_place_rad): a
  /// tenth of the default v_max, so a vehicle speeding up from rest or braking to it spends a
  /// few steps below it (docs/simulation.md, Metrics).
  double rest_speed = 0.15;
  /// [m/s] the run's speed limit, which max_speed_ratio divides by (simulate() passes
  /// SimulationTask::v_max, the agent's v_max).
  double v_max = 1.5;

  /// Throws real::Error naming the first bad field.
  void validate() const;
};

/// Percentiles of one planning mode's compute times.
struct LatencyStats {
  std::size_t count = 0;
  double p50_ms = 0.0;
  double p99_ms = 0.0;
  double mean_ms = 0.0;
  double max_ms = 0.0;
};

/// The q-th percentile (q in [0, 100]) with linear interpolation between closest ranks: the
/// value at rank q / 100 * (n - 1) of the sorted samples (NumPy's default, "type 7").
/// Throws real::Error on no samples, a non-finite sample or q outside [0, 100].
double percentile(std::vector<double> samples, double q);
/// count, p50, p99, mean and max of `samples_ms` (all zero for no samples).
LatencyStats latencyStats(const std::vector<double>& samples_ms);

/// Everything a run is judged by (IV.B; docs/usage.md, metrics.json).
struct Metrics {
  std::optional<double> exploration_time_s;   ///< when the planner reported finished
  std::optional<double> t90_s, t95_s, t99_s;  ///< first recorded time coverage reached 90/95/99 %
  double coverage = 0.0;                      ///< last recorded coverage [0, 1]
  /// Last recorded by recordCoverage(t, Coverage): the fraction of the explorable volume
  /// labelled at all, and the wrongly labelled fractions by kind (0 when recorded without).
  double known_fraction = 0.0;
  double free_as_occupied = 0.0;
  double occupied_as_free = 0.0;
  double explorable_volume_m3 = 0.0;
  double explored_volume_m3 = 0.0;            ///< last recorded
  double path_length_m = 0.0;
  double mean_speed_mps = 0.0;                ///< path length / (end time - start time)
  int collisions = 0;
  bool stuck = false;                         ///< no progress (stuck()) for stuck_time at the end
  std::optional<double> pose_rmse_m;          ///< APE RMSE of estimated vs true positions
  int loop_closures = 0;
  /// Of loop_closures: those recorded as active loop closing (recordLoopClosure), and the rest.
  int loop_closures_active = 0;
  int loop_closures_passive = 0;
  std::map<std::string, LatencyStats> planning_latency;  ///< per planning mode
  double sim_time_s = 0.0;                    ///< end time - start time

  // How the vehicle moved (recordMotion: differences between consecutive poses).
  double rest_time_s = 0.0;        ///< [s] time with speed < MetricsOptions::rest_speed
  int stops = 0;                   ///< entries into rest from motion (the start at rest is none)
  double turn_in_place_rad = 0.0;  ///< [rad] sum of |Δyaw| while at rest
  double max_speed_ratio = 0.0;    ///< max speed / MetricsOptions::v_max
  double max_yaw_rate = 0.0;       ///< [rad/s] max |ψ̇|
  double max_accel = 0.0;          ///< [m/s²] max |a|
  // Global flights (recordGlobalPlan / recordGlobalArrival).
  int global_plans = 0;            ///< global flights handed out
  int global_arrivals = 0;         ///< of those, the ones that reached their goal
};

/// Accumulates a run's measurements as the simulation loop produces them. Times must not
/// decrease within each kind of record. Every value is a plain sum or comparison in call order,
/// so the same calls give bit-identical metrics.
class MetricsRecorder {
 public:
  /// `explorable_volume_m3` from GroundTruth::explorableVolume(); `start_time` [s] of the run.
  explicit MetricsRecorder(double explorable_volume_m3, double start_time = 0.0,
                           const MetricsOptions& options = {});

  /// Coverage (GroundTruth::coverage) at time t; `known_fraction` (Coverage::known_fraction,
  /// in [coverage, 1]) is optional: without it only the coverage counts as progress.
  void recordCoverage(double t, double coverage, double explored_volume_m3,
                      std::optional<double> known_fraction = std::nullopt);
  /// The same from one GroundTruth::coverage result, with its known fraction and wrong labels.
  void recordCoverage(double t, const Coverage& c);
  /// True and estimated position at time t (one APE sample).
  void recordPose(double t, const Vec3& p_true_W, const Vec3& p_est_W);
  /// The vehicle's cumulative path length [m] at time t (Vehicle::pathLength()).
  void recordPathLength(double t, double path_length_m);
  /// One planning call of `mode` ("local", "global", "loop_closing", ...) that took `ms`.
  void recordPlanning(const std::string& mode, double ms);
  void recordCollision(double t);
  /// A loop closure at time t; `active` when the planner's active loop closing earned it
  /// (docs/usage.md defines it as the simulator records it).
  void recordLoopClosure(double t, bool active = false);
  /// The planner reported exploration finished at time t (the first report counts).
  void recordFinished(double t);
  /// The vehicle's pose at time t, once at the start and then after every simulation step
  /// (simulate(): the true body's, less the estimator's per-step correction; docs/simulation.md,
  /// Metrics). Each record after the first closes an interval [t_prev, t] with velocity
  /// Δp / Δt and yaw rate wrap(Δyaw) / Δt (the short way round), and from the second interval
  /// on an acceleration: the change of velocity from the previous interval over the time
  /// between their midpoints. An interval slower than rest_speed is rest; entering it from
  /// motion is a stop. A record at the previous record's time closes no interval and is
  /// ignored. Throws real::Error on a non-finite pose or time, or a time before the previous
  /// record's.
  void recordMotion(double t, const Vec3& p_W, double yaw);
  /// A global flight (a graph path in the planner's "global" mode) was handed out at time t.
  void recordGlobalPlan(double t);
  /// A global flight reached its goal at time t (AgentStep::goal_reached in "global" mode).
  void recordGlobalArrival(double t);

  /// The stuck rule at time t: neither the coverage nor the known fraction rose by min_progress
  /// (each against its own value at its last progress) for stuck_time.
  bool stuck(double t) const;
  /// The metrics of the run ended at `end_time` (>= every recorded time).
  Metrics summary(double end_time) const;
  /// Copies summary(end_time) into the matching RunRecord fields, sets the outcome
  /// (Collision > Complete > Stuck > Timeout) and the local / global planning times
  /// (modes "local" and every other mode, respectively).
  void fill(RunRecord& record, double end_time) const;

 private:
  void requireTime(double t, double& last, const char* what) const;

  MetricsOptions options_;
  double explorable_volume_m3_;
  double start_time_;
  double last_coverage_time_, last_pose_time_, last_path_time_, last_event_time_, last_motion_time_;
  double coverage_ = 0.0, explored_volume_m3_ = 0.0;
  double known_fraction_ = 0.0, free_as_occupied_ = 0.0, occupied_as_free_ = 0.0;
  double progress_coverage_ = 0.0, progress_known_ = 0.0, progress_time_;
  std::optional<double> finished_, t90_, t95_, t99_;
  double squared_error_sum_ = 0.0;
  std::size_t pose_samples_ = 0;
  double path_length_ = 0.0;
  int collisions_ = 0, loop_closures_ = 0, loop_closures_active_ = 0;
  std::map<std::string, std::vector<double>> planning_ms_;
  /// The motion so far (recordMotion).
  struct Motion {
    bool started = false;           ///< a first pose was recorded
    Vec3 p_W = Vec3::Zero();        ///< the last recorded pose
    double yaw = 0.0;
    std::optional<Vec3> v_W;        ///< the last interval's velocity
    double v_time = 0.0;            ///< [s] the midpoint of that interval
    bool at_rest = true;            ///< the last interval was rest (the start counts as rest)
    double rest_time = 0.0, turn_in_place = 0.0;
    int stops = 0;
    double max_speed = 0.0, max_yaw_rate = 0.0, max_accel = 0.0;
  } motion_;
  int global_plans_ = 0, global_arrivals_ = 0;
};

}  // namespace real::sim
