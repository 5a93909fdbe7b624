#pragma once

#include "real/trajectory/trajectory.hpp"

namespace real::detail {

/// What limitHeadingRate() made of a trajectory.
struct HeadingLimitResult {
  /// The same flight (position untouched), with a yaw profile when `changed`; its pieces are
  /// then the input's split into equal parts of at most 0.25 s.
  Trajectory trajectory;
  /// The velocity heading broke the limit (or did not start at the given yaw), and the yaw of
  /// every piece is now a profile; false = the trajectory is returned as it was.
  bool changed = false;
  /// [rad/s] The largest |yaw rate| of the result, sampled (see limitHeadingRate).
  double peak_yaw_rate = 0.0;
};

/// Holds a trajectory's yaw to |yaw rate| <= yaw_rate_max (psi_dot_max of Table I).
///
/// A refined graph flight (eq. 10) follows the velocity heading, which turns at |a_perp| / |v|:
/// a corner taken at speed exceeds psi_dot_max, and a heading swings through up to pi where the
/// vehicle nearly stops on a curve or reverses. Slowing the whole flight down until the heading
/// complies costs about a fifth of the exploration time (measured on small_maze); a multirotor
/// flies the same path with its yaw lagging the heading instead.
///
/// For `t`, whose pieces must all follow the velocity (YawMode::FollowVelocity) and which must
/// end at rest: when its yaw, sampled at 256 instants per piece and at T 2^-k from both ends of
/// each, turns faster than 0.99 yaw_rate_max anywhere, turns at all (1e-3 rad between samples)
/// where the horizontal speed is below 0.1 m/s, or does not start at `start_yaw` (within
/// 1e-6 rad), every piece gets a yaw profile instead. The pieces are split into equal parts of
/// at most 0.25 s, and the profile is the 1-D minimum-snap spline over them through one knot per
/// boundary: the yaw of a tracker that turns towards the velocity heading at no more than
/// c yaw_rate_max (integrated in 10 ms steps; it holds where the horizontal speed is below
/// 0.1 m/s). It starts at `start_yaw` with rate `start_yaw_rate` (clamped to
/// +-0.99 yaw_rate_max) and zero yaw acceleration and jerk, and ends at rest. c starts at 0.9
/// and shrinks (to 0, a yaw that only brings the start rate to rest) until the spline's rate,
/// sampled at 256 instants per piece, is within 0.99 yaw_rate_max; the 1 % covers the peak
/// between samples.
///
/// Position, and so every clearance check made on it, is unchanged. The camera then lags the
/// direction of flight in sharp corners, which is why this is meant for flights through known
/// free space (graph flights), not for local steps into the unknown.
///
/// Throws real::Error on an empty trajectory, a piece with a yaw profile, a trajectory that
/// does not end at rest, a non-positive yaw_rate_max, or a non-finite start yaw or rate.
HeadingLimitResult limitHeadingRate(const Trajectory& t, double yaw_rate_max, double start_yaw,
                                    double start_yaw_rate);

}  // namespace real::detail
