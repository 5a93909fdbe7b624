#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <real/trajectory/detail/heading_limit.hpp>
#include <real/trajectory/min_snap_segment.hpp>
#include <real/trajectory/refinement.hpp>

using real::BoundaryState;
using real::Vec3;
using real::wrapAngle;

namespace {

constexpr double kYawRateMax = 1.0;  // [rad/s] Table I

/// The minimum-snap trajectory from rest through `points` to rest over `durations`, every
/// piece following the velocity heading (what refineTrajectory hands to a graph flight).
real::Trajectory restToRest(const std::vector<Vec3>& points, const std::vector<double>& durations) {
  BoundaryState<3> from = BoundaryState<3>::Zero(), to = BoundaryState<3>::Zero();
  from.row(0) = points.front().transpose();
  to.row(0) = points.back().transpose();
  real::Trajectory t(5.0);
  for (const auto& s : real::solveMinimumSnap(from, points, to, durations)) {
    t.append(s, real::YawPlan::followVelocity(0.0));
  }
  return t;
}

/// The largest yaw rate at instants 1 ms apart: what the trajectory reports and what its
/// wrapped yaw does between samples (a jump shows up as a huge difference quotient).
double denseYawRate(const real::Trajectory& t) {
  double peak = 0.0;
  double previous = t.sample(t.startTime()).yaw;
  const int n = static_cast<int>(std::ceil(t.duration() / 1e-3));
  for (int i = 1; i <= n; ++i) {
    const double time = t.startTime() + t.duration() * i / n;
    const real::FlatState s = t.sample(time);
    peak = std::max({peak, std::abs(s.yaw_rate), std::abs(wrapAngle(s.yaw - previous)) / (t.duration() / n)});
    previous = s.yaw;
  }
  return peak;
}

/// The same flight: same span, and p, v, a, j equal at instants 1 ms apart (1e-9 relative:
/// a split piece is the original re-expanded about a later instant, exact up to rounding).
/// Every boundary of `a` is one of `b`; b's pieces last at most 0.25 s where a's were split.
void requireSamePosition(const real::Trajectory& a, const real::Trajectory& b) {
  REQUIRE(a.startTime() == b.startTime());
  REQUIRE(std::abs(a.endTime() - b.endTime()) < 1e-9);
  const int n = static_cast<int>(std::ceil(a.duration() / 1e-3));
  double worst = 0.0;
  for (int i = 0; i <= n; ++i) {
    const double time = a.startTime() + a.duration() * i / n;
    const real::FlatState x = a.sample(time), y = b.sample(time);
    worst = std::max({worst, (x.p_W - y.p_W).norm() / (1 + x.p_W.norm()), (x.v_W - y.v_W).norm() / (1 + x.v_W.norm()),
                      (x.a_W - y.a_W).norm() / (1 + x.a_W.norm()), (x.j_W - y.j_W).norm() / (1 + x.j_W.norm())});
  }
  CHECK(worst < 1e-9);
  for (const real::TrajectoryPiece& pa : a.pieces()) {
    bool found = false;
    for (const real::TrajectoryPiece& pb : b.pieces()) found = found || std::abs(pb.start_time - pa.start_time) < 1e-9;
    CHECK(found);
  }
  if (b.pieceCount() != a.pieceCount()) {
    for (const real::TrajectoryPiece& pb : b.pieces()) CHECK(pb.position_W.duration() <= 0.25 + 1e-12);
  }
}

/// Yaw and yaw rate continuous where pieces meet (1e-6: rounding of the spline's coefficients).
void requireContinuousYaw(const real::Trajectory& t) {
  for (std::size_t i = 1; i < t.pieceCount(); ++i) {
    const real::TrajectoryPiece& a = t.piece(i - 1);
    const real::TrajectoryPiece& b = t.piece(i);
    REQUIRE(a.yaw.mode == real::YawMode::Profile);
    const double T = a.yaw.profile.duration();
    for (int d = 0; d <= 3; ++d) {
      CHECK(std::abs(a.yaw.profile.evaluate(T, d)(0) - b.yaw.profile.evaluate(0.0, d)(0)) < 1e-6);
    }
  }
}

}  // namespace

TEST_CASE("A corner taken at speed keeps the yaw rate limit, with the yaw lagging the heading",
          "[traj][heading]") {
  // An L of two 6 m legs, 1 m apart points, timed at 1.5 m/s (eq. 10): the heading turns by
  // pi/2 within about a metre of the corner, at about 2 rad/s.
  std::vector<Vec3> points;
  for (int x = 0; x <= 6; ++x) points.emplace_back(x, 0, 1);
  for (int y = 1; y <= 6; ++y) points.emplace_back(6, y, 1);
  std::vector<double> durations(points.size() - 1, 1.0 / 1.5);
  durations.front() = durations.back() = 35.0 / 16.0 / 1.5;  // from / to rest
  const real::Trajectory t = restToRest(points, durations);
  REQUIRE(denseYawRate(t) > 1.5 * kYawRateMax);  // the case is a real violation

  const real::detail::HeadingLimitResult r = real::detail::limitHeadingRate(t, kYawRateMax, 0.0, 0.0);
  REQUIRE(r.changed);
  const real::Trajectory& out = r.trajectory;
  requireSamePosition(t, out);
  requireContinuousYaw(out);
  // Dense peak within the limit: the sampled peak is held to 0.99 of it, and between 256
  // samples a piece's rate changes by far less than 1 %.
  CHECK(denseYawRate(out) <= kYawRateMax);
  CHECK(r.peak_yaw_rate <= 0.99 * kYawRateMax);
  const real::FlatState s0 = out.sample(out.startTime());
  CHECK(std::abs(s0.yaw) < 1e-9);
  CHECK(std::abs(s0.yaw_rate) < 1e-9);
  CHECK(std::abs(out.endState().yaw_rate) < 1e-9);
  // It still follows the flight: before the corner it flies along +x, and it has caught up
  // with leg B's heading (+y) before the end (0.1 rad: the minimum-snap curve itself still
  // comes in a few hundredths of a radian off +y where it slows below 0.1 m/s and the yaw holds).
  CHECK(std::abs(out.sample(out.startTime() + 2.0).yaw) < 0.05);
  CHECK(std::abs(wrapAngle(out.endState().yaw - M_PI / 2)) < 0.1);
  // ... and closely, as a yaw turning at psi_dot_max would: over the moving part (>= 0.3 m/s)
  // the yaw is 0.12 rad from the heading on average. The spline through knots only at the
  // refined segments' ends (about 0.7 s apart), before pieces were split at 0.25 s and the
  // knots taken from a rate-limited tracker, lagged by 0.25 rad on average here.
  double deviation = 0.0;
  int moving = 0;
  for (double time = out.startTime(); time < out.endTime(); time += 1e-3) {
    const real::FlatState s = t.sample(time);
    if (std::hypot(s.v_W.x(), s.v_W.y()) < 0.3) continue;
    deviation += std::abs(wrapAngle(out.sample(time).yaw - std::atan2(s.v_W.y(), s.v_W.x())));
    ++moving;
  }
  REQUIRE(moving > 1000);
  CHECK(deviation / moving < 0.15);
}

TEST_CASE("An out-and-back flight turns its yaw smoothly instead of flipping it at the reversal",
          "[traj][heading]") {
  // Out 3 m along +x and back through the start's neighbourhood: the velocity passes through
  // zero at the far point and the heading jumps by pi there.
  const std::vector<Vec3> points{Vec3(0, 0, 1), Vec3(1.5, 0.05, 1), Vec3(3, 0.1, 1), Vec3(1.5, 0.2, 1),
                                 Vec3(0, 0.3, 1)};
  const std::vector<double> durations{1.5, 1.0, 1.0, 1.5};
  const real::Trajectory t = restToRest(points, durations);
  REQUIRE(denseYawRate(t) > 10.0 * kYawRateMax);

  const real::detail::HeadingLimitResult r = real::detail::limitHeadingRate(t, kYawRateMax, t.sample(t.startTime()).yaw, 0.0);
  REQUIRE(r.changed);
  requireSamePosition(t, r.trajectory);
  requireContinuousYaw(r.trajectory);
  CHECK(denseYawRate(r.trajectory) <= kYawRateMax);
}

TEST_CASE("A trajectory whose heading already keeps the limit is returned as it was", "[traj][heading]") {
  // A straight 4 m flight from rest to rest: the heading never turns.
  const real::Trajectory t = restToRest({Vec3(0, 0, 1), Vec3(2, 2, 1), Vec3(4, 4, 1)}, {2.5, 2.5});
  const real::detail::HeadingLimitResult r = real::detail::limitHeadingRate(t, kYawRateMax, M_PI / 4, 0.0);
  CHECK_FALSE(r.changed);
  CHECK(r.trajectory.pieceCount() == t.pieceCount());
  requireSamePosition(t, r.trajectory);
  for (const real::TrajectoryPiece& p : r.trajectory.pieces()) CHECK(p.yaw.mode == real::YawMode::FollowVelocity);
  CHECK(r.peak_yaw_rate < 1e-9);
}

TEST_CASE("From a moving start the yaw continues the vehicle's yaw and rate", "[traj][heading]") {
  // Flying +x at 1.5 m/s while the yaw still lags 0.4 rad behind and turns at 0.6 rad/s (an
  // earlier lagging flight): the heading would jump by 0.4 rad at the start.
  BoundaryState<3> from = BoundaryState<3>::Zero(), to = BoundaryState<3>::Zero();
  from.row(1) << 1.5, 0, 0;
  to.row(0) << 4, 1, 0;
  const std::vector<Vec3> points{Vec3::Zero(), Vec3(2, 0, 0), Vec3(4, 1, 0)};
  real::Trajectory t(0.0);
  for (const auto& s : real::solveMinimumSnap(from, points, to, {1.4, 2.5})) t.append(s, real::YawPlan::followVelocity(0.0));
  const real::detail::HeadingLimitResult r = real::detail::limitHeadingRate(t, kYawRateMax, -0.4, 0.6);
  REQUIRE(r.changed);
  const real::FlatState s0 = r.trajectory.sample(0.0);
  CHECK(std::abs(s0.yaw + 0.4) < 1e-9);
  CHECK(std::abs(s0.yaw_rate - 0.6) < 1e-9);
  CHECK(denseYawRate(r.trajectory) <= kYawRateMax);
  requireContinuousYaw(r.trajectory);
}

TEST_CASE("limitHeadingRate rejects bad input by name", "[traj][heading]") {
  const real::Trajectory t = restToRest({Vec3(0, 0, 1), Vec3(2, 0, 1)}, {2.0});
  const double nan = std::numeric_limits<double>::quiet_NaN();
  REQUIRE_THROWS_WITH(real::detail::limitHeadingRate(t, 0.0, 0.0, 0.0), Catch::Contains("yaw_rate_max"));
  REQUIRE_THROWS_WITH(real::detail::limitHeadingRate(t, 1.0, nan, 0.0), Catch::Contains("start_yaw"));
  REQUIRE_THROWS_WITH(real::detail::limitHeadingRate(t, 1.0, 0.0, nan), Catch::Contains("start_yaw_rate"));
  REQUIRE_THROWS_WITH(real::detail::limitHeadingRate(real::Trajectory(), 1.0, 0.0, 0.0), Catch::Contains("empty"));
  const real::Trajectory turn = real::Trajectory::hoverTurn(Vec3(0, 0, 1), 0.0, 1.0, 1.0, 0.0);
  REQUIRE_THROWS_WITH(real::detail::limitHeadingRate(turn, 1.0, 0.0, 0.0), Catch::Contains("piece 0 has a yaw profile"));
  BoundaryState<3> from = BoundaryState<3>::Zero(), to = BoundaryState<3>::Zero();
  to.row(1) << 1, 0, 0;  // ends moving
  const real::Trajectory moving(real::minSnapSegment<3>(from, to, 2.0), real::YawPlan::followVelocity(0.0), 0.0);
  REQUIRE_THROWS_WITH(real::detail::limitHeadingRate(moving, 1.0, 0.0, 0.0), Catch::Contains("must end at rest"));
}
