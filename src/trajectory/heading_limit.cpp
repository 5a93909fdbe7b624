#include "real/trajectory/detail/heading_limit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "real/trajectory/refinement.hpp"

namespace real::detail {

namespace {

constexpr int kInstantsPerPiece = 256;
constexpr double kRateMargin = 0.99;    ///< sampled peak vs the true one (see the header)
constexpr double kHoldSpeed = 0.1;      ///< [m/s] slower, a knot holds the previous one
constexpr double kStartYawTolerance = 1e-6;  ///< [rad]
constexpr double kSlowTurnTolerance = 1e-3;  ///< [rad] between samples below kHoldSpeed

/// Local instants of a piece of duration T at which its heading is checked: kInstantsPerPiece
/// uniform ones, and T 2^-k from both ends (k = 2 .. 30), where a heading leaving or reaching
/// rest can swing within milliseconds.
std::vector<double> checkInstants(double T) {
  std::vector<double> out;
  for (int k = 0; k <= kInstantsPerPiece; ++k) out.push_back(T * k / kInstantsPerPiece);
  for (int k = 2; k <= 30; ++k) {
    out.push_back(std::ldexp(T, -k));
    out.push_back(T - std::ldexp(T, -k));
  }
  std::sort(out.begin(), out.end());
  return out;
}

/// [rad/s] The largest |yaw rate| of `t` as it reports it, and as the wrapped difference of
/// consecutive samples (which catches a heading that jumps where the speed is near zero).
double sampledPeakRate(const Trajectory& t) {
  double peak = 0.0;
  double previous_yaw = t.sample(t.startTime()).yaw, previous_time = t.startTime();
  bool previous_slow = false;
  for (const TrajectoryPiece& piece : t.pieces()) {
    for (const double local : checkInstants(piece.position_W.duration())) {
      const double time = piece.start_time + local;
      const FlatState s = t.sample(time);
      const bool slow = std::hypot(s.v_W.x(), s.v_W.y()) < kHoldSpeed;
      peak = std::max(peak, std::abs(s.yaw_rate));
      const double turned = std::abs(wrapAngle(s.yaw - previous_yaw));
      if (time > previous_time) peak = std::max(peak, turned / (time - previous_time));
      // Near rest the heading is ill-conditioned (and switches to the rest heading below
      // Trajectory::kHeadingSpeed): any turn there counts as a violation, so the profile,
      // which holds its knots there, takes over.
      if ((slow || previous_slow) && turned > kSlowTurnTolerance) return std::numeric_limits<double>::infinity();
      previous_yaw = s.yaw;
      previous_time = time;
      previous_slow = slow;
    }
  }
  return peak;
}

/// [rad/s] The largest |rate| of the profiles at kInstantsPerPiece + 1 instants each.
double sampledPeakRate(const std::vector<PolynomialSegment<1>>& profiles) {
  double peak = 0.0;
  for (const PolynomialSegment<1>& p : profiles) {
    for (int k = 0; k <= kInstantsPerPiece; ++k) {
      peak = std::max(peak, std::abs(p.evaluate(p.duration() * k / kInstantsPerPiece, 1)(0)));
    }
  }
  return peak;
}

/// [s] The longest piece of the result: longer pieces are split, so the spline's knots are at
/// most this far apart and the yaw can follow a heading that turns within a piece.
constexpr double kKnotSpacing = 0.25;
/// [s] The step of the rate-limited tracker that places the knots.
constexpr double kTrackerStep = 0.01;

/// The velocity heading of `pieces` at the tracker's instants (kTrackerStep or less apart,
/// ending at each piece's end), NaN where the horizontal speed is below kHoldSpeed; computed
/// once for every knot rate fraction tried.
struct TrackerInput {
  std::vector<double> dt;       ///< [s] step to each instant
  std::vector<double> heading;  ///< [rad] wrapped, or NaN (hold)
  std::vector<std::size_t> piece_end;  ///< index one past the last instant of each piece
};

TrackerInput trackerInput(const std::vector<PolynomialSegment<3>>& pieces) {
  TrackerInput in;
  for (const PolynomialSegment<3>& p : pieces) {
    const int steps = std::max(1, static_cast<int>(std::ceil(p.duration() / kTrackerStep)));
    const double dt = p.duration() / steps;
    for (int i = 1; i <= steps; ++i) {
      const Vec3 v = p.evaluate(dt * i, 1);
      in.dt.push_back(dt);
      in.heading.push_back(std::hypot(v.x(), v.y()) >= kHoldSpeed ? std::atan2(v.y(), v.x())
                                                                  : std::numeric_limits<double>::quiet_NaN());
    }
    in.piece_end.push_back(in.dt.size());
  }
  return in;
}

/// The yaw spline for knot rate fraction c: a tracker turns towards the velocity heading at no
/// more than c yaw_rate_max (holding where the speed is below kHoldSpeed), and the spline passes
/// through its values at the pieces' boundaries.
std::vector<PolynomialSegment<1>> profileFor(const std::vector<PolynomialSegment<3>>& pieces, const TrackerInput& in,
                                             double c, double yaw_rate_max, double start_yaw, double start_yaw_rate) {
  const std::size_t n = pieces.size();
  std::vector<Vec3> knots(n + 1, Vec3::Zero());
  std::vector<double> durations(n);
  double yaw = start_yaw;
  knots[0].x() = yaw;
  std::size_t i = 0;
  for (std::size_t k = 0; k < n; ++k) {
    durations[k] = pieces[k].duration();
    for (; i < in.piece_end[k]; ++i) {
      if (std::isnan(in.heading[i])) continue;
      const double step = c * yaw_rate_max * in.dt[i];
      yaw += std::clamp(wrapAngle(in.heading[i] - yaw), -step, step);
    }
    knots[k + 1].x() = yaw;
  }
  BoundaryState<3> from = BoundaryState<3>::Zero(), to = BoundaryState<3>::Zero();
  from(0, 0) = start_yaw;
  from(1, 0) = std::clamp(start_yaw_rate, -kRateMargin * yaw_rate_max, kRateMargin * yaw_rate_max);
  to(0, 0) = yaw;
  const std::vector<PolynomialSegment<3>> splines = solveMinimumSnap(from, knots, to, durations);
  std::vector<PolynomialSegment<1>> profiles;
  profiles.reserve(n);
  for (const PolynomialSegment<3>& s : splines) {
    profiles.emplace_back(PolynomialSegment<1>::Coefficients(s.coefficients().col(0)), s.duration());
  }
  return profiles;
}

/// The position pieces of `t`, each split into equal parts no longer than kKnotSpacing.
std::vector<PolynomialSegment<3>> splitPieces(const Trajectory& t) {
  std::vector<PolynomialSegment<3>> out;
  for (const TrajectoryPiece& piece : t.pieces()) {
    const double T = piece.position_W.duration();
    const int parts = std::max(1, static_cast<int>(std::ceil(T / kKnotSpacing)));
    if (parts == 1) {
      out.push_back(piece.position_W);
      continue;
    }
    for (int i = 0; i < parts; ++i) {
      out.push_back(piece.position_W.restricted(T * i / parts, i + 1 == parts ? T : T * (i + 1) / parts));
    }
  }
  return out;
}

}  // namespace

HeadingLimitResult limitHeadingRate(const Trajectory& t, double yaw_rate_max, double start_yaw,
                                    double start_yaw_rate) {
  detail::requirePositive(yaw_rate_max, "limitHeadingRate yaw_rate_max");
  detail::requireFinite(start_yaw, "limitHeadingRate start_yaw");
  detail::requireFinite(start_yaw_rate, "limitHeadingRate start_yaw_rate");
  detail::require(!t.empty(), "limitHeadingRate: the trajectory is empty");
  for (std::size_t i = 0; i < t.pieceCount(); ++i) {
    if (t.piece(i).yaw.mode != YawMode::FollowVelocity) {
      throw Error("limitHeadingRate: piece " + std::to_string(i) + " has a yaw profile, not the velocity heading");
    }
  }
  const FlatState end = t.endState();
  const double motion = std::max({end.v_W.norm(), end.a_W.norm(), end.j_W.norm()});
  if (!(motion <= 1e-6)) {
    throw Error("limitHeadingRate: the trajectory must end at rest, ends with |v|, |a| or |j| = " +
                detail::toString(motion));
  }

  HeadingLimitResult result;
  const double limit = kRateMargin * yaw_rate_max;
  const double original_peak = sampledPeakRate(t);
  if (original_peak <= limit &&
      std::abs(wrapAngle(t.sample(t.startTime()).yaw - start_yaw)) <= kStartYawTolerance) {
    result.trajectory = t;
    result.peak_yaw_rate = original_peak;
    return result;
  }

  const std::vector<PolynomialSegment<3>> pieces = splitPieces(t);
  const TrackerInput tracker = trackerInput(pieces);
  // Larger fractions track the heading more closely; each failure shrinks the tracker's rate.
  static constexpr double kFractions[] = {0.9, 0.75, 0.6, 0.45, 0.3, 0.15, 0.0};
  std::vector<PolynomialSegment<1>> best;
  double best_peak = std::numeric_limits<double>::infinity();
  for (const double c : kFractions) {
    std::vector<PolynomialSegment<1>> profiles = profileFor(pieces, tracker, c, yaw_rate_max, start_yaw, start_yaw_rate);
    double peak = sampledPeakRate(profiles);
    if (!std::isfinite(peak)) peak = std::numeric_limits<double>::infinity();  // NaN compares false
    if (best.empty() || peak < best_peak) {  // so `best` is never left empty
      best_peak = peak;
      best = std::move(profiles);
    }
    if (best_peak <= limit) break;
  }
  Trajectory out(t.startTime());
  for (std::size_t i = 0; i < pieces.size(); ++i) out.append(pieces[i], YawPlan::fromProfile(best[i]));
  result.trajectory = std::move(out);
  result.changed = true;
  result.peak_yaw_rate = best_peak;
  return result;
}

}  // namespace real::detail
