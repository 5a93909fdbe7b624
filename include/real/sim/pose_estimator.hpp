#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "real/core/types.hpp"
#include "real/sim/detail/random.hpp"
#include "real/sim/pose_graph_optimizer.hpp"

namespace real::sim {

/// The VIO-like pose estimation model (issue 8, item 5); docs/simulation.md explains it.
/// Noise densities are "standard deviation per square root of motion": a random walk whose
/// variance grows linearly with the distance flown and the yaw turned, independent of the
/// update rate.
struct PoseEstimatorOptions {
  bool perfect_odometry = false;  ///< the estimate is the true pose (no drift, no loop closures)

  // Drift of each update's measured motion (body-frame position per axis, and yaw).
  double position_noise_per_metre = 0.04;   ///< [m/sqrt(m)] per metre flown
  double position_noise_per_radian = 0.04;  ///< [m/sqrt(rad)] per radian of yaw turned
  double yaw_noise_per_metre = 5e-4;        ///< [rad/sqrt(m)] per metre flown
  double yaw_noise_per_radian = 5e-3;       ///< [rad/sqrt(rad)] per radian turned (yawing harms VIO most)

  // Keyframes: a new one after this much motion since the last.
  double keyframe_distance = 1.0;  ///< [m]
  double keyframe_yaw = 0.35;      ///< [rad] (20 degrees)

  // Loop closures: a new keyframe closes a loop with an earlier keyframe whose true pose is
  // within loop_distance and loop_yaw, is visible (line of sight), and was passed at least
  // loop_min_separation metres of flight ago.
  bool loop_closure = true;
  double loop_distance = 1.5;         ///< [m]
  double loop_yaw = 0.5;              ///< [rad] (~29 degrees; a camera must see the same place)
  double loop_min_separation = 10.0;  ///< [m] of flight between the two keyframes
  double loop_cooldown = 3.0;         ///< [m] of flight after a closure before the next one
  double loop_position_noise = 0.05;  ///< [m] std of each position component of the constraint
  double loop_yaw_noise = 0.01;       ///< [rad] std of its yaw
  PoseGraphOptions graph;

  /// Throws real::Error naming the first bad field.
  void validate() const;
};

/// A keyframe of the pose graph.
struct Keyframe {
  std::size_t id = 0;
  double time = 0.0;          ///< [s]
  Pose4 truth;                ///< true pose when it was taken
  Pose4 estimate;             ///< current estimate (moves when loops close)
  double path_length = 0.0;   ///< [m] true distance flown when it was taken
};

/// One keyframe's estimate before and after a loop closure's optimisation.
struct KeyframeCorrection {
  std::size_t id = 0;
  double time = 0.0;  ///< [s] when the keyframe was taken
  Pose4 before;
  Pose4 after;
};

/// A loop constraint that was added to the graph.
struct LoopClosure {
  std::size_t earlier = 0;  ///< keyframe id of the revisited place
  std::size_t current = 0;  ///< keyframe id that closed the loop
  double time = 0.0;        ///< [s]
  Pose4 measured;           ///< relativePose(earlier, current): truth plus loop noise
  Vec3 p_true_W = Vec3::Zero();  ///< [m] where the vehicle truly was
};

/// What one update produced.
struct PoseUpdate {
  Pose4 estimate;                 ///< the estimated body pose T_WB the planner sees now
  bool new_keyframe = false;
  std::optional<LoopClosure> loop;  ///< set when this update closed a loop
  /// Every keyframe's estimate before and after the loop closure's optimisation (empty
  /// without one), in id order (keyframe 0 is fixed, so its two are equal). Forward it to the
  /// planner's pose-correction hook through correctPastPose().
  std::vector<KeyframeCorrection> corrections;
  /// The world-frame 4-DoF correction C of the current pose: estimate_after =
  /// composePose(C, estimate_before) (rotate by C.yaw about the world origin, then translate by
  /// C.p_W). Identity without a loop closure.
  Pose4 current_correction;
};

/// Where a pose the estimator reported at `time` (before `update`'s loop closure) lies after
/// it: moved rigidly with the latest keyframe taken at or before `time`,
/// after_k * (before_k^-1 * pose), so its pose relative to that keyframe is kept. Unchanged
/// when `update` closed no loop. This is how a planner's graph nodes, stamped with the time they
/// were made, follow the estimator's correction (PoseGraph::updateNodePoses).
Pose4 correctPastPose(const PoseUpdate& update, double time, const Pose4& pose);

/// Line of sight between two true positions (the camera at a sees b); empty = always visible.
using LineOfSight = std::function<bool(const Vec3& a_W, const Vec3& b_W)>;

/// Simulated visual-inertial odometry with loop closures.
///
/// Each update's true motion since the previous one, in the previous body frame (dp_B, dyaw),
/// is measured with independent Gaussian noise of variance
///   var_p   = position_noise_per_metre^2 |dp_B| + position_noise_per_radian^2 |dyaw|  (per axis)
///   var_yaw = yaw_noise_per_metre^2 |dp_B|      + yaw_noise_per_radian^2 |dyaw|
/// and integrated onto the estimate with the *estimated* yaw, so yaw drift bends all later
/// motion (the dominant error of VIO, whose yaw is unobservable). Keyframes form a 4-DoF pose
/// graph (odometry edges weighted by the accumulated variances); a loop closure adds the true
/// relative pose plus loop noise and re-optimises the whole graph with keyframe 0 fixed.
class PoseEstimator {
 public:
  /// Starts at the known true pose `start` at `time` (keyframe 0). Throws real::Error on bad
  /// options or a non-finite start.
  PoseEstimator(const Pose4& start, double time, std::uint64_t seed,
                const PoseEstimatorOptions& options = {}, LineOfSight line_of_sight = {});

  /// Feeds the true pose at `time` (>= the previous time). Throws real::Error on a non-finite
  /// pose or a time in the past, leaving the estimator unchanged.
  PoseUpdate update(double time, const Pose4& truth);

  const Pose4& estimate() const { return estimate_; }
  const std::vector<Keyframe>& keyframes() const { return keyframes_; }
  const std::vector<LoopClosure>& loopClosures() const { return loops_; }
  const std::vector<PoseGraphEdge>& graphEdges() const { return edges_; }
  const PoseEstimatorOptions& options() const { return options_; }
  /// [m] true distance flown, [rad] true yaw turned.
  double pathLength() const { return path_length_; }
  double yawTurned() const { return yaw_turned_; }

 private:
  std::optional<std::size_t> findLoop(const Keyframe& current) const;

  PoseEstimatorOptions options_;
  LineOfSight line_of_sight_;
  detail::Rng rng_;
  double time_ = 0.0;
  Pose4 truth_;         // previous true pose
  Pose4 estimate_;
  Pose4 anchor_;        // estimate just after the last keyframe (start of the running odometry edge)
  double edge_var_p_ = 0.0, edge_var_yaw_ = 0.0;     // variance accumulated since the last keyframe
  double since_distance_ = 0.0, since_yaw_ = 0.0;    // motion since the last keyframe
  double path_length_ = 0.0, yaw_turned_ = 0.0;
  double last_loop_path_ = 0.0;
  bool any_loop_ = false;
  std::vector<Keyframe> keyframes_;
  std::vector<PoseGraphEdge> edges_;
  std::vector<LoopClosure> loops_;
};

}  // namespace real::sim
