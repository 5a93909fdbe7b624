#pragma once

#include <cstddef>
#include <string_view>
#include <vector>

#include <Eigen/Geometry>

#include "real/core/types.hpp"
#include "real/trajectory/polynomial.hpp"

namespace real {

/// How a trajectory piece chooses its heading.
enum class YawMode {
  /// psi(t) = atan2(v_y, v_x): the camera looks where the vehicle flies (section III.D, the
  /// 4-D Peacock trajectory). Where the horizontal speed is below kHeadingSpeed the heading of
  /// the nearest instant of the piece that moves is used (so a stop keeps its last heading),
  /// and the piece's fallback yaw when the piece never moves.
  FollowVelocity,
  /// psi(t) is a given smooth polynomial (yaw turns, facing a cluster, matching a node's yaw).
  Profile,
};

/// The value's name, e.g. "follow-velocity" (static storage).
inline const char* toString(YawMode value) {
  switch (value) {
    case YawMode::FollowVelocity: return "follow-velocity";
    case YawMode::Profile: return "profile";
  }
  return "unknown";
}

/// The yaw plan of one piece.
struct YawPlan {
  YawMode mode = YawMode::FollowVelocity;
  /// [rad] FollowVelocity: heading used when the piece does not move at all.
  double fallback_yaw = 0.0;
  /// Profile: unwrapped yaw [rad] over the piece's local time (same duration as the piece).
  PolynomialSegment<1> profile;

  static YawPlan followVelocity(double fallback_yaw) {
    YawPlan y;
    y.fallback_yaw = fallback_yaw;
    return y;
  }
  static YawPlan fromProfile(const PolynomialSegment<1>& profile) {
    YawPlan y;
    y.mode = YawMode::Profile;
    y.profile = profile;
    y.fallback_yaw = profile.evaluate(0.0)(0);
    return y;
  }
};

/// The smooth rest-to-rest yaw turn from `yaw_from` to `yaw_to` the short way round over
/// `duration` [s], starting at `yaw_rate_from` [rad/s]: the 1-D minimum-snap segment with zero
/// yaw rate, acceleration and jerk at the end. Its value is unwrapped (it may leave (-pi, pi]).
PolynomialSegment<1> smoothYaw(double yaw_from, double yaw_to, double duration,
                               double yaw_rate_from = 0.0);

/// The camera-leading yaw of a step (PeacockOptions::heading = Lead): over `duration` [s] from
/// (yaw_from, yaw_rate_from), the smoothYaw-shaped profile (minimum snap, at rest in yaw at the
/// end) that turns the largest fraction s in [0, 1] of the short way to `yaw_to` while keeping
/// |yaw rate| <= yaw_rate_max and |yaw acceleration| <= yaw_acceleration_max (both held to 99 %
/// at 65 instants, so that the whole profile keeps them).
/// Rate and acceleration are affine in s, so s is solved for, not searched. A start turning
/// faster than 99 % of yaw_rate_max (a hover turn's cruise is at it) is held to its own rate
/// instead, so the turn goes on (peaking up to ~1e-7 relative above that rate between the
/// instants). When even s = 0 breaks a limit (a start turning faster than the acceleration
/// limit lets it stop within `duration`), s = 0: the profile then only brings the rate to
/// rest. The start's yaw acceleration is taken as zero.
PolynomialSegment<1> leadYaw(double yaw_from, double yaw_rate_from, double yaw_to, double duration,
                             double yaw_rate_max, double yaw_acceleration_max);

/// [s] The shortest duration for which smoothYaw(from, to, T) (from rest) keeps |yaw rate| <=
/// yaw_rate_max: the rest-to-rest profile peaks at 35/16 |delta| / T at mid-time.
double smoothYawDuration(double yaw_from, double yaw_to, double yaw_rate_max);

/// [rad/s^2] Peak yaw acceleration of a turn in place (Trajectory::hoverTurn). 3.75 rad/s^2
/// lets the rate reach the paper's 1 rad/s (Table I) in 0.5 s; a rest-to-rest smoothYaw of a
/// 0.42 rad turn at that rate peaks at the same acceleration.
inline constexpr double kHoverYawAccelerationMax = 3.75;

/// [s] The duration of Trajectory::hoverTurn from `yaw_from` to `yaw_to` (the short way round):
/// the yaw rate rises along a quintic smoothstep to yaw_rate_max, holds it, and falls back to
/// zero, each ramp keeping |yaw acceleration| <= kHoverYawAccelerationMax (peak 15/8 of the
/// ramp's mean). |delta| / yaw_rate_max + 15/8 yaw_rate_max / kHoverYawAccelerationMax for a
/// turn long enough to reach the rate (3.64 s for pi at 1 rad/s, where smoothYawDuration is
/// 6.87 s); two ramps to a lower peak rate for a shorter one.
double hoverTurnDuration(double yaw_from, double yaw_to, double yaw_rate_max);

/// One piece: a 3-D position polynomial in the world frame that starts at absolute time
/// `start_time`, with its yaw plan.
struct TrajectoryPiece {
  PolynomialSegment<3> position_W;
  double start_time = 0.0;  ///< [s] host clock
  YawPlan yaw;
  /// [rad] FollowVelocity headings used where the piece is (nearly) at rest near its start / end.
  double rest_yaw_begin = 0.0;
  double rest_yaw_end = 0.0;

  double endTime() const { return start_time + position_W.duration(); }
};

/// Points along a trajectory for collision checks. `max_gap` [m] bounds the ARC LENGTH of the
/// curve between consecutive points (a rigorous bound, see detail/uniform_sampling.hpp), so a
/// ball of radius r + max_gap / 2 at every point covers the tube of radius r around the curve.
struct PathSamples {
  std::vector<Vec3> points_W;
  double max_gap = 0.0;  ///< [m]
};

/// The object the library hands to users: a piecewise-polynomial position in the world frame
/// with absolute times, plus yaw. Position, velocity, acceleration and jerk are continuous
/// across pieces (append() enforces it); yaw follows each piece's YawPlan.
///
/// Yaw convention: heading psi about +z of the world frame, 0 along +x, counter-clockwise
/// positive, reported wrapped to (-pi, pi].
///
/// Past the ends, sample() clamps time to [startTime(), endTime()] and returns the state at
/// that end, derivatives included, with FlatState.time set to the clamped time. A trajectory
/// that ends at a non-zero velocity therefore reports that velocity after its end: the host
/// must have a successor (or a brake) ready before endTime().
class Trajectory {
 public:
  /// [m/s] Below this horizontal speed the velocity heading is not used (see YawMode).
  static constexpr double kHeadingSpeed = 1e-3;

  /// An empty trajectory whose first piece will start at `start_time` [s].
  explicit Trajectory(double start_time = 0.0);

  /// A single piece of `position_W` starting at `start_time`.
  Trajectory(const PolynomialSegment<3>& position_W, const YawPlan& yaw, double start_time);

  /// [s] How long Trajectory::hover holds by default: what is handed out while waiting for
  /// the next plan.
  static constexpr double kDefaultHoverDuration = 0.5;

  /// Hovering at p_W with heading `yaw` for `duration` [s] from `start_time` (at rest at both
  /// ends, the yaw held).
  static Trajectory hover(const Vec3& p_W, double yaw, double start_time,
                          double duration = kDefaultHoverDuration);

  /// A hover of `hover_first` [s], then a turn in place by `angle` [rad] (either sign, any
  /// size, e.g. 2 pi to look all round) in equal legs of at most 2.5 rad, each a hoverTurn
  /// (one smooth turn of more than pi would take the short way round).
  static Trajectory spin(const Vec3& p_W, double yaw, double angle, double yaw_rate_max, double start_time,
                         double hover_first);

  /// A hover at p_W turning from `yaw_from` to `yaw_to` the short way round, as fast as
  /// |yaw rate| <= yaw_rate_max and |yaw acceleration| <= kHoverYawAccelerationMax allow
  /// (hoverTurnDuration): up to three pieces (rate ramp up, constant rate, ramp down), the yaw
  /// continuous with its rate, acceleration and jerk, all zero at both ends. Empty when the
  /// yaws are equal.
  static Trajectory hoverTurn(const Vec3& p_W, double yaw_from, double yaw_to, double yaw_rate_max,
                              double start_time);

  /// Appends a piece starting at endTime(). Throws real::Error when the piece's p, v, a, j at
  /// its start differ from the trajectory's end (continuity tolerance 1e-6, relative to
  /// magnitude) or a profile's duration differs from the piece's.
  void append(const PolynomialSegment<3>& position_W, const YawPlan& yaw);

  /// Appends every piece of `next`, shifted in time to start at endTime(). Same continuity
  /// requirement as append().
  void concatenate(const Trajectory& next);

  /// Appends a hoverTurn at the end position to `yaw_to`. Requires the trajectory to end at
  /// rest (|v|, |a|, |j| <= 1e-6) so that hovering is continuous.
  void appendYawTurn(double yaw_to, double yaw_rate_max);

  /// Like appendYawTurn, but the turn starts on the approach: the yaw of the last piece that
  /// moves (at least 0.2 m/s horizontally where it begins; the pieces after it may only be
  /// stops, not hovers) is replaced by a profile that leaves its yaw (the velocity heading, or
  /// the profile limitHeadingRate gave it) with the same value, rate, acceleration and jerk and
  /// turns towards `yaw_to`, as far as
  /// |yaw rate| <= 0.99 yaw_rate_max allows (sampled at 1,024 instants; the 1 % covers the
  /// peak between them); a hover turn then does the rest. The paper's loop-closing flight
  /// matches the node's yaw while it flies (III.G). Position is unchanged, so every clearance
  /// check made on it still holds. Falls back to appendYawTurn when no piece qualifies or when
  /// the approach would not leave less to turn in place. Same precondition as appendYawTurn.
  void appendYawTurnOnApproach(double yaw_to, double yaw_rate_max);

  /// This trajectory moved rigidly by D, a rotation about z and a translation (a 4-DoF pose
  /// correction, as a VINS-style estimator makes): every position p becomes D p, velocity and
  /// its derivatives turn with D, and the yaw (profiles, fallbacks) turns by D's angle. Times
  /// are unchanged. Throws real::Error when D is not finite or tilts the z axis.
  Trajectory transformed(const Eigen::Isometry3d& D) const;

  /// The part on [t_begin, t_end] (absolute times, clamped to the trajectory's span).
  Trajectory slice(double t_begin, double t_end) const;
  /// The part from absolute time t on.
  Trajectory from(double t) const { return slice(t, endTime()); }

  /// The flat state at absolute time t (clamped to [startTime(), endTime()], see above).
  /// Throws real::Error when the trajectory is empty or t is not finite.
  FlatState sample(double t) const;
  /// The last piece's own end state (at local time = its duration), time endTime(). Unlike
  /// sample(endTime()), whose (t0 + T) - t0 need not round back to T, this is exactly the
  /// state append() compares a continuation with: plan a brake or a settle from it.
  /// Throws real::Error when the trajectory is empty.
  FlatState endState() const;

  /// Sample points at most `spacing` [m] apart along the whole trajectory.
  PathSamples samplePoints(double spacing) const;

  bool empty() const { return pieces_.empty(); }
  std::size_t pieceCount() const { return pieces_.size(); }
  const TrajectoryPiece& piece(std::size_t i) const { return pieces_.at(i); }
  const std::vector<TrajectoryPiece>& pieces() const { return pieces_; }

  double startTime() const { return start_time_; }
  double endTime() const { return pieces_.empty() ? start_time_ : pieces_.back().endTime(); }
  double duration() const { return endTime() - start_time_; }

 private:
  void appendPiece(TrajectoryPiece piece);
  /// The state at endTime(); throws real::Error naming `caller` when the trajectory is empty
  /// or does not end at rest (|v|, |a|, |j| <= 1e-6), as a hover turn that follows needs.
  FlatState restingEnd(std::string_view caller) const;
  double yawAt(const TrajectoryPiece& piece, double t_local, double* yaw_rate) const;

  double start_time_;
  std::vector<TrajectoryPiece> pieces_;
};

namespace detail {

/// Whether R is a rotation about z alone (orthonormal to 1e-9, z kept to 1e-9): the rotations
/// Trajectory::transformed accepts, those of a 4-DoF pose correction.
bool isTurnAboutZ(const Eigen::Matrix3d& R);

/// Uniform-in-time samples of one segment with arc length <= `spacing` [m] between
/// consecutive points, appended to `out`; the first point only when `include_first`. Returns
/// the arc-length bound.
double appendSegmentSamples(const PolynomialSegment<3>& segment, double spacing, bool include_first,
                            std::vector<Vec3>& out);

}  // namespace detail
}  // namespace real
