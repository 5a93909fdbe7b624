// The leading yaw (HeadingMode::Lead, docs/architecture.md "Heading"): the camera's yaw is its
// own profile within the yaw-rate and yaw-acceleration limits, checked here against dense
// sampling, independently of the instants leadYaw() itself uses.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>

#include <real/trajectory/peacock_bank.hpp>
#include <real/trajectory/trajectory.hpp>

using real::FlatState;
using real::Vec3;

namespace {

struct YawPeaks {
  double rate = 0.0;
  double accel = 0.0;
};

YawPeaks densePeaks(const real::PolynomialSegment<1>& profile) {
  YawPeaks p;
  for (int k = 0; k <= 4000; ++k) {
    const double t = profile.duration() * k / 4000.0;
    p.rate = std::max(p.rate, std::abs(profile.evaluate(t, 1)(0)));
    p.accel = std::max(p.accel, std::abs(profile.evaluate(t, 2)(0)));
  }
  return p;
}

}  // namespace

TEST_CASE("leadYaw keeps the yaw-rate and yaw-acceleration limits and turns towards its target",
          "[trajectory][lead]") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> yaw(-3.1, 3.1), rate(-1.0, 1.0), duration(0.4, 3.0);
  const double rate_max = 1.0, accel_max = 3.75;
  for (int n = 0; n < 500; ++n) {
    const double from = yaw(rng), to = yaw(rng), r0 = rate(rng), T = duration(rng);
    const real::PolynomialSegment<1> p = real::leadYaw(from, r0, to, T, rate_max, accel_max);
    CAPTURE(from, to, r0, T);
    REQUIRE(p.duration() == Approx(T));
    CHECK(p.evaluate(0.0)(0) == Approx(from).margin(1e-12));
    CHECK(p.evaluate(0.0, 1)(0) == Approx(r0).margin(1e-12));
    CHECK(p.evaluate(T, 1)(0) == Approx(0.0).margin(1e-9));  // at rest in yaw at the end
    const YawPeaks peaks = densePeaks(p);
    const double delta = real::wrapAngle(to - from);
    const double turned = p.evaluate(T)(0) - from;
    // Held at 65 instants to 99 % of each limit, the whole profile keeps the limits whenever
    // they can be kept. Bringing a fast start rate to rest within a short T can need more
    // yaw acceleration than allowed; then no turn is added (turned == 0).
    if (std::abs(turned) > 1e-12 || (peaks.rate <= rate_max && peaks.accel <= accel_max)) {
      CHECK(peaks.rate <= rate_max);
      CHECK(peaks.accel <= accel_max);
    }
    // First steps last at least T = l_traj / v_max (1.67 s at Table I's values): from any
    // start rate within the limit the limits are then always kept.
    if (T >= 1.6) {
      CHECK(peaks.rate <= rate_max);
      CHECK(peaks.accel <= accel_max);
    }
    // Never past the target, and the same way round as the short turn to it.
    CHECK(turned * delta >= -1e-12);
    CHECK(std::abs(turned) <= std::abs(delta) + 1e-9);
  }
}

TEST_CASE("leadYaw reaches a target within the limits, and turns as far as they allow otherwise",
          "[trajectory][lead]") {
  // 0.2 rad in 2 s from rest: the rest-to-rest turn peaks at 35/16 * 0.1 = 0.22 rad/s.
  const real::PolynomialSegment<1> small = real::leadYaw(0.0, 0.0, 0.2, 2.0, 1.0, 3.75);
  CHECK(small.evaluate(2.0)(0) == Approx(0.2).margin(1e-12));
  // Pi/2 in 1.67 s: the rate limit allows 16/35 * 1.67 = 0.76 rad, the acceleration limit more.
  const real::PolynomialSegment<1> big = real::leadYaw(0.0, 0.0, 1.5707963, 1.6667, 1.0, 3.75);
  CHECK(big.evaluate(1.6667)(0) == Approx(0.99 * 16.0 / 35.0 * 1.6667).epsilon(0.005));
  CHECK(densePeaks(big).rate == Approx(0.99).epsilon(0.005));
  // A start turning faster than the limit: no turn is added, the rate is only brought to rest.
  const real::PolynomialSegment<1> fast = real::leadYaw(0.0, 1.5, 1.0, 1.0, 1.0, 3.75);
  CHECK(fast.evaluate(1.0, 1)(0) == Approx(0.0).margin(1e-9));
  CHECK_THROWS_WITH(real::leadYaw(0.0, 0.0, 1.0, 0.0, 1.0, 3.75), Catch::Contains("leadYaw duration"));
  CHECK_THROWS_WITH(real::leadYaw(0.0, 0.0, 1.0, 1.0, 1.0, -1.0), Catch::Contains("yaw_acceleration_max"));
  CHECK_THROWS_WITH(real::leadYaw(0.0, NAN, 1.0, 1.0, 1.0, 3.75), Catch::Contains("yaw_rate_from"));
}

TEST_CASE("A Lead bank's first steps start at the state's yaw and keep the yaw limits from any start",
          "[trajectory][lead][peacock]") {
  real::PeacockOptions o;
  o.heading = real::HeadingMode::Lead;
  o.yaw_spread = 0.6;  // wider than FollowVelocity allows at 1.5 m/s: no yaw-rate check (validate)
  REQUIRE_NOTHROW(o.validate());
  const real::PeacockBank bank(o);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> unit(-1.0, 1.0), speed(0.0, o.v_max);
  for (int n = 0; n < 60; ++n) {
    FlatState s;
    s.p_W = Vec3(unit(rng), unit(rng), 1.0);
    const double heading = 3.0 * unit(rng);
    const double v = n % 4 == 0 ? 0.0 : speed(rng);
    s.v_W = v * Vec3(std::cos(heading), std::sin(heading), 0.0);
    s.a_W = Vec3(unit(rng), unit(rng), 0.3 * unit(rng));
    s.yaw = real::wrapAngle(heading + 0.8 * unit(rng));  // the camera off the velocity
    s.yaw_rate = o.yaw_rate_max * unit(rng);
    const real::PlacedPeacockBank placed = bank.placeFrom(s);
    CAPTURE(n, v, heading, s.yaw, s.yaw_rate);
    // The fan is centred on the velocity once the start moves, on the yaw otherwise.
    const double centre = v >= o.follow_heading_min_speed ? heading : s.yaw;
    CHECK(std::abs(real::wrapAngle(placed.heading() - centre)) < 1e-9);
    for (int i = 0; i < placed.pitchCount(); ++i) {
      for (int j = 0; j < placed.yawCount(); ++j) {
        const real::Trajectory t = placed.firstStepTrajectory(i, j, 3.0);
        const FlatState start = t.sample(3.0);
        CHECK(std::abs(real::wrapAngle(start.yaw - s.yaw)) < 1e-9);
        CHECK(start.yaw_rate == Approx(s.yaw_rate).margin(1e-9));
        REQUIRE(t.piece(0).yaw.mode == real::YawMode::Profile);
        const YawPeaks peaks = densePeaks(t.piece(0).yaw.profile);
        CHECK(peaks.rate <= o.yaw_rate_max);
        CHECK(peaks.accel <= o.yaw_acceleration_max);
        // The camera turns towards the step's end heading, never away from it.
        const double want = real::wrapAngle(placed.endHeading(i, j) - s.yaw);
        const double turned = t.piece(0).yaw.profile.evaluate(t.piece(0).yaw.profile.duration())(0) - s.yaw;
        CHECK(turned * want >= -1e-9);
      }
    }
  }
}

TEST_CASE("FollowVelocity keeps the paper's fan limit; Lead lifts it", "[trajectory][lead][peacock]") {
  real::PeacockOptions o;
  o.yaw_spread = 0.6;
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("PeacockOptions.yaw_spread"));
  o.heading = real::HeadingMode::Lead;
  CHECK_NOTHROW(o.validate());
  o.yaw_acceleration_max = 0.0;
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("PeacockOptions.yaw_acceleration_max"));
  CHECK(std::string(real::toString(real::HeadingMode::Lead)) == "lead");
  CHECK(std::string(real::toString(real::HeadingMode::FollowVelocity)) == "follow-velocity");
}

TEST_CASE("A leading yaw from a hover turn at the yaw-rate limit goes on turning within it",
          "[trajectory][lead][peacock]") {
  // The cruise of a hover turn is at yaw_rate_max (read back with rounding, 1 + 1e-14 of it).
  // Held to 99 % of the limit from such a start no profile fits; the step must not then stop
  // the turn the camera is making (it used to: every entry kept only the rate's settle, or was
  // refused by the local planner's rate check, so no step could be planned mid-turn).
  const real::Trajectory turn = real::Trajectory::hoverTurn(Vec3(0.0, 0.0, 1.0), 0.0, 3.0, 1.0, 0.0);
  const FlatState s = turn.sample(0.5 * turn.endTime());
  REQUIRE(s.yaw_rate == Approx(1.0).epsilon(1e-12));
  for (const double to : {1.2, -1.2}) {
    const real::PolynomialSegment<1> p = real::leadYaw(s.yaw, s.yaw_rate, s.yaw + to, 1.6667, 1.0, 3.75);
    CAPTURE(to);
    const YawPeaks peaks = densePeaks(p);
    CHECK(peaks.rate <= 1.0 * (1.0 + 1e-6));
    CHECK(peaks.accel <= 3.75);
    const double turned = p.evaluate(p.duration())(0) - s.yaw;
    // Onwards: most of the way (0.86 rad of the 1.2); back: the turn is reversed as far as the
    // acceleration limit allows after braking the rate.
    if (to > 0) CHECK(turned > 0.8);
    if (to < 0) CHECK(turned < -0.2);
  }
  // Much faster than the limit is not rounding: no turn is added, the rate is brought to rest.
  const real::PolynomialSegment<1> fast = real::leadYaw(0.0, 1.01, 1.2, 1.6667, 1.0, 3.75);
  CHECK(fast.evaluate(1.6667)(0) == Approx(real::leadYaw(0.0, 1.01, -1.2, 1.6667, 1.0, 3.75).evaluate(1.6667)(0)));

  // A Lead bank placed at that state: every first step keeps the limit the local planner checks.
  real::PeacockOptions o;
  o.heading = real::HeadingMode::Lead;
  o.yaw_spread = 0.6;
  const real::PeacockBank bank(o);
  const real::PlacedPeacockBank placed = bank.placeFrom(s);
  int turning_on = 0;
  for (int i = 0; i < placed.pitchCount(); ++i) {
    for (int j = 0; j < placed.yawCount(); ++j) {
      const real::Trajectory t = placed.firstStepTrajectory(i, j, 0.0);
      const YawPeaks peaks = densePeaks(t.piece(0).yaw.profile);
      CHECK(peaks.rate <= o.yaw_rate_max * (1.0 + 1e-6));
      CHECK(peaks.accel <= o.yaw_acceleration_max);
      const double want = real::wrapAngle(placed.endHeading(i, j) - s.yaw);
      const double turned = t.piece(0).yaw.profile.evaluate(t.piece(0).yaw.profile.duration())(0) - s.yaw;
      if (want > 0.1) {  // the way the vehicle is turning: it keeps turning, most of the way
        CHECK(turned > 0.5 * want);
        ++turning_on;
      }
    }
  }
  CHECK(turning_on >= placed.pitchCount() * 2);
}

TEST_CASE("A Lead bank placed with a fan yaw is centred there and still starts at the camera's yaw",
          "[trajectory][lead][peacock]") {
  real::PeacockOptions o;
  o.heading = real::HeadingMode::Lead;
  o.yaw_spread = 0.6;
  const real::PeacockBank bank(o);
  FlatState s;
  s.p_W = Vec3(1.0, 2.0, 1.0);
  s.yaw = 0.3;
  for (double fan : {0.3 + M_PI / 2, 0.3 + 3 * M_PI / 4, 0.3 - M_PI}) {
    CAPTURE(fan);
    const real::PlacedPeacockBank placed = bank.placeFrom(s, fan);
    CHECK(std::abs(real::wrapAngle(placed.heading() - fan)) < 1e-9);
    // Same end points as the bank placed from a hover already turned to the fan yaw.
    FlatState turned = s;
    turned.yaw = fan;
    const real::PlacedPeacockBank reference = bank.placeFrom(turned);
    for (int i = 0; i < placed.pitchCount(); ++i) {
      for (int j = 0; j < placed.yawCount(); ++j) {
        CHECK((placed.endPoint_W(i, j) - reference.endPoint_W(i, j)).norm() < 1e-9);
        const real::Trajectory t = placed.firstStepTrajectory(i, j, 0.0);
        CHECK(std::abs(real::wrapAngle(t.sample(0.0).yaw - s.yaw)) < 1e-9);
        const YawPeaks peaks = densePeaks(t.piece(0).yaw.profile);
        CHECK(peaks.rate <= o.yaw_rate_max);
        CHECK(peaks.accel <= o.yaw_acceleration_max);
        // It turns towards the step's end heading, by the short way.
        const double want = real::wrapAngle(placed.endHeading(i, j) - s.yaw);
        const double got = t.piece(0).yaw.profile.evaluate(t.piece(0).yaw.profile.duration())(0) - s.yaw;
        CHECK(got * want > 0.0);
      }
    }
  }
  CHECK_THROWS_WITH(bank.placeFrom(s, std::nan("")), Catch::Contains("fan_yaw"));
}
