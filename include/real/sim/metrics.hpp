#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "real/core/types.hpp"
#include "real/sim/ground_truth.hpp"
#include "real/sim/run_record.hpp"

namespace real::sim {

/// Options of the run metrics (docs/simulation.md).
struct MetricsOptions {
  /// [s] no progress for this long is "stuck" (IV.B: 5 min). Progress is a rise of the coverage
  /// or of the known fraction (recordCoverage): under pose drift the coverage (voxels labelled
  /// right) can stall or fall while the map still learns new parts of V, which is exploration
  /// going on, not a stuck vehicle.
  double stuck_time = 300.0;
  /// [fraction of the explorable volume] a rise smaller than this since the last progress is not
  /// progress (a voxel flickering at a wall must not keep a run alive).
  double min_progress = 1e-3;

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

/// Everything a run is judged by (IV.B; docs/simulation.md).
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
  double last_coverage_time_, last_pose_time_, last_path_time_, last_event_time_;
  double coverage_ = 0.0, explored_volume_m3_ = 0.0;
  double known_fraction_ = 0.0, free_as_occupied_ = 0.0, occupied_as_free_ = 0.0;
  double progress_coverage_ = 0.0, progress_known_ = 0.0, progress_time_;
  std::optional<double> finished_, t90_, t95_, t99_;
  double squared_error_sum_ = 0.0;
  std::size_t pose_samples_ = 0;
  double path_length_ = 0.0;
  int collisions_ = 0, loop_closures_ = 0, loop_closures_active_ = 0;
  std::map<std::string, std::vector<double>> planning_ms_;
};

}  // namespace real::sim
