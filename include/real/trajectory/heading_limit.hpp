#pragma once

#include "real/trajectory/trajectory.hpp"

namespace real {

/// What limitHeadingRate() made of a trajectory.
struct HeadingLimitResult {
  /// The same pieces (position untouched), with a yaw profile when `changed`.
  Trajectory trajectory;
  /// The velocity heading broke the limit (or did not start at the given yaw), and the yaw of
  /// every piece is now a profile; false = the trajectory is returned as it was.
  bool changed = false;
  /// [rad/s] The largest |yaw rate| of the result, sampled (see limitHeadingRate).
  double peak_yaw_rate = 0.0;
};

/// Holds a trajectory's yaw to |yaw rate| <= yaw_rate_max (psi_dot_max of Table I).
///
/// A refined graph flight (eq. 10) and a brake follow the velocity heading, which turns at
/// |a_perp| / |v|: a corner taken at speed exceeds psi_dot_max, and a heading swings through up
/// to pi where the vehicle nearly stops on a curve or reverses. Slowing the whole flight down
/// until the heading complies costs about a fifth of the exploration time (measured on
/// small_maze); a multirotor flies the same path with its yaw lagging the heading instead.
///
/// For `t`, whose pieces must all follow the velocity (YawMode::FollowVelocity) and which must
/// end at rest: when its yaw, sampled at 256 instants per piece, turns faster than
/// 0.99 yaw_rate_max anywhere (including a jump near rest), or does not start at `start_yaw`
/// (within 1e-6 rad), every piece gets a yaw profile instead. The profile is the 1-D
/// minimum-snap spline over the pieces' own durations through one knot per piece boundary; a
/// knot is the velocity heading there (held at the previous knot where the horizontal speed is
/// below 0.1 m/s), moved no further from the previous knot than c yaw_rate_max times the
/// piece's duration. It starts at `start_yaw` with rate `start_yaw_rate` (clamped to
/// +-0.99 yaw_rate_max) and zero yaw acceleration and jerk, and ends at rest. c starts at 0.7
/// and shrinks (to 0, a yaw that only brings the start rate to rest) until the sampled peak is
/// within 0.99 yaw_rate_max; the 1 % covers the peak between samples.
///
/// Position, and so every clearance check made on it, is unchanged. The camera then lags the
/// direction of flight in sharp corners, which is why this is meant for flights through known
/// free space (graph flights), not for local steps into the unknown.
///
/// Throws real::Error on an empty trajectory, a piece with a yaw profile, a trajectory that
/// does not end at rest, a non-positive yaw_rate_max, or a non-finite start yaw or rate.
HeadingLimitResult limitHeadingRate(const Trajectory& t, double yaw_rate_max, double start_yaw,
                                    double start_yaw_rate);

}  // namespace real
