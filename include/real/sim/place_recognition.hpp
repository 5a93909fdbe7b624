#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "real/map/depth_image.hpp"
#include "real/sim/pose_graph_optimizer.hpp"

namespace real::sim {

class RayCaster;

/// Which rule decides that a new keyframe recognises the place of an earlier one
/// (docs/simulation.md, "Place recognition").
enum class PlaceRecognitionRule {
  /// Bag-of-words place recognition as a chance: the probability that a revisit is recognised
  /// is recall_matched from the same viewpoint and falls with the distance and the yaw between
  /// the two camera poses; below min_overlap of shared view it is zero
  /// (recognitionProbability). Calibrated to DBoW2 as VINS-Mono/Fusion use it.
  Model,
  /// The rule before the model: every keyframe whose true pose comes within loop_distance and
  /// loop_yaw of an earlier keyframe with line of sight closes a loop with the nearest one,
  /// always. Kept to reproduce earlier runs.
  Always,
};

/// "model" or "always".
const char* toString(PlaceRecognitionRule rule);
/// The rule named `name` ("model", "always"); throws real::Error naming the value otherwise.
PlaceRecognitionRule placeRecognitionRuleFromString(const std::string& name);

/// The place-recognition model of the simulated estimator (docs/simulation.md, "Place
/// recognition", has the published figures behind every default).
struct PlaceRecognitionOptions {
  PlaceRecognitionRule rule = PlaceRecognitionRule::Model;

  // The Model rule: p = recall_matched * 2^-(d / distance_half)^2 * 2^-(dyaw / yaw_half)^2
  // when the two views overlap by at least min_overlap, else 0.
  /// [0, 1] recall of a revisit from the very same camera pose (DBoW2 on real datasets: 0.31 to
  /// 0.81 at 100 % precision, the highest where revisits follow the same lane)
  double recall_matched = 0.8;
  /// [m] distance between the two camera centres at which the probability halves (BRIEF
  /// descriptors have no scale invariance)
  double distance_half = 1.0;
  /// [rad] yaw difference at which the probability halves (30 deg; a 90 deg difference leaves
  /// 2^-9 of recall_matched)
  double yaw_half = 0.5235987755982988;
  /// [0, 1] the least view overlap (viewOverlap) that can be recognised: DBoW2's normalised
  /// similarity threshold alpha = 0.3
  double min_overlap = 0.3;

  // The coarse view behind the overlap (rayCastSceneView).
  int view_columns = 48;     ///< [rays] across the camera's field of view
  int view_rows = 36;        ///< [rays] down it
  /// [m] edge of the voxels that make a view's "words": several rays hit each one within
  /// r_max, so two views from nearby poses share the voxels they both see
  double view_voxel = 0.5;

  /// Throws real::Error naming the first bad field and its value.
  void validate() const;
};

/// The probability that a keyframe at true body pose `current` recognises the place of the
/// keyframe at `earlier` under the Model rule, given the overlap of their views
/// (viewOverlap; pass 1 when it is not known): recall_matched * 2^-(d / distance_half)^2 *
/// 2^-(|dyaw| / yaw_half)^2, d the distance between the positions and dyaw the wrapped yaw
/// difference, or 0 when overlap < min_overlap.
double recognitionProbability(const PlaceRecognitionOptions& options, const Pose4& earlier, const Pose4& current,
                              double overlap = 1.0);

/// What a camera sees from a true body pose: the surface voxels its view hits, as sorted,
/// unique keys (viewKey). Empty: nothing within range.
using SceneView = std::function<std::vector<std::int64_t>(const Pose4& truth)>;

/// The key of the voxel of edge `voxel` [m] that holds p_W (21 bits per axis, so +-1e6 voxels).
std::int64_t viewKey(const Vec3& p_W, double voxel);

/// How much of the same scene two views (sorted, unique keys) see: |A n B| / max(|A|, |B|), the
/// L1 bag-of-words similarity DBoW2 scores (1 - |v_a/|v_a| - v_b/|v_b||_1 / 2) if every visible
/// voxel were one visual word of equal weight. 0 when either view is empty.
double viewOverlap(const std::vector<std::int64_t>& a, const std::vector<std::int64_t>& b);

/// A SceneView that casts options.view_columns x options.view_rows rays, spread evenly over
/// `camera`'s field of view, from the camera at the body pose (cameraPoseFromBody) through
/// `caster`, keeping hits within camera.max_range. `caster` must outlive the view.
SceneView rayCastSceneView(const RayCaster& caster, const PinholeCamera& camera,
                           const PlaceRecognitionOptions& options);

}  // namespace real::sim
