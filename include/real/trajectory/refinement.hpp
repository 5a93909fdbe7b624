#pragma once

#include <functional>
#include <optional>
#include <vector>

#include "real/core/types.hpp"
#include "real/trajectory/min_snap_segment.hpp"
#include "real/trajectory/trajectory.hpp"

namespace real {

/// The minimum-snap trajectory through fixed points (eq. 2 summed over segments, eq. 10):
/// `points_W` holds q_0 .. q_M, segment i runs from q_i to q_{i+1} over durations[i]; start
/// and end fix p, v, a, j at q_0 and q_M (their row 0 is ignored in favour of the points).
/// Interior points fix position only, and the optimum is then continuous up to the 6th
/// derivative there (snap included).
///
/// Solved as one problem, not piece by piece: the unknowns are v, a, j at the M - 1 interior
/// points, each segment's snap cost is a quadratic form in its end states (H(T) = M(T)^-T Q(T)
/// M(T)^-1, scaled from T = 1), and stationarity gives a symmetric positive definite block
/// tridiagonal system with 3 x 3 blocks, solved by block Thomas elimination in O(M) for all
/// axes at once. This is the same optimum as MINCO's banded coefficient system.
/// Throws real::Error naming the field on non-finite input, a size mismatch or a duration <= 0.
std::vector<PolynomialSegment<3>> solveMinimumSnap(const BoundaryState<3>& start,
                                                   const std::vector<Vec3>& points_W,
                                                   const BoundaryState<3>& end,
                                                   const std::vector<double>& durations);

/// Options of trajectory refinement (section III.H).
struct RefinementOptions {
  double v_max = 1.5;  ///< [m/s] T_i = l_i / v_max (eq. 10)
  /// Lengthen the first and last segment when the trajectory starts or ends slower than v_max:
  /// T_i = (l_i / v_max) min(2 v_max / (s_i + s_{i+1}), 35/16), with s = v_max at interior
  /// points and the start / end speed (capped at v_max) at the ends, so the mean speed of a
  /// segment runs from its end speeds instead of overshooting v_max. Interior segments keep
  /// eq. 10 exactly; false applies eq. 10 everywhere.
  bool ease_ends = true;
  /// [m] bound on the arc length between checked samples, in (0, 0.3] (the 0.3 m voxel of
  /// Table I, as PeacockOptions); an Ok result always has samples.max_gap <= sample_spacing.
  double sample_spacing = 0.1;
  int max_repair_iterations = 6;  ///< rounds of midpoint insertion before RepairFailed

  /// Throws real::Error naming the field and value.
  void validate() const;
};

/// | Status        | meaning                                                          |
/// |---------------|------------------------------------------------------------------|
/// | Ok            | trajectory passes every waypoint and every sample is clear        |
/// | AlreadyThere  | every waypoint is within 1 mm of the start: nothing to fly        |
/// | PathBlocked   | the straight path itself is not clear (bad corridor): no repair   |
/// | RepairFailed  | still leaves the corridor (or a segment cannot be sampled within   |
/// |               | sample_spacing, e.g. kilometres of arc) after max_repair_iterations |
enum class RefinementStatus { Found, AlreadyThere, PathBlocked, RepairFailed };

/// The value's name, e.g. "found" (static storage).
inline const char* toString(RefinementStatus value) {
  switch (value) {
    case RefinementStatus::Found: return "found";
    case RefinementStatus::AlreadyThere: return "already-there";
    case RefinementStatus::PathBlocked: return "path-blocked";
    case RefinementStatus::RepairFailed: return "repair-failed";
  }
  return "unknown";
}

struct RefinementResult {
  RefinementStatus status = RefinementStatus::RepairFailed;
  Trajectory trajectory;               ///< empty unless Ok; starts at start.time
  std::vector<Vec3> waypoints_W;       ///< points passed through: start, waypoints, inserted midpoints
  std::vector<double> durations;       ///< [s] per segment
  PathSamples samples;                 ///< the checked samples (max_gap bounds the arc between them)
  int repair_iterations = 0;           ///< rounds of midpoint insertion that were needed
};

/// "Is this point clear?" The caller makes it conservative: a ball of radius r + max_gap / 2
/// (max_gap <= sample_spacing) around the point is free, so clear samples imply a clear tube.
using PointPredicate = std::function<bool(const Vec3&)>;

/// Refines a graph path (straight edges start.p_W -> waypoints_W[0] -> ... -> back) into one
/// minimum-snap trajectory (eq. 10), from the vehicle's p, v, a, j to rest (or to
/// `end_velocity_W`, with zero acceleration and jerk). Yaw follows the velocity (fallback
/// start.yaw); turn at the ends with Trajectory::hoverTurn / appendYawTurn.
///
/// Corner cutting: the smooth curve may leave the corridor of the straight edges. Every sample
/// is tested with `is_clear`; each segment with a failing sample gets the midpoint of its
/// straight edge as a new waypoint and the whole problem is re-solved (the curve is pulled
/// towards the polyline; with shorter segments its deviation shrinks with the segment length).
/// After max_repair_iterations rounds the result is RepairFailed with no trajectory: a refined
/// trajectory never leaves the corridor. Before solving, the edges themselves are sampled and
/// tested: a blocked edge is PathBlocked.
/// Throws real::Error naming the field on non-finite input or invalid options.
RefinementResult refineTrajectory(const FlatState& start, const std::vector<Vec3>& waypoints_W,
                                  const std::optional<Vec3>& end_velocity_W, const PointPredicate& is_clear,
                                  const RefinementOptions& options = {});

}  // namespace real
