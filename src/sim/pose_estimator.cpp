#include "real/sim/pose_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "real/core/error.hpp"

namespace real::sim {
namespace {

// Odometry edges never get a zero sigma (a keyframe after pure hovering would otherwise be a
// hard constraint that Ceres cannot whiten).
constexpr double kMinSigmaP = 1e-4;    // [m]
constexpr double kMinSigmaYaw = 1e-5;  // [rad]

// The Model rule skips an earlier keyframe whose pose alone leaves less than this fraction of
// recall_matched (beyond 3.2 half-distances or half-yaws): not worth a view overlap.
constexpr double kNegligibleChance = 1e-3;

/// The seed of the Model rule's own random stream: SplitMix64 of the estimator's seed, so that
/// its draws neither share nor shift the odometry noise's stream.
std::uint64_t recognitionSeed(std::uint64_t seed) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

}  // namespace

void PoseEstimatorOptions::validate() const {
  real::detail::requireNonNegative(position_noise_per_metre, "PoseEstimatorOptions.position_noise_per_metre");
  real::detail::requireNonNegative(position_noise_per_radian, "PoseEstimatorOptions.position_noise_per_radian");
  real::detail::requireNonNegative(yaw_noise_per_metre, "PoseEstimatorOptions.yaw_noise_per_metre");
  real::detail::requireNonNegative(yaw_noise_per_radian, "PoseEstimatorOptions.yaw_noise_per_radian");
  real::detail::requirePositive(keyframe_distance, "PoseEstimatorOptions.keyframe_distance");
  real::detail::requirePositive(keyframe_yaw, "PoseEstimatorOptions.keyframe_yaw");
  real::detail::requirePositive(loop_distance, "PoseEstimatorOptions.loop_distance");
  real::detail::requirePositive(loop_yaw, "PoseEstimatorOptions.loop_yaw");
  real::detail::requireNonNegative(loop_min_separation, "PoseEstimatorOptions.loop_min_separation");
  real::detail::requireNonNegative(loop_cooldown, "PoseEstimatorOptions.loop_cooldown");
  real::detail::requirePositive(loop_position_noise, "PoseEstimatorOptions.loop_position_noise");
  real::detail::requirePositive(loop_yaw_noise, "PoseEstimatorOptions.loop_yaw_noise");
  place_recognition.validate();
  graph.validate();
}

PoseEstimator::PoseEstimator(const Pose4& start, double time, std::uint64_t seed,
                             const PoseEstimatorOptions& options, LineOfSight line_of_sight)
    : PoseEstimator(start, time, seed, options, EstimatorScene{std::move(line_of_sight), {}}) {}

PoseEstimator::PoseEstimator(const Pose4& start, double time, std::uint64_t seed,
                             const PoseEstimatorOptions& options, EstimatorScene scene)
    : options_(options), scene_(std::move(scene)), rng_(seed), recognition_rng_(recognitionSeed(seed)) {
  options.validate();
  start.validate("PoseEstimator start");
  real::detail::requireFinite(time, "PoseEstimator time");
  time_ = time;
  truth_ = Pose4{start.p_W, wrapAngle(start.yaw)};
  estimate_ = truth_;
  anchor_ = truth_;
  keyframes_.push_back(Keyframe{0, time, truth_, truth_, 0.0, {}});
}

PoseUpdate PoseEstimator::update(double time, const Pose4& truth_in) {
  truth_in.validate("PoseEstimator::update truth");
  real::detail::requireFinite(time, "PoseEstimator::update time");
  real::detail::require(time >= time_, "PoseEstimator::update time " + real::detail::toString(time) +
                                     " lies before the previous update at " + real::detail::toString(time_));
  const Pose4 truth{truth_in.p_W, wrapAngle(truth_in.yaw)};
  const Pose4 motion = relativePose(truth_, truth);  // true motion in the previous body frame
  const double distance = motion.p_W.norm();
  const double turned = std::abs(motion.yaw);
  time_ = time;
  truth_ = truth;
  path_length_ += distance;
  yaw_turned_ += turned;
  since_distance_ += distance;
  since_yaw_ += turned;

  PoseUpdate out;
  if (options_.perfect_odometry) {
    estimate_ = truth;
  } else {
    const auto& o = options_;
    const double var_p = o.position_noise_per_metre * o.position_noise_per_metre * distance +
                         o.position_noise_per_radian * o.position_noise_per_radian * turned;
    const double var_yaw = o.yaw_noise_per_metre * o.yaw_noise_per_metre * distance +
                           o.yaw_noise_per_radian * o.yaw_noise_per_radian * turned;
    // Always four draws per update, so the random sequence does not depend on the motion. One
    // draw per declaration, z first: the order in which a call's arguments are evaluated is
    // unspecified (GCC goes right to left, clang left to right), so Vec3(normal(), normal(),
    // normal()) drifted differently with each compiler; z, y, x is GCC's order, the one every
    // published run used.
    const double dz = rng_.normal(), dy = rng_.normal(), dx = rng_.normal();
    const Vec3 dp(dx, dy, dz);
    const double dyaw = rng_.normal();
    const Pose4 measured{motion.p_W + std::sqrt(var_p) * dp, motion.yaw + std::sqrt(var_yaw) * dyaw};
    estimate_ = composePose(estimate_, measured);
    edge_var_p_ += var_p;
    edge_var_yaw_ += var_yaw;
  }

  if (since_distance_ >= options_.keyframe_distance || since_yaw_ >= options_.keyframe_yaw) {
    out.new_keyframe = true;
    const bool detect = !options_.perfect_odometry && options_.loop_closure;
    Keyframe kf{keyframes_.size(), time, truth, estimate_, path_length_, {}};
    if (detect && options_.place_recognition.rule == PlaceRecognitionRule::Model && scene_.view) {
      kf.view = scene_.view(truth);
    }
    keyframes_.push_back(std::move(kf));
    const Keyframe& current = keyframes_.back();
    edges_.push_back(PoseGraphEdge{current.id - 1, current.id, relativePose(anchor_, estimate_),
                                   std::max(kMinSigmaP, std::sqrt(edge_var_p_)),
                                   std::max(kMinSigmaYaw, std::sqrt(edge_var_yaw_))});
    since_distance_ = since_yaw_ = edge_var_p_ = edge_var_yaw_ = 0.0;

    const std::optional<Detection> found = detect ? findLoop(current, out) : std::nullopt;
    if (found) {
      const Keyframe& old = keyframes_[found->earlier];
      Pose4 measured = relativePose(old.truth, truth);
      const double nz = rng_.normal(), ny = rng_.normal(), nx = rng_.normal();  // z first, as above
      measured.p_W += options_.loop_position_noise * Vec3(nx, ny, nz);
      measured.yaw = wrapAngle(measured.yaw + options_.loop_yaw_noise * rng_.normal());
      edges_.push_back(PoseGraphEdge{found->earlier, current.id, measured, options_.loop_position_noise,
                                     options_.loop_yaw_noise});
      std::vector<Pose4> initial;
      initial.reserve(keyframes_.size());
      for (const Keyframe& k : keyframes_) initial.push_back(k.estimate);
      const PoseGraphResult solved = optimizePoseGraph(initial, edges_, 0, options_.graph);
      for (std::size_t i = 0; i < keyframes_.size(); ++i) {
        const Pose4& after = solved.poses[i];
        out.corrections.push_back(KeyframeCorrection{i, keyframes_[i].time, initial[i], after});
        keyframes_[i].estimate = after;
      }
      const Pose4& before = initial.back();
      const Pose4& after = keyframes_.back().estimate;
      const double c_yaw = wrapAngle(after.yaw - before.yaw);
      const Pose4 rotated = composePose(Pose4{Vec3::Zero(), c_yaw}, Pose4{before.p_W, 0.0});
      out.current_correction = Pose4{after.p_W - rotated.p_W, c_yaw};
      estimate_ = after;
      LoopClosure loop{found->earlier, current.id, time, measured, truth.p_W, found->probability};
      loops_.push_back(loop);
      out.loop = loop;
      last_loop_path_ = path_length_;
      any_loop_ = true;
    }
    anchor_ = estimate_;
  }
  out.estimate = estimate_;
  return out;
}

Pose4 correctPastPose(const PoseUpdate& update, double time, const Pose4& pose) {
  const auto& c = update.corrections;
  // The latest keyframe taken at or before `time` (keyframe times do not decrease with id).
  const auto after = std::upper_bound(c.begin(), c.end(), time,
                                      [](double t, const KeyframeCorrection& k) { return t < k.time; });
  if (after == c.begin()) return pose;  // before keyframe 0, or no loop closure
  const KeyframeCorrection& k = *(after - 1);
  return composePose(k.after, relativePose(k.before, pose));
}

std::optional<PoseEstimator::Detection> PoseEstimator::findLoop(const Keyframe& current, PoseUpdate& out) {
  if (options_.place_recognition.rule == PlaceRecognitionRule::Model) return findLoopModel(current, out);
  const std::optional<std::size_t> earlier = findLoopAlways(current);
  if (!earlier) return std::nullopt;
  return Detection{*earlier, 1.0};
}

std::optional<PoseEstimator::Detection> PoseEstimator::findLoopModel(const Keyframe& current, PoseUpdate& out) {
  // One draw per keyframe, needed or not: the stream's position is the keyframe count, whatever
  // the world and the path.
  const double u = recognition_rng_.uniform();
  if (any_loop_ && current.path_length - last_loop_path_ < options_.loop_cooldown) return std::nullopt;
  const PlaceRecognitionOptions& pr = options_.place_recognition;
  RecognitionQuery best;
  best.current = current.id;
  for (const Keyframe& k : keyframes_) {
    if (current.path_length - k.path_length < options_.loop_min_separation) break;  // ids grow with path
    // The pose's chance first: the overlap can only lower it (to 0), so a keyframe that cannot
    // beat the best one needs no overlap.
    const double chance = recognitionProbability(pr, k.truth, current.truth, 1.0);
    if (!(chance > kNegligibleChance * pr.recall_matched) || (best.candidate && chance <= best.probability)) continue;
    double overlap = 1.0;
    if (scene_.view) {
      overlap = viewOverlap(k.view, current.view);
    } else if (scene_.line_of_sight) {
      overlap = scene_.line_of_sight(current.truth.p_W, k.truth.p_W) ? 1.0 : 0.0;
    }
    const double p = recognitionProbability(pr, k.truth, current.truth, overlap);
    if (p <= 0.0) continue;
    best = RecognitionQuery{current.id, true, k.id, p, (current.truth.p_W - k.truth.p_W).norm(),
                            wrapAngle(current.truth.yaw - k.truth.yaw), overlap, false};
  }
  best.recognised = best.candidate && u < best.probability;
  out.query = best;
  if (!best.recognised) return std::nullopt;
  return Detection{best.best, best.probability};
}

std::optional<std::size_t> PoseEstimator::findLoopAlways(const Keyframe& current) const {
  if (any_loop_ && current.path_length - last_loop_path_ < options_.loop_cooldown) return std::nullopt;
  std::optional<std::size_t> best;
  double best_distance = std::numeric_limits<double>::infinity();
  for (const Keyframe& k : keyframes_) {
    if (current.path_length - k.path_length < options_.loop_min_separation) break;  // ids grow with path
    const double d = (k.truth.p_W - current.truth.p_W).norm();
    if (d > options_.loop_distance || d >= best_distance) continue;
    if (std::abs(wrapAngle(k.truth.yaw - current.truth.yaw)) > options_.loop_yaw) continue;
    if (scene_.line_of_sight && !scene_.line_of_sight(current.truth.p_W, k.truth.p_W)) continue;
    best = k.id;
    best_distance = d;
  }
  return best;
}

}  // namespace real::sim
