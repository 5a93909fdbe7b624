#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "real/core/types.hpp"
#include "real/sim/detail/random.hpp"
#include "real/sim/place_recognition.hpp"
#include "real/sim/pose_graph_optimizer.hpp"

namespace real::sim {

/// The VIO-like pose estimation model; docs/simulation.md explains it.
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

  // Loop closures: a new keyframe may recognise an earlier keyframe that was passed at least
  // loop_min_separation metres of flight ago; place_recognition decides whether it does.
  bool loop_closure = true;
  /// Who recognises a revisit: the bag-of-words model (default) or the former always-detect
  /// rule (place_recognition.rule = Always), with its two gates below.
  PlaceRecognitionOptions place_recognition;
  double loop_distance = 1.5;         ///< [m] Always rule: true positions this close
  double loop_yaw = 0.5;              ///< [rad] Always rule: yaws this close (~29 degrees)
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
  /// What its camera saw (SceneView keys) under the Model rule with a scene view; else empty.
  std::vector<std::int64_t> view;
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
  /// The chance it had (recognitionProbability; 1 under the Always rule).
  double probability = 1.0;
};

/// A new keyframe's place-recognition query under the Model rule: its most likely earlier
/// keyframe, whether or not it was recognised.
struct RecognitionQuery {
  std::size_t current = 0;      ///< keyframe id that asked
  bool candidate = false;       ///< some earlier keyframe had a chance (the fields below are its)
  std::size_t best = 0;         ///< keyframe id with the highest probability
  double probability = 0.0;     ///< recognitionProbability of `best`
  double distance = 0.0;        ///< [m] between the two true positions
  double yaw_difference = 0.0;  ///< [rad] wrapped, current - best
  double overlap = 1.0;         ///< viewOverlap of their views (1 without a scene view)
  bool recognised = false;
};

/// What one update produced.
struct PoseUpdate {
  Pose4 estimate;                 ///< the estimated body pose T_WB the planner sees now
  bool new_keyframe = false;
  std::optional<LoopClosure> loop;  ///< set when this update closed a loop
  /// Set when a new keyframe asked the Model rule (every keyframe outside loop_cooldown).
  std::optional<RecognitionQuery> query;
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

/// The world as the estimator's loop detection sees it (both optional). The Always rule needs
/// line of sight between the two places; the Model rule uses the overlap of the two keyframes'
/// views when it has a scene view, else line of sight as overlap 1 or 0, else overlap 1.
struct EstimatorScene {
  LineOfSight line_of_sight;
  SceneView view;
};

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
/// Which revisits close a loop is options.place_recognition's: under the Model rule each new
/// keyframe is recognised with the highest recognitionProbability of its earlier keyframes,
/// drawn from a random stream of its own (so the odometry noise is the same under both rules).
class PoseEstimator {
 public:
  /// Starts at the known true pose `start` at `time` (keyframe 0). Throws real::Error on bad
  /// options or a non-finite start.
  PoseEstimator(const Pose4& start, double time, std::uint64_t seed,
                const PoseEstimatorOptions& options = {}, LineOfSight line_of_sight = {});
  /// The same, with a scene view for the Model rule's overlap.
  PoseEstimator(const Pose4& start, double time, std::uint64_t seed, const PoseEstimatorOptions& options,
                EstimatorScene scene);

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
  struct Detection {
    std::size_t earlier = 0;
    double probability = 1.0;
  };
  std::optional<Detection> findLoop(const Keyframe& current, PoseUpdate& out);
  std::optional<std::size_t> findLoopAlways(const Keyframe& current) const;
  std::optional<Detection> findLoopModel(const Keyframe& current, PoseUpdate& out);

  PoseEstimatorOptions options_;
  EstimatorScene scene_;
  detail::Rng rng_;
  detail::Rng recognition_rng_;  // the Model rule's draws, apart from the odometry noise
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
