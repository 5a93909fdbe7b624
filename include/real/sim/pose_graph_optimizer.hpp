#pragma once

#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include "real/core/types.hpp"

namespace real::sim {

/// A 4-DoF pose: position and yaw about +z (roll and pitch are observable from gravity in VIO,
/// so drift and loop corrections act on these four only, as in VINS-Fusion's pose graph).
struct Pose4 {
  Vec3 p_W = Vec3::Zero();  ///< [m]
  double yaw = 0.0;         ///< [rad]

  /// Throws real::Error naming `what` on a non-finite field.
  void validate(const std::string& what = "Pose4") const {
    real::detail::requireFinite(p_W, what + ".p_W");
    real::detail::requireFinite(yaw, what + ".yaw");
  }
};

/// Pose of `b` in the frame of `a`: (R_z(-a.yaw) (b.p - a.p), wrap(b.yaw - a.yaw)).
Pose4 relativePose(const Pose4& a, const Pose4& b);
/// `a` followed by `rel` (the inverse of relativePose: compose(a, relativePose(a, b)) == b).
Pose4 composePose(const Pose4& a, const Pose4& rel);

/// One relative-pose measurement between two nodes: "node `to` seen from node `from`".
struct PoseGraphEdge {
  std::size_t from = 0;
  std::size_t to = 0;
  Pose4 T_from_to;          ///< measured relative pose (relativePose convention)
  double sigma_p = 0.1;     ///< [m] standard deviation of each position component
  double sigma_yaw = 0.01;  ///< [rad] standard deviation of the yaw
};

struct PoseGraphOptions {
  int max_iterations = 100;           ///< Levenberg–Marquardt iterations
  double function_tolerance = 1e-12;  ///< relative cost decrease that counts as converged
  /// Throws real::Error naming the first bad field.
  void validate() const;
};

enum class PoseGraphStatus {
  Converged,     ///< a tolerance was met
  NoConvergence  ///< max_iterations ran out; poses are the best found
};

struct PoseGraphResult {
  PoseGraphStatus status = PoseGraphStatus::Converged;
  std::vector<Pose4> poses;   ///< optimised poses, yaw wrapped to (-pi, pi]
  double initial_cost = 0.0;  ///< 0.5 * sum of squared whitened residuals at the start
  double final_cost = 0.0;
  int iterations = 0;
};

/// Least-squares 4-DoF pose graph (Ceres, single-threaded so results are bit-reproducible).
/// Each edge contributes the whitened residual
///   r = [ (R_z(yaw_from)^T (p_to - p_from) - dp) / sigma_p ;  wrap(yaw_to - yaw_from - dyaw) / sigma_yaw ]
/// and node `fixed` is held constant (it fixes the gauge: the first keyframe, whose pose the
/// estimator knows). Throws real::Error on an edge naming a missing node, a node equal to
/// itself, non-finite input, non-positive sigmas, or `fixed` out of range.
PoseGraphResult optimizePoseGraph(const std::vector<Pose4>& initial,
                                  const std::vector<PoseGraphEdge>& edges, std::size_t fixed,
                                  const PoseGraphOptions& options = {});

}  // namespace real::sim
