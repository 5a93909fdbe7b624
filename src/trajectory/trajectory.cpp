#include "real/trajectory/trajectory.hpp"

#include <algorithm>
#include <cmath>

#include "real/trajectory/detail/uniform_sampling.hpp"
#include "real/trajectory/min_snap_segment.hpp"

namespace real {

namespace {

/// Position and its derivatives up to jerk of `piece` at local time t_local (yaw and time unset).
FlatState positionState(const TrajectoryPiece& piece, double t_local) {
  FlatState s;
  s.p_W = piece.position_W.evaluate(t_local, 0);
  s.v_W = piece.position_W.evaluate(t_local, 1);
  s.a_W = piece.position_W.evaluate(t_local, 2);
  s.j_W = piece.position_W.evaluate(t_local, 3);
  return s;
}

/// Heading of the horizontal velocity at local time t, when the piece moves fast enough there.
bool velocityHeading(const PolynomialSegment<3>& p, double t, double* yaw) {
  const Vec3 v = p.evaluate(t, 1);
  if (std::hypot(v.x(), v.y()) < Trajectory::kHeadingSpeed) return false;
  *yaw = std::atan2(v.y(), v.x());
  return true;
}

/// The heading a FollowVelocity piece holds where it is at rest near one of its ends: that of
/// the nearest instant that moves, scanning inward at T 2^-k (k = 40 .. 1), then the fallback.
double restHeading(const PolynomialSegment<3>& p, bool at_end, double fallback) {
  const double T = p.duration();
  double yaw = fallback;
  if (velocityHeading(p, at_end ? T : 0.0, &yaw)) return yaw;
  for (int k = 40; k >= 1; --k) {
    const double dt = std::ldexp(T, -k);
    if (velocityHeading(p, at_end ? T - dt : dt, &yaw)) return yaw;
  }
  return fallback;
}

/// |x - y| <= 1e-6 (1 + |y|) on every derivative 0..3 of two pieces' meeting point.
void requireContinuous(const PolynomialSegment<3>& before, const PolynomialSegment<3>& after) {
  static const char* const kNames[] = {"position", "velocity", "acceleration", "jerk"};
  for (int d = 0; d < 4; ++d) {
    const Vec3 x = before.evaluate(before.duration(), d);
    const Vec3 y = after.evaluate(0.0, d);
    if (!((x - y).norm() <= 1e-6 * (1.0 + y.norm()))) {
      throw Error(std::string("Trajectory::append: ") + kNames[d] + " jumps from " +
                  detail::toString(x) + " to " + detail::toString(y));
    }
  }
}

/// The 1-D minimum-snap segment from (yaw, rate) to (yaw_end, rate_end), both at zero
/// acceleration and jerk: smoothYaw, and the rate ramps of a hover turn (a degree-6 polynomial
/// meets those eight conditions, and the degree-7 interpolant is unique), whose cruise is linear.
PolynomialSegment<1> yawPiece(double yaw, double rate, double yaw_end, double rate_end, double T) {
  BoundaryState<1> start = BoundaryState<1>::Zero(), end = BoundaryState<1>::Zero();
  start(0, 0) = yaw;
  start(1, 0) = rate;
  end(0, 0) = yaw_end;
  end(1, 0) = rate_end;
  return minSnapSegment<1>(start, end, T);
}

}  // namespace

PolynomialSegment<1> smoothYaw(double yaw_from, double yaw_to, double duration, double yaw_rate_from) {
  detail::requireFinite(yaw_from, "smoothYaw yaw_from");
  detail::requireFinite(yaw_to, "smoothYaw yaw_to");
  detail::requireFinite(yaw_rate_from, "smoothYaw yaw_rate_from");
  return yawPiece(yaw_from, yaw_rate_from, yaw_from + wrapAngle(yaw_to - yaw_from), 0.0, duration);
}

namespace {
constexpr double kLeadYawMargin = 0.99;
/// [-] a start rate up to this multiple of yaw_rate_max is the limit with rounding (a hover
/// turn's cruise), kept rather than held to kLeadYawMargin.
constexpr double kLeadStartRateTolerance = 1.0 + 1e-6;
/// Instants of the dense check of a profile held to its start's rate: between them a profile
/// peaks less than 1e-6 relative above (its rate's curvature is ~1 rad/s^3 at the defaults).
constexpr int kDenseInstants = 4096;
}  // namespace

PolynomialSegment<1> leadYaw(double yaw_from, double yaw_rate_from, double yaw_to, double duration,
                             double yaw_rate_max, double yaw_acceleration_max) {
  detail::requireFinite(yaw_from, "leadYaw yaw_from");
  detail::requireFinite(yaw_rate_from, "leadYaw yaw_rate_from");
  detail::requireFinite(yaw_to, "leadYaw yaw_to");
  detail::requirePositive(duration, "leadYaw duration");
  detail::requirePositive(yaw_rate_max, "leadYaw yaw_rate_max");
  detail::requirePositive(yaw_acceleration_max, "leadYaw yaw_acceleration_max");
  const double delta = wrapAngle(yaw_to - yaw_from);
  // The profile is turn(t) * s * delta + settle(t): `turn` the unit rest-to-rest turn, `settle`
  // the start rate brought to rest with no turn. Each instant bounds s to an interval.
  const PolynomialSegment<1> turn = yawPiece(0.0, 0.0, 1.0, 0.0, duration);
  const PolynomialSegment<1> settle = yawPiece(0.0, yaw_rate_from, 0.0, 0.0, duration);
  double lo = 0.0, hi = 1.0;
  bool feasible = true;
  constexpr int kInstants = 64;
  // From k = 1: at t = 0 the rate and acceleration are the start's, whatever s is.
  for (int k = 1; k <= kInstants && feasible; ++k) {
    const double t = duration * k / kInstants;
    for (int order = 1; order <= 2; ++order) {
      const double a = turn.evaluate(t, order)(0) * delta;  // per unit s
      const double b = settle.evaluate(t, order)(0);
      // 1 % below the limits: between the instants a profile that touches a limit at one of
      // them peaks a little higher, and the local planner's own check must still pass. A
      // start already turning faster than that (the cruise of a hover turn, at yaw_rate_max)
      // may keep its own rate: held to 99 %, no profile would fit, and the camera would stop
      // turning mid-turn.
      const double limit =
          order == 1 ? std::max(kLeadYawMargin * yaw_rate_max, std::min(std::abs(yaw_rate_from), kLeadStartRateTolerance * yaw_rate_max))
                     : kLeadYawMargin * yaw_acceleration_max;
      // |a s + b| <= limit
      if (std::abs(a) < 1e-12) {
        if (std::abs(b) > limit) feasible = false;
        continue;
      }
      double s1 = (-limit - b) / a, s2 = (limit - b) / a;
      if (s1 > s2) std::swap(s1, s2);
      lo = std::max(lo, s1);
      hi = std::min(hi, s2);
    }
    if (lo > hi) feasible = false;
  }
  double s = feasible ? hi : 0.0;
  PolynomialSegment<1> profile = yawPiece(yaw_from, yaw_rate_from, yaw_from + s * delta, 0.0, duration);
  // Held to its own rate at the instants, a start at the limit can peak ~1e-3 above it between
  // them (no 1 % margin is left to absorb that): shrink the turn until a dense check keeps the
  // start's rate. s = 0 keeps it exactly (the settle only slows the rate down).
  const double start_rate = std::abs(yaw_rate_from);
  if (s > 0.0 && start_rate > kLeadYawMargin * yaw_rate_max) {
    const auto peak = [&](const PolynomialSegment<1>& p) {
      double m = 0.0;
      for (int k = 1; k <= kDenseInstants; ++k) m = std::max(m, std::abs(p.evaluate(duration * k / kDenseInstants, 1)(0)));
      return m;
    };
    for (int round = 0; round < 40 && peak(profile) > start_rate; ++round) {
      s = round == 39 ? 0.0 : 0.9 * s;
      profile = yawPiece(yaw_from, yaw_rate_from, yaw_from + s * delta, 0.0, duration);
    }
  }
  return profile;
}

double smoothYawDuration(double yaw_from, double yaw_to, double yaw_rate_max) {
  detail::requireFinite(yaw_from, "smoothYawDuration yaw_from");
  detail::requireFinite(yaw_to, "smoothYawDuration yaw_to");
  detail::requirePositive(yaw_rate_max, "smoothYawDuration yaw_rate_max");
  return restToRestDuration(std::abs(wrapAngle(yaw_to - yaw_from)), yaw_rate_max);
}

Trajectory::Trajectory(double start_time) : start_time_(start_time) {
  detail::requireFinite(start_time, "Trajectory start_time");
}

Trajectory::Trajectory(const PolynomialSegment<3>& position_W, const YawPlan& yaw, double start_time)
    : Trajectory(start_time) {
  append(position_W, yaw);
}

namespace {

/// The rate ramp of a hover turn: the yaw rate follows w S(t / tau) with S the quintic
/// smoothstep (S' peaks at 15/8), so |yaw acceleration| <= 15/8 w / tau. The cruise below is
/// reached when the ramps leave room for it; otherwise both ramps peak at a lower rate.
struct HoverTurnPlan {
  double delta = 0.0;   ///< [rad] signed turn, the short way round
  double rate = 0.0;    ///< [rad/s] peak |yaw rate|
  double ramp = 0.0;    ///< [s] each ramp's duration
  double cruise = 0.0;  ///< [s] time at the peak rate (0: no cruise piece)
};

/// The argument names the public caller's error messages use (literals: no allocation unless
/// a check fails).
struct HoverTurnNames {
  std::string_view yaw_from, yaw_to, yaw_rate_max;
};

HoverTurnPlan planHoverTurn(double yaw_from, double yaw_to, double yaw_rate_max,
                            const HoverTurnNames& names) {
  detail::requireFinite(yaw_from, names.yaw_from);
  detail::requireFinite(yaw_to, names.yaw_to);
  detail::requirePositive(yaw_rate_max, names.yaw_rate_max);
  constexpr double kPeakOverMean = 15.0 / 8.0;  // the smoothstep's peak slope
  constexpr double kMinCruise = 1e-6;           // [s] shorter cruises are folded into the ramps
  HoverTurnPlan plan;
  plan.delta = wrapAngle(yaw_to - yaw_from);
  const double turn = std::abs(plan.delta);
  if (turn == 0.0) return plan;
  // Two ramps at `rate` turn by rate * ramp = kPeakOverMean rate^2 / a_max together.
  const double full_ramp = kPeakOverMean * yaw_rate_max / kHoverYawAccelerationMax;
  if (turn >= yaw_rate_max * (full_ramp + kMinCruise)) {
    plan.rate = yaw_rate_max;
    plan.ramp = full_ramp;
    plan.cruise = (turn - yaw_rate_max * full_ramp) / yaw_rate_max;
  } else {
    // rate * ramp = turn with ramp = kPeakOverMean rate / a_max; min() keeps rounding (and
    // a turn just short of a cruise) at or below the limit.
    plan.rate = std::min(yaw_rate_max, std::sqrt(turn * kHoverYawAccelerationMax / kPeakOverMean));
    plan.ramp = turn / plan.rate;
  }
  return plan;
}

}  // namespace

double hoverTurnDuration(double yaw_from, double yaw_to, double yaw_rate_max) {
  const HoverTurnPlan plan = planHoverTurn(
      yaw_from, yaw_to, yaw_rate_max,
      {"hoverTurnDuration yaw_from", "hoverTurnDuration yaw_to", "hoverTurnDuration yaw_rate_max"});
  return 2.0 * plan.ramp + plan.cruise;
}

Trajectory Trajectory::hover(const Vec3& p_W, double yaw, double start_time, double duration) {
  return Trajectory(PolynomialSegment<3>::constant(p_W, duration), YawPlan::followVelocity(yaw), start_time);
}

Trajectory Trajectory::spin(const Vec3& p_W, double yaw, double angle, double yaw_rate_max, double start_time,
                            double hover_first) {
  Trajectory t = hover(p_W, yaw, start_time, hover_first);
  const int legs = std::max(1, static_cast<int>(std::ceil(std::abs(angle) / 2.5)));
  for (int k = 1; k <= legs; ++k) t.appendYawTurn(yaw + angle * k / legs, yaw_rate_max);
  return t;
}

Trajectory Trajectory::hoverTurn(const Vec3& p_W, double yaw_from, double yaw_to,
                                 double yaw_rate_max, double start_time) {
  detail::requireFinite(p_W, "Trajectory::hoverTurn p_W");
  const HoverTurnPlan plan = planHoverTurn(
      yaw_from, yaw_to, yaw_rate_max,
      {"Trajectory::hoverTurn yaw_from", "Trajectory::hoverTurn yaw_to", "Trajectory::hoverTurn yaw_rate_max"});
  Trajectory out(start_time);
  if (plan.ramp <= 0.0) return out;
  const double sign = plan.delta > 0.0 ? 1.0 : -1.0;
  const double w = sign * plan.rate;
  const double ramp_turn = 0.5 * w * plan.ramp;  // each ramp's share of the turn
  const double yaw_end = yaw_from + plan.delta;  // unwrapped, exact at the end
  const double cruise_end = yaw_end - ramp_turn;
  auto hover = [&](double T, const PolynomialSegment<1>& yaw) {
    out.append(PolynomialSegment<3>::constant(p_W, T), YawPlan::fromProfile(yaw));
  };
  hover(plan.ramp, yawPiece(yaw_from, 0.0, yaw_from + ramp_turn, w, plan.ramp));
  if (plan.cruise > 0.0) {
    hover(plan.cruise, yawPiece(yaw_from + ramp_turn, w, cruise_end, w, plan.cruise));
  }
  hover(plan.ramp, yawPiece(cruise_end, w, yaw_end, 0.0, plan.ramp));
  return out;
}

void Trajectory::append(const PolynomialSegment<3>& position_W, const YawPlan& yaw) {
  detail::require(position_W.duration() > 0.0, "Trajectory::append: piece has zero duration");
  if (yaw.mode == YawMode::Profile) {
    // The message is built only on failure: append runs for every piece of every flight.
    if (!(std::abs(yaw.profile.duration() - position_W.duration()) <= 1e-9 * position_W.duration())) {
      throw Error("Trajectory::append: yaw profile duration " + detail::toString(yaw.profile.duration()) +
                  " differs from piece duration " + detail::toString(position_W.duration()));
    }
  } else {
    detail::requireFinite(yaw.fallback_yaw, "Trajectory::append fallback_yaw");
  }
  if (!pieces_.empty()) requireContinuous(pieces_.back().position_W, position_W);
  TrajectoryPiece piece;
  piece.position_W = position_W;
  piece.start_time = endTime();
  piece.yaw = yaw;
  appendPiece(std::move(piece));
}

void Trajectory::appendPiece(TrajectoryPiece piece) {
  if (piece.yaw.mode == YawMode::FollowVelocity) {
    piece.rest_yaw_begin = restHeading(piece.position_W, false, piece.yaw.fallback_yaw);
    piece.rest_yaw_end = restHeading(piece.position_W, true, piece.yaw.fallback_yaw);
  } else {
    piece.rest_yaw_begin = piece.yaw.profile.evaluate(0.0)(0);
    piece.rest_yaw_end = piece.yaw.profile.evaluate(piece.yaw.profile.duration())(0);
  }
  pieces_.push_back(std::move(piece));
}

void Trajectory::concatenate(const Trajectory& next) {
  for (std::size_t i = 0; i < next.pieces_.size(); ++i) {
    const TrajectoryPiece& p = next.pieces_[i];
    if (i == 0) {
      append(p.position_W, p.yaw);
    } else {
      TrajectoryPiece copy = p;
      copy.start_time = endTime();
      pieces_.push_back(std::move(copy));
    }
  }
}

FlatState Trajectory::restingEnd(std::string_view caller) const {
  if (empty()) throw Error(std::string(caller) + " on an empty trajectory");
  // The last piece's own end, which concatenate() compares the turn with: sample(endTime())
  // evaluates at (t0 + T) - t0, and on a piece of a few milliseconds with a large snap that
  // rounding alone read |j| = 1.4e-6 at a rest the piece ends at to 1e-9 (small_maze seed 5).
  const FlatState end = endState();
  const double motion = std::max({end.v_W.norm(), end.a_W.norm(), end.j_W.norm()});
  if (!(motion <= 1e-6)) {
    throw Error(std::string(caller) + " needs the trajectory to end at rest, got |v|, |a| or |j| = " +
                detail::toString(motion));
  }
  return end;
}

void Trajectory::appendYawTurn(double yaw_to, double yaw_rate_max) {
  const FlatState end = restingEnd("Trajectory::appendYawTurn");
  concatenate(hoverTurn(end.p_W, end.yaw, yaw_to, yaw_rate_max, endTime()));
}

namespace {

/// (psi, psi', psi'', psi''') of psi = atan2(v_y, v_x) at local time t of `p`, from the
/// velocity, acceleration, jerk and snap: with N = v_x a_y - v_y a_x and D = v_x^2 + v_y^2,
/// psi' = N / D, psi'' = (N' D - N D') / D^2, psi''' = ((N'' D - N D'') D - 2 D' (N' D - N D')) / D^3.
BoundaryState<1> headingDerivatives(const PolynomialSegment<3>& p, double t) {
  const Vec3 v = p.evaluate(t, 1), a = p.evaluate(t, 2), j = p.evaluate(t, 3), s = p.evaluate(t, 4);
  const double N = v.x() * a.y() - v.y() * a.x();
  const double N1 = v.x() * j.y() - v.y() * j.x();
  const double N2 = a.x() * j.y() - a.y() * j.x() + v.x() * s.y() - v.y() * s.x();
  const double D = v.x() * v.x() + v.y() * v.y();
  const double D1 = 2.0 * (v.x() * a.x() + v.y() * a.y());
  const double D2 = 2.0 * (a.x() * a.x() + a.y() * a.y() + v.x() * j.x() + v.y() * j.y());
  BoundaryState<1> out;
  out(0, 0) = std::atan2(v.y(), v.x());
  out(1, 0) = N / D;
  out(2, 0) = (N1 * D - N * D1) / (D * D);
  out(3, 0) = ((N2 * D - N * D2) * D - 2.0 * D1 * (N1 * D - N * D1)) / (D * D * D);
  return out;
}

/// [rad/s] The largest |rate| of `yaw` at 1,024 uniform instants (both ends included).
double sampledPeakRate(const PolynomialSegment<1>& yaw) {
  constexpr int kInstants = 1024;
  double peak = 0.0;
  for (int k = 0; k <= kInstants; ++k) {
    peak = std::max(peak, std::abs(yaw.evaluate(yaw.duration() * k / kInstants, 1)(0)));
  }
  return peak;
}

}  // namespace

void Trajectory::appendYawTurnOnApproach(double yaw_to, double yaw_rate_max) {
  detail::requireFinite(yaw_to, "Trajectory::appendYawTurnOnApproach yaw_to");
  detail::requirePositive(yaw_rate_max, "Trajectory::appendYawTurnOnApproach yaw_rate_max");
  const FlatState end = restingEnd("Trajectory::appendYawTurnOnApproach");
  constexpr double kMinApproachSpeed = 0.2;  // [m/s] slower, the heading's derivatives blow up
  constexpr double kRateMargin = 0.99;       // sampled peak vs the true one (see the header)
  // The last piece that moves; the pieces after it are stops, and a hover (a piece whose
  // position is constant, e.g. a turn in place) ends the search: its yaw is kept.
  std::size_t i = pieces_.size();
  bool hover = false;
  while (i > 0) {
    const TrajectoryPiece& p = pieces_[i - 1];
    hover = p.yaw.mode == YawMode::Profile && p.position_W.coefficients().bottomRows<7>().isZero(0.0);
    if (hover) break;
    const Vec3 v = p.position_W.evaluate(0.0, 1);
    if (std::hypot(v.x(), v.y()) >= kMinApproachSpeed) break;
    --i;
  }
  if (i == 0 || hover) {
    appendYawTurn(yaw_to, yaw_rate_max);
    return;
  }
  TrajectoryPiece& approach = pieces_[i - 1];
  // Leave the yaw it has: the velocity heading, or a profile (limitHeadingRate's).
  BoundaryState<1> start;
  if (approach.yaw.mode == YawMode::FollowVelocity) {
    start = headingDerivatives(approach.position_W, 0.0);
  } else {
    for (int d = 0; d < 4; ++d) start(d, 0) = approach.yaw.profile.evaluate(0.0, d)(0);
  }
  const double T = approach.position_W.duration();
  const double delta = wrapAngle(yaw_to - start(0, 0));
  auto profile = [&](double fraction) {
    BoundaryState<1> end = BoundaryState<1>::Zero();
    end(0, 0) = start(0, 0) + fraction * delta;
    return minSnapSegment<1>(start, end, T);
  };
  // The rate is affine in the fraction of the turn, so its peak is convex in it and the
  // fractions within the limit form an interval: bisect for its upper end from 0.
  const double limit = kRateMargin * yaw_rate_max;
  double lo = 0.0, hi = 1.0;
  if (!(sampledPeakRate(profile(0.0)) <= limit)) {  // also when not finite
    appendYawTurn(yaw_to, yaw_rate_max);
    return;
  }
  if (sampledPeakRate(profile(1.0)) <= limit) {
    lo = 1.0;
  } else {
    for (int k = 0; k < 30; ++k) {
      const double mid = 0.5 * (lo + hi);
      (sampledPeakRate(profile(mid)) <= limit ? lo : hi) = mid;
    }
  }
  const double reached = start(0, 0) + lo * delta;
  // Only when it leaves less to turn in place than the velocity heading would.
  const double heading_end = end.yaw;
  if (std::abs(wrapAngle(yaw_to - reached)) >= std::abs(wrapAngle(yaw_to - heading_end))) {
    appendYawTurn(yaw_to, yaw_rate_max);
    return;
  }
  approach.yaw = YawPlan::fromProfile(profile(lo));
  approach.rest_yaw_begin = start(0, 0);
  approach.rest_yaw_end = reached;
  for (std::size_t k = i; k < pieces_.size(); ++k) {
    TrajectoryPiece& stop = pieces_[k];
    stop.yaw = YawPlan::fromProfile(
        PolynomialSegment<1>::constant(PolynomialSegment<1>::Point::Constant(reached), stop.position_W.duration()));
    stop.rest_yaw_begin = stop.rest_yaw_end = reached;
  }
  concatenate(hoverTurn(endState().p_W, reached, yaw_to, yaw_rate_max, endTime()));
}

bool detail::isTurnAboutZ(const Eigen::Matrix3d& R) {
  return (R * Vec3::UnitZ() - Vec3::UnitZ()).norm() <= 1e-9 &&
         (R.transpose() * R - Eigen::Matrix3d::Identity()).norm() <= 1e-9;
}

Trajectory Trajectory::transformed(const Eigen::Isometry3d& D) const {
  const Eigen::Matrix3d R = D.linear();
  detail::require(R.allFinite() && D.translation().allFinite(), "Trajectory::transformed needs a finite transform");
  detail::require(detail::isTurnAboutZ(R),
                  "Trajectory::transformed needs a rotation about z and a translation, got a rotation that moves z to " +
                      detail::toString(Vec3(R * Vec3::UnitZ())));
  const double turn = std::atan2(R(1, 0), R(0, 0));
  Trajectory out(start_time_);
  out.pieces_ = pieces_;
  for (TrajectoryPiece& piece : out.pieces_) {
    piece.position_W = piece.position_W.transformed(R, D.translation());
    piece.yaw.fallback_yaw += turn;
    if (piece.yaw.mode == YawMode::Profile) {
      PolynomialSegment<1>::Coefficients c = piece.yaw.profile.coefficients();
      c(0, 0) += turn;
      piece.yaw.profile = PolynomialSegment<1>(c, piece.yaw.profile.duration());
    }
    piece.rest_yaw_begin += turn;
    piece.rest_yaw_end += turn;
  }
  return out;
}

Trajectory Trajectory::slice(double t_begin, double t_end) const {
  detail::requireFinite(t_begin, "Trajectory::slice t_begin");
  detail::requireFinite(t_end, "Trajectory::slice t_end");
  const double a = std::clamp(t_begin, startTime(), endTime());
  const double b = std::clamp(t_end, startTime(), endTime());
  Trajectory out(a);
  constexpr double kMinPiece = 1e-12;  // [s] shorter leftovers are dropped
  for (const TrajectoryPiece& p : pieces_) {
    const double lo = std::max(a, p.start_time) - p.start_time;
    const double hi = std::min(b, p.endTime()) - p.start_time;
    if (hi - lo <= kMinPiece) continue;
    TrajectoryPiece cut;
    cut.position_W = p.position_W.restricted(lo, hi);
    cut.start_time = out.endTime();
    cut.yaw = p.yaw;
    if (p.yaw.mode == YawMode::Profile) cut.yaw.profile = p.yaw.profile.restricted(lo, hi);
    cut.yaw.fallback_yaw = yawAt(p, lo, nullptr);
    out.appendPiece(std::move(cut));
  }
  return out;
}

double Trajectory::yawAt(const TrajectoryPiece& piece, double t_local, double* yaw_rate) const {
  if (piece.yaw.mode == YawMode::Profile) {
    if (yaw_rate) *yaw_rate = piece.yaw.profile.evaluate(t_local, 1)(0);
    return wrapAngle(piece.yaw.profile.evaluate(t_local)(0));
  }
  const Vec3 v = piece.position_W.evaluate(t_local, 1);
  const double speed2 = v.x() * v.x() + v.y() * v.y();
  if (speed2 < kHeadingSpeed * kHeadingSpeed) {
    if (yaw_rate) *yaw_rate = 0.0;
    return t_local < 0.5 * piece.position_W.duration() ? piece.rest_yaw_begin : piece.rest_yaw_end;
  }
  if (yaw_rate) {
    const Vec3 acc = piece.position_W.evaluate(t_local, 2);
    *yaw_rate = (v.x() * acc.y() - v.y() * acc.x()) / speed2;  // d/dt atan2(v_y, v_x)
  }
  return std::atan2(v.y(), v.x());
}

FlatState Trajectory::sample(double t) const {
  detail::require(!empty(), "Trajectory::sample on an empty trajectory");
  detail::requireFinite(t, "Trajectory::sample t");
  const double tc = std::clamp(t, startTime(), endTime());
  // The last piece whose start is <= tc.
  auto it = std::upper_bound(pieces_.begin(), pieces_.end(), tc,
                             [](double x, const TrajectoryPiece& p) { return x < p.start_time; });
  const TrajectoryPiece& p = (it == pieces_.begin()) ? pieces_.front() : *std::prev(it);
  const double tl = std::clamp(tc - p.start_time, 0.0, p.position_W.duration());
  FlatState s = positionState(p, tl);
  s.yaw = yawAt(p, tl, &s.yaw_rate);
  s.time = tc;
  return s;
}

FlatState Trajectory::endState() const {
  detail::require(!empty(), "Trajectory::endState on an empty trajectory");
  const TrajectoryPiece& p = pieces_.back();
  const double T = p.position_W.duration();
  FlatState s = positionState(p, T);
  s.yaw = yawAt(p, T, &s.yaw_rate);
  s.time = endTime();
  return s;
}

PathSamples Trajectory::samplePoints(double spacing) const {
  detail::requirePositive(spacing, "Trajectory::samplePoints spacing");
  PathSamples out;
  for (std::size_t i = 0; i < pieces_.size(); ++i) {
    out.max_gap = std::max(out.max_gap, detail::appendSegmentSamples(pieces_[i].position_W, spacing,
                                                                     i == 0, out.points_W));
  }
  return out;
}

namespace detail {

double appendSegmentSamples(const PolynomialSegment<3>& segment, double spacing, bool include_first,
                            std::vector<Vec3>& out) {
  Eigen::Matrix3Xd points;
  int n = 0;
  const double gap = sampleUniform({segment}, spacing, &points, n);
  for (Eigen::Index k = include_first ? 0 : 1; k < points.cols(); ++k) out.push_back(points.col(k));
  return gap;
}

}  // namespace detail
}  // namespace real
