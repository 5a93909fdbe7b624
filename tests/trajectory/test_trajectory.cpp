#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include <real/trajectory/min_snap_segment.hpp>
#include <real/trajectory/trajectory.hpp>

using real::BoundaryState;
using real::Vec3;
using real::wrapAngle;

namespace {

// Two minimum-snap pieces sharing a random middle state: a continuous two-piece trajectory.
real::Trajectory twoPieces(std::mt19937& rng, double t0) {
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  BoundaryState<3> b[3];
  for (auto& s : b)
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 3; ++c) s(r, c) = u(rng);
  b[0].row(1) << 1.2, 0.4, 0.1;  // moving, so the heading is defined at the start
  real::Trajectory traj(t0);
  traj.append(real::minSnapSegment<3>(b[0], b[1], 1.3), real::YawPlan::followVelocity(0.0));
  traj.append(real::minSnapSegment<3>(b[1], b[2], 0.7),
              real::YawPlan::fromProfile(real::smoothYaw(0.3, -2.9, 0.7)));
  return traj;
}

}  // namespace

TEST_CASE("Trajectory sampling matches finite differences across pieces, slices and ends",
          "[traj][trajectory]") {
  std::mt19937 rng(11);
  const double t0 = 100.0;
  const real::Trajectory traj = twoPieces(rng, t0);
  REQUIRE(traj.startTime() == t0);
  REQUIRE(traj.duration() == Approx(2.0));
  // Central differences of p, v, a against v, a, j. h = 1e-5 s: truncation ~h^2 |x'''| < 1e-8,
  // rounding ~1e-16 * 100 / 1e-5 = 1e-9 (absolute times near 100 s), so 1e-6 holds.
  const double h = 1e-5;
  for (double t = t0 + 0.01; t < traj.endTime() - 0.01; t += 0.0373) {
    const real::FlatState s = traj.sample(t), a = traj.sample(t - h), b = traj.sample(t + h);
    CHECK(s.time == t);
    CHECK(((b.p_W - a.p_W) / (2 * h) - s.v_W).norm() < 1e-6 * (1 + s.v_W.norm()));
    CHECK(((b.v_W - a.v_W) / (2 * h) - s.a_W).norm() < 1e-6 * (1 + s.a_W.norm()));
    CHECK(((b.a_W - a.a_W) / (2 * h) - s.j_W).norm() < 1e-6 * (1 + s.j_W.norm()));
    // Yaw rate against the difference of wrapped yaws (wrapped again: across +-pi).
    const double dyaw = real::wrapAngle(b.yaw - a.yaw) / (2 * h);
    CHECK(dyaw == Approx(s.yaw_rate).margin(1e-4 * (1 + std::abs(s.yaw_rate))));
    CHECK(s.yaw > -M_PI);
    CHECK(s.yaw <= M_PI);
    if (t < t0 + 1.3) {  // the FollowVelocity piece: psi = atan2(v_y, v_x)
      CHECK(s.yaw == Approx(std::atan2(s.v_W.y(), s.v_W.x())).margin(1e-12));
    }
  }
  // Past the ends: clamped states with the clamped time.
  const real::FlatState before = traj.sample(t0 - 5.0), first = traj.sample(t0);
  CHECK(before.time == t0);
  CHECK(before.p_W == first.p_W);
  CHECK(before.v_W == first.v_W);
  const real::FlatState after = traj.sample(traj.endTime() + 3.0), last = traj.sample(traj.endTime());
  CHECK(after.time == traj.endTime());
  CHECK(after.p_W == last.p_W);
  CHECK(after.yaw == Approx(real::wrapAngle(-2.9)));
  // A slice samples like the original on its span, and from(t) starts at t.
  const real::Trajectory part = traj.slice(t0 + 0.4, t0 + 1.8);
  REQUIRE(part.pieceCount() == 2);
  CHECK(part.startTime() == Approx(t0 + 0.4));
  CHECK(part.endTime() == Approx(t0 + 1.8));
  for (double t = t0 + 0.4; t <= t0 + 1.8; t += 0.05) {
    const real::FlatState x = traj.sample(t), y = part.sample(t);
    // 1e-9: the Taylor shift of a degree-7 polynomial by < 1.3 s keeps ~12 digits.
    CHECK((x.p_W - y.p_W).norm() < 1e-9);
    CHECK((x.j_W - y.j_W).norm() < 1e-8);
    CHECK(std::abs(real::wrapAngle(x.yaw - y.yaw)) < 1e-9);
  }
  CHECK(traj.from(t0 + 1.5).startTime() == Approx(t0 + 1.5));
  // Sample points: consecutive chords within the spacing, ends included.
  const real::PathSamples pts = traj.samplePoints(0.1);
  CHECK(pts.max_gap <= 0.1);
  CHECK(pts.points_W.front() == traj.sample(t0).p_W);
  CHECK((pts.points_W.back() - traj.sample(traj.endTime()).p_W).norm() < 1e-12);
  for (std::size_t i = 1; i < pts.points_W.size(); ++i)
    CHECK((pts.points_W[i] - pts.points_W[i - 1]).norm() <= pts.max_gap);
}

TEST_CASE("Trajectory rejects discontinuous pieces and non-finite input by name", "[traj][trajectory]") {
  std::mt19937 rng(12);
  real::Trajectory traj = twoPieces(rng, 0.0);
  BoundaryState<3> far = BoundaryState<3>::Zero();
  far(0, 0) = 50.0;
  REQUIRE_THROWS_WITH(traj.append(real::minSnapSegment<3>(far, far, 1.0), real::YawPlan::followVelocity(0)),
                      Catch::Contains("position jumps"));
  CHECK(traj.pieceCount() == 2);  // state intact
  REQUIRE_THROWS_WITH(traj.sample(std::numeric_limits<double>::quiet_NaN()),
                      Catch::Contains("Trajectory::sample t must be finite"));
  REQUIRE_THROWS_WITH(real::Trajectory().sample(0.0), Catch::Contains("empty trajectory"));
  REQUIRE_THROWS_WITH(real::Trajectory::hoverTurn(Vec3(0, 0, std::nan("")), 0, 1, 1.0, 0.0),
                      Catch::Contains("hoverTurn p_W must be finite"));
  REQUIRE_THROWS_WITH(real::Trajectory::hoverTurn(Vec3::Zero(), 0, 1, 0.0, 0.0),
                      Catch::Contains("yaw_rate_max must be > 0, got 0"));
  REQUIRE_THROWS_WITH(traj.appendYawTurn(1.0, 1.0), Catch::Contains("end at rest"));
}

namespace {

/// Samples a hover turn on a fine grid: the peak |yaw rate| and the peak |yaw acceleration| as
/// finite differences of the rate (a difference is a mean over its step, never above the true
/// peak), checking on the way that the vehicle stays put and turns one way only.
struct TurnPeaks {
  double rate = 0.0, acceleration = 0.0;
};
TurnPeaks sampleTurn(const real::Trajectory& turn, const Vec3& p_W, double sign, int steps) {
  TurnPeaks peaks;
  const double dt = turn.duration() / steps;
  double previous_rate = 0.0;
  for (int k = 0; k <= steps; ++k) {
    const real::FlatState s = turn.sample(turn.startTime() + k * dt);
    CHECK((s.p_W - p_W).norm() == 0.0);
    CHECK(s.v_W.norm() == 0.0);
    CHECK(sign * s.yaw_rate >= -1e-12);  // monotone: never turns back
    peaks.rate = std::max(peaks.rate, std::abs(s.yaw_rate));
    if (k > 0) peaks.acceleration = std::max(peaks.acceleration, std::abs(s.yaw_rate - previous_rate) / dt);
    previous_rate = s.yaw_rate;
  }
  return peaks;
}

}  // namespace

TEST_CASE("A hover turn reaches its yaw the short way within the yaw-rate and acceleration limits",
          "[traj][trajectory]") {
  // From 3.0 to -3.0 rad the short way is +0.283 rad through pi, not -6 rad. At 0.5 rad/s the
  // ramps take 15/8 * 0.5 / 3.75 = 0.25 s each and turn 0.0625 rad each; the rest is cruise.
  const Vec3 p_W(1, 2, 3);
  const real::Trajectory turn = real::Trajectory::hoverTurn(p_W, 3.0, -3.0, 0.5, 7.0);
  REQUIRE_FALSE(turn.empty());
  CHECK(turn.pieceCount() == 3);
  const double delta = 2 * M_PI - 6.0;
  const double ramp = 15.0 / 8.0 * 0.5 / real::kHoverYawAccelerationMax;
  CHECK(turn.duration() == Approx(delta / 0.5 + ramp).epsilon(1e-12));
  CHECK(real::hoverTurnDuration(3.0, -3.0, 0.5) == Approx(turn.duration()).epsilon(1e-12));
  // Shorter than the single rest-to-rest profile it replaces (35/16 delta / rate = 1.24 s).
  CHECK(turn.duration() < 0.7 * real::smoothYawDuration(3.0, -3.0, 0.5));
  const TurnPeaks peaks = sampleTurn(turn, p_W, +1.0, 4000);
  // The cruise holds the rate exactly (to rounding of its linear polynomial).
  CHECK(peaks.rate <= 0.5 * (1 + 1e-9));
  CHECK(peaks.rate == Approx(0.5).epsilon(1e-9));
  // Finite differences over dt = 0.2 ms read the smoothstep's peak slope to ~1e-6 relative.
  CHECK(peaks.acceleration <= real::kHoverYawAccelerationMax * (1 + 1e-9));
  CHECK(peaks.acceleration == Approx(real::kHoverYawAccelerationMax).epsilon(1e-4));
  CHECK(turn.sample(turn.endTime()).yaw == Approx(-3.0).margin(1e-12));  // wrapped
  CHECK(turn.sample(turn.endTime()).yaw_rate == Approx(0.0).margin(1e-12));
  // Continuous rate across the pieces' joints.
  for (std::size_t i = 1; i < turn.pieceCount(); ++i) {
    const double t = turn.piece(i).start_time;
    CHECK(turn.sample(t - 1e-9).yaw_rate == Approx(turn.sample(t + 1e-9).yaw_rate).margin(1e-7));
    CHECK(turn.sample(t - 1e-9).yaw == Approx(turn.sample(t + 1e-9).yaw).margin(1e-8));
  }
}

TEST_CASE("A short hover turn ramps to a lower peak rate and keeps the acceleration limit",
          "[traj][trajectory]") {
  // 0.2 rad at 1 rad/s: a full ramp pair would turn 15/8 / 3.75 = 0.5 rad, so the peak rate is
  // sqrt(0.2 * 3.75 / (15/8)) = 0.632 rad/s and the two ramps last 0.2 / 0.632 s together.
  const Vec3 p_W(0, 0, 1);
  const real::Trajectory turn = real::Trajectory::hoverTurn(p_W, 0.5, 0.3, 1.0, 0.0);
  CHECK(turn.pieceCount() == 2);
  const double rate = std::sqrt(0.2 * real::kHoverYawAccelerationMax / (15.0 / 8.0));
  CHECK(turn.duration() == Approx(2 * 0.2 / rate).epsilon(1e-12));
  const TurnPeaks peaks = sampleTurn(turn, p_W, -1.0, 4000);
  // The peak sits at the joint of the two ramps, where the grid samples it.
  CHECK(peaks.rate == Approx(rate).epsilon(1e-9));
  CHECK(peaks.acceleration <= real::kHoverYawAccelerationMax * (1 + 1e-9));
  CHECK(peaks.acceleration == Approx(real::kHoverYawAccelerationMax).epsilon(1e-4));
  CHECK(turn.sample(turn.endTime()).yaw == Approx(0.3).margin(1e-12));
  // A half turn at 1 rad/s takes pi + 0.5 s instead of 35/16 pi.
  CHECK(real::hoverTurnDuration(0.0, M_PI, 1.0) == Approx(M_PI + 0.5).epsilon(1e-12));
  CHECK(real::hoverTurnDuration(1.0, 1.0, 1.0) == 0.0);
  CHECK(real::Trajectory::hoverTurn(p_W, 1.0, 1.0, 1.0, 0.0).empty());
  REQUIRE_THROWS_WITH(real::hoverTurnDuration(std::nan(""), 1.0, 1.0),
                      Catch::Contains("hoverTurnDuration yaw_from must be finite"));
  REQUIRE_THROWS_WITH(real::Trajectory::hoverTurn(p_W, 0.0, 1.0, -1.0, 0.0),
                      Catch::Contains("Trajectory::hoverTurn yaw_rate_max must be > 0"));
}

namespace {

/// Two FollowVelocity pieces: from rest at (-4, -1, 1) to a curving approach that passes (0, 0, 1)
/// at (1.5, 0.5, 0) m/s and ends at rest at (4, 2, 1.2), plus a 0.1 s hover.
real::Trajectory curvingApproach() {
  BoundaryState<3> rest_a = BoundaryState<3>::Zero(), pass = BoundaryState<3>::Zero(),
                   rest_b = BoundaryState<3>::Zero();
  rest_a.row(0) << -4, -1, 1;
  pass.row(0) << 0, 0, 1;
  pass.row(1) << 1.5, 0.5, 0;
  pass.row(2) << 0, 0.3, 0;
  pass.row(3) << 0.2, -0.4, 0;
  rest_b.row(0) << 4, 2, 1.2;
  real::Trajectory t(2.0);
  t.append(real::minSnapSegment<3>(rest_a, pass, 3.0), real::YawPlan::followVelocity(0.0));
  t.append(real::minSnapSegment<3>(pass, rest_b, 4.0), real::YawPlan::followVelocity(0.0));
  t.append(real::PolynomialSegment<3>::constant(Vec3(4, 2, 1.2), 0.1), real::YawPlan::followVelocity(0.0));
  return t;
}

}  // namespace

TEST_CASE("A turn on approach leaves the heading smoothly, keeps the rate limit and the path",
          "[traj][trajectory]") {
  const real::Trajectory flown = curvingApproach();
  const double heading_end = flown.sample(flown.endTime()).yaw;
  const double target = wrapAngle(heading_end + 1.5);
  real::Trajectory in_place = flown, approach = flown;
  in_place.appendYawTurn(target, 1.0);
  approach.appendYawTurnOnApproach(target, 1.0);
  // Same positions wherever both are defined; the approach's hover turn is shorter.
  CHECK(approach.endTime() < in_place.endTime() - 0.5);
  for (double t = flown.startTime(); t <= approach.endTime(); t += 0.01) {
    CHECK((approach.sample(t).p_W - in_place.sample(std::min(t, in_place.endTime())).p_W).norm() <=
          (t <= flown.endTime() ? 1e-12 : 1e-9));
  }
  // Within the rate limit everywhere (1 ms grid), and at the target in the end.
  double peak = 0.0;
  for (double t = flown.startTime(); t <= approach.endTime(); t += 1e-3) {
    peak = std::max(peak, std::abs(approach.sample(t).yaw_rate));
  }
  CHECK(peak <= 1.0 + 1e-9);
  CHECK(std::abs(wrapAngle(approach.sample(approach.endTime()).yaw - target)) < 1e-9);
  // The profile starts with the heading's yaw, rate, acceleration and jerk (here 0.32 rad,
  // 0.18 rad/s, -0.30 rad/s^2, 1.10 rad/s^3), so it departs from the velocity heading only at
  // fourth order: 1.6e-13 rad 1 ms in, 1.6e-9 rad 10 ms in (ratio 1e4). A jerk off by d would
  // add d * 1.7e-10 rad at 1 ms (with the jerk term dropped: 7.7e-12 rad), an acceleration off
  // by d would add d * 5e-7 rad.
  const double t_joint = approach.piece(1).start_time;
  CHECK(std::abs(wrapAngle(approach.sample(t_joint + 1e-3).yaw - flown.sample(t_joint + 1e-3).yaw)) < 1e-12);
  CHECK(std::abs(wrapAngle(approach.sample(t_joint + 1e-2).yaw - flown.sample(t_joint + 1e-2).yaw)) < 1e-8);
  CHECK(approach.sample(t_joint - 1e-9).yaw_rate == Approx(approach.sample(t_joint + 1e-9).yaw_rate).margin(1e-6));
  // The turn has started before the vehicle stops: part of it is done by the hover's start.
  const double at_stop = approach.sample(flown.endTime()).yaw;
  CHECK(std::abs(wrapAngle(target - at_stop)) < std::abs(wrapAngle(target - heading_end)) - 0.3);
}

TEST_CASE("A turn on approach falls back to turning in place when nothing moves", "[traj][trajectory]") {
  real::Trajectory hover(real::PolynomialSegment<3>::constant(Vec3(1, 1, 1), 1.0), real::YawPlan::followVelocity(0.2), 0.0);
  real::Trajectory expected = hover;
  hover.appendYawTurnOnApproach(2.0, 1.0);
  expected.appendYawTurn(2.0, 1.0);
  CHECK(hover.endTime() == Approx(expected.endTime()).epsilon(1e-15));
  CHECK(hover.sample(hover.endTime()).yaw == Approx(2.0).margin(1e-12));
  real::Trajectory moving = curvingApproach().slice(2.0, 6.0);  // ends at (0, 0, 1), moving
  REQUIRE_THROWS_WITH(moving.appendYawTurnOnApproach(1.0, 1.0), Catch::Contains("needs the trajectory to end at rest"));
  REQUIRE_THROWS_WITH(hover.appendYawTurnOnApproach(std::nan(""), 1.0),
                      Catch::Contains("appendYawTurnOnApproach yaw_to must be finite"));
}

TEST_CASE("endState is the last piece's exact end, so a continuation planned from it can be appended",
          "[traj][trajectory]") {
  // Short pieces with a large snap late in a run: (t0 + T) - t0 need not round back to T, and
  // sample(endTime()) then reads the jerk an instant early, off by more than append's 1e-6
  // tolerance (a settle planned from it threw "Trajectory::append: jerk jumps" out of
  // Explorer::plan in a small_maze run at t ~ 500 s). endState() evaluates at T itself.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0), start(100.0, 900.0), len(1e-4, 2e-3);
  int sample_off = 0;  // how often sample(endTime()) missed the exact end (the hazard is real)
  for (int trial = 0; trial < 200; ++trial) {
    BoundaryState<3> a = BoundaryState<3>::Zero(), b = BoundaryState<3>::Zero();
    for (int c = 0; c < 3; ++c) {
      a(0, c) = 10.0 * u(rng);
      b(0, c) = a(0, c) + 1e-4 * u(rng);
      b(3, c) = 1e-3 * u(rng);  // jerk left at the end (a near-rest state)
    }
    const auto seg = real::minSnapSegment<3>(a, b, len(rng));
    real::Trajectory t(seg, real::YawPlan::followVelocity(0.0), start(rng));
    const real::FlatState end = t.endState();
    const double T = seg.duration();
    CHECK(end.p_W == seg.evaluate(T, 0));
    CHECK(end.v_W == seg.evaluate(T, 1));
    CHECK(end.a_W == seg.evaluate(T, 2));
    CHECK(end.j_W == seg.evaluate(T, 3));
    CHECK(end.time == t.endTime());
    if (t.sample(t.endTime()).j_W != end.j_W) ++sample_off;
    // A continuation from that state (here: to rest in 0.1 s) appends without a jump.
    BoundaryState<3> from;
    from << end.p_W.transpose(), end.v_W.transpose(), end.a_W.transpose(), end.j_W.transpose();
    BoundaryState<3> rest = BoundaryState<3>::Zero();
    rest.row(0) = end.p_W.transpose();
    CHECK_NOTHROW(t.append(real::minSnapSegment<3>(from, rest, 0.1), real::YawPlan::followVelocity(0.0)));
  }
  CHECK(sample_off > 0);
  REQUIRE_THROWS_WITH(real::Trajectory(1.0).endState(), Catch::Contains("endState on an empty trajectory"));
}

TEST_CASE("A turn in place follows a short braking piece late in a run, whose end rounds off rest",
          "[traj][trajectory]") {
  // A 2 ms piece from a slow, jerky state to rest at t = 262.72 s (small_maze seed 5 met a
  // 13 ms one): its own end is at rest to rounding, but endTime() - start rounds by ~6e-14 s,
  // and with the snap such a short stop needs, sampling there read |j| = 1.2e-4 (1.4e-6 in the
  // run), above appendYawTurn's 1e-6. The turn must start from the piece's own end state.
  BoundaryState<3> from = BoundaryState<3>::Zero(), to = BoundaryState<3>::Zero();
  from.row(0) << 3.1, 7.9, 1.2;
  from.row(1) << 0.01, -0.004, 0.0;
  from.row(2) << -0.9, 0.3, 0.1;
  from.row(3) << 40.0, -24.0, 4.0;
  to.row(0) << 3.1001, 7.9, 1.2;
  real::Trajectory t(real::minSnapSegment<3>(from, to, 0.0020600000000000002), real::YawPlan::followVelocity(0.0),
                     262.72000000000003);
  const real::FlatState e = t.endState();
  REQUIRE(std::max({e.v_W.norm(), e.a_W.norm(), e.j_W.norm()}) <= 1e-6);
  REQUIRE_NOTHROW(t.appendYawTurn(1.0, 1.0));
  CHECK(std::abs(t.endState().yaw - 1.0) < 1e-9);
}

TEST_CASE("A trajectory moved by a pose correction is the same flight, turned and shifted rigidly",
          "[traj][trajectory]") {
  // Pieces of every yaw kind: minimum-snap pieces that follow the velocity, a hover turn (a
  // yaw profile) and a hover (a fallback yaw). Moved by D (a turn about z and a shift, as a
  // 4-DoF loop correction moves the estimate), every sample must be D applied to the sample at
  // the same time: p -> D p, v, a, j turned by D, yaw turned by D's angle, yaw rate unchanged.
  std::mt19937 rng(11);
  real::Trajectory t = twoPieces(rng, 3.0);
  const real::FlatState end = t.endState();
  // Brake the second piece's end to rest with a minimum-snap stop, then turn and hover there.
  BoundaryState<3> from, to = BoundaryState<3>::Zero();
  from << end.p_W.transpose(), end.v_W.transpose(), end.a_W.transpose(), end.j_W.transpose();
  to.row(0) = (end.p_W + 0.5 * end.v_W).transpose();
  t.append(real::minSnapSegment<3>(from, to, 1.0), real::YawPlan::followVelocity(end.yaw));
  t.appendYawTurn(end.yaw + 2.0, 1.0);
  t.concatenate(real::Trajectory::hover(t.endState().p_W, t.endState().yaw, t.endTime(), 0.5));
  for (const double angle : {0.0, 0.3, -2.9}) {
    const Eigen::Isometry3d D = Eigen::Translation3d(Vec3(0.4, -1.1, 0.2)) *
                                Eigen::AngleAxisd(angle, Vec3::UnitZ());
    const real::Trajectory m = t.transformed(D);
    REQUIRE(m.pieceCount() == t.pieceCount());
    CHECK(m.startTime() == t.startTime());
    CHECK(m.endTime() == t.endTime());
    for (double s = t.startTime(); s <= t.endTime(); s += 0.013) {
      const real::FlatState a = t.sample(s), b = m.sample(s);
      CAPTURE(angle, s);
      CHECK((b.p_W - D * a.p_W).norm() < 1e-9);
      CHECK((b.v_W - D.linear() * a.v_W).norm() < 1e-9);
      CHECK((b.a_W - D.linear() * a.a_W).norm() < 1e-9);
      CHECK((b.j_W - D.linear() * a.j_W).norm() < 1e-8);
      CHECK(std::abs(wrapAngle(b.yaw - a.yaw - angle)) < 1e-9);
      CHECK(b.yaw_rate == Approx(a.yaw_rate).margin(1e-9));
    }
  }
  // Only a turn about z and a shift: anything that tilts the vertical, or is not finite, is
  // refused by name.
  const Eigen::Isometry3d tilt(Eigen::AngleAxisd(0.1, Vec3::UnitX()));
  CHECK_THROWS_WITH(t.transformed(tilt), Catch::Contains("rotation about z"));
  Eigen::Isometry3d bad = Eigen::Isometry3d::Identity();
  bad.translation().x() = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_WITH(t.transformed(bad), Catch::Contains("finite"));
}
