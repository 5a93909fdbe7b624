#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <random>
#include <tuple>

#include <Eigen/Geometry>

#include <real/trajectory/braking.hpp>
#include <real/trajectory/min_snap_segment.hpp>
#include <real/trajectory/peacock_bank.hpp>

using real::BoundaryState;
using real::Vec3;

namespace {

// Angles as the options document them: `count` values evenly over [-spread, spread].
double gridAngle(int k, int count, double spread) {
  return count == 1 ? 0.0 : -spread + 2.0 * spread * k / (count - 1);
}
Vec3 dir(double pitch, double yaw) {
  return Vec3(std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw), std::sin(pitch));
}
BoundaryState<3> state(const Vec3& p, const Vec3& v) {
  BoundaryState<3> b = BoundaryState<3>::Zero();
  b.row(0) = p.transpose();
  b.row(1) = v.transpose();
  return b;
}
Eigen::Matrix3d rotZ(double yaw) {
  return Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix();
}

}  // namespace

TEST_CASE("Peacock bank geometry: ends at l_traj along the grid directions, mirror symmetric in yaw",
          "[traj][peacock]") {
  const real::PeacockOptions o;
  const real::PeacockBank bank(o);
  REQUIRE(bank.pitchCount() == o.pitch_samples);
  REQUIRE(bank.yawCount() == o.yaw_samples);
  const double l = o.trajectory_length;
  for (int i = 0; i < bank.pitchCount(); ++i) {
    for (int j = 0; j < bank.yawCount(); ++j) {
      const Vec3 d = dir(gridAngle(i, o.pitch_samples, o.pitch_spread), gridAngle(j, o.yaw_samples, o.yaw_spread));
      const auto& seg = bank.firstStep_B(i, j);
      // Its own duration: T, or longer for the speed bound (never shorter).
      const double T = seg.duration();
      CHECK(T >= o.stepDuration());
      // 1e-9 m: closed-form solve and evaluation at t = T, errors ~1e-14 observed.
      CHECK((seg.evaluate(T) - l * d).norm() < 1e-9);
      CHECK((bank.firstSamples_B(i, j).rightCols<1>() - l * d).norm() < 1e-9);
      CHECK((seg.evaluate(T, 1) - o.v_max * d).norm() < 1e-9);
      CHECK(seg.evaluate(0.0).norm() < 1e-12);
      CHECK((seg.evaluate(0.0, 1) - o.v_max * Vec3::UnitX()).norm() < 1e-12);
      CHECK(seg.evaluate(T, 2).norm() < 1e-9);
      // Mirror: yaw index j and Y-1-j are reflections through the x-z plane (y -> -y).
      const int jm = bank.yawCount() - 1 - j;
      const Eigen::Matrix3d flip = Eigen::Vector3d(1, -1, 1).asDiagonal();
      CHECK((bank.firstSamples_B(i, j) - flip * bank.firstSamples_B(i, jm)).cwiseAbs().maxCoeff() < 1e-12);
      for (int b = 0; b < bank.secondYawCount(); ++b) {
        const int bm = bank.secondYawCount() - 1 - b;
        CHECK((bank.secondSamples_B(i, j, b) - flip * bank.secondSamples_B(i, jm, bm)).cwiseAbs().maxCoeff() <
              1e-12);
        // Second step ends l_traj further along the end heading turned by psi_bar_b (eq. 4).
        const Vec3 d2 = dir(gridAngle(i, o.pitch_samples, o.pitch_spread),
                            gridAngle(j, o.yaw_samples, o.yaw_spread) +
                                gridAngle(b, o.second_yaw_samples, o.second_yaw_spread));
        CHECK((bank.secondSamples_B(i, j, b).rightCols<1>() - (l * d + l * d2)).norm() < 1e-9);
        CHECK((bank.secondSamples_B(i, j, b).leftCols<1>() - l * d).norm() < 1e-9);
      }
    }
  }
  // Samples: chords within maxGap <= sample_spacing, and the curve between two samples stays
  // within maxGap / 2 of one of them (checked 20x finer than the samples), which is what
  // makes balls of radius r + maxGap / 2 at the samples cover the tube of radius r.
  CHECK(bank.maxGap() <= o.sample_spacing);
  for (int i = 0; i < bank.pitchCount(); ++i) {
    for (int j = 0; j < bank.yawCount(); ++j) {
      const auto pts = bank.firstSamples_B(i, j);
      const int n = bank.firstSampleCount() - 1;
      const double T = bank.firstStep_B(i, j).duration();
      for (int k = 0; k < n; ++k) {
        CHECK((pts.col(k + 1) - pts.col(k)).norm() <= bank.maxGap());
        for (int f = 1; f < 20; ++f) {
          const Vec3 q = bank.firstStep_B(i, j).evaluate(T * (k + f / 20.0) / n);
          // 1e-4 m slack: the arc exceeds its chord by (kappa gap)^2 / 24 relative, < 1e-6 m here.
          CHECK(std::min((q - pts.col(k)).norm(), (q - pts.col(k + 1)).norm()) <= bank.maxGap() / 2 + 1e-4);
        }
      }
    }
  }
}

TEST_CASE("Peacock bank placed at a pose equals a re-solve there, and respects the yaw-rate limit",
          "[traj][peacock]") {
  const real::PeacockOptions o;
  const real::PeacockBank bank(o);
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(-10.0, 10.0), ang(-3.1, 3.1);
  const double l = o.trajectory_length, T = l / o.v_max;
  for (int trial = 0; trial < 5; ++trial) {
    const Vec3 p(u(rng), u(rng), u(rng));
    const double yaw = ang(rng);
    const Eigen::Matrix3d R = rotZ(yaw);
    const real::PlacedPeacockBank placed = bank.place(p, yaw);
    // The nominal start state (v_max along the heading, a = j = 0) through placeFrom re-solves.
    real::FlatState nominal;
    nominal.p_W = p;
    nominal.v_W = o.v_max * R.col(0);
    nominal.yaw = yaw;
    const real::PlacedPeacockBank resolved = bank.placeFrom(nominal);
    CHECK(resolved.firstStepYawMode() == real::YawMode::FollowVelocity);
    for (int i = 0; i < bank.pitchCount(); ++i) {
      for (int j = 0; j < bank.yawCount(); ++j) {
        const Vec3 d_W = R * dir(bank.pitch(i), bank.yaw(j));
        // The entry's own (speed-bounded) duration; the re-solve finds the same one (1e-12
        // relative: the root finding sees the same peaks up to rounding).
        const double Ti = placed.firstStepDuration(i, j);
        CHECK(resolved.firstStepDuration(i, j) == Approx(Ti).epsilon(1e-12));
        const auto direct = real::minSnapSegment<3>(state(p, o.v_max * R.col(0)), state(p + l * d_W, o.v_max * d_W), Ti);
        // 1e-9 relative: the rotated coefficients and the direct solve agree to rounding.
        CHECK((placed.firstStep_W(i, j).coefficients() - direct.coefficients()).norm() < 1e-9 * (1 + p.norm()));
        CHECK((resolved.firstStep_W(i, j).coefficients() - direct.coefficients()).norm() < 1e-9 * (1 + p.norm()));
        CHECK((placed.endPoint_W(i, j) - (p + l * d_W)).norm() < 1e-9);
        CHECK(placed.endHeading(i, j) == Approx(real::wrapAngle(yaw + bank.yaw(j))).margin(1e-9));
        const auto pts = placed.firstSamples_W(i, j);
        const int n = placed.firstSampleCount() - 1;
        for (int k = 0; k <= n; k += 7) CHECK((pts.col(k) - direct.evaluate(Ti * k / n)).norm() < 1e-9);
        // Second steps: placed samples equal the world re-solve from the first step's end.
        for (int b = 0; b < bank.secondYawCount(); b += 2) {
          const Vec3 d2_W = R * dir(bank.pitch(i), bank.yaw(j) + bank.secondYaw(b));
          const auto second = real::minSnapSegment<3>(state(p + l * d_W, o.v_max * d_W),
                                                      state(p + l * d_W + l * d2_W, o.v_max * d2_W), T);
          const Eigen::Matrix3Xd s = placed.secondSamples_W(i, j, b);
          const int m = placed.secondSampleCount() - 1;
          for (int k = 0; k <= m; k += 5) CHECK((s.col(k) - second.evaluate(T * k / m)).norm() < 1e-9);
        }
        // Flown first steps: yaw follows the velocity and |yaw rate| <= yaw_rate_max.
        const real::Trajectory traj = placed.firstStepTrajectory(i, j, 50.0);
        for (int k = 0; k <= 500; ++k) {
          const real::FlatState s = traj.sample(50.0 + Ti * k / 500);
          CHECK(std::abs(s.yaw_rate) <= o.yaw_rate_max);
          CHECK(s.yaw == Approx(std::atan2(s.v_W.y(), s.v_W.x())).margin(1e-12));
        }
      }
    }
  }
}

TEST_CASE("Peacock bank from hover re-solves to the same ends with a smooth yaw", "[traj][peacock]") {
  const real::PeacockOptions o;
  const real::PeacockBank bank(o);
  real::FlatState hover;
  hover.p_W = Vec3(1, 2, 1.5);
  hover.yaw = 0.7;
  hover.time = 3.0;
  const real::PlacedPeacockBank from = bank.placeFrom(hover);
  const real::PlacedPeacockBank nominal = bank.place(hover.p_W, hover.yaw);
  REQUIRE(from.firstStepYawMode() == real::YawMode::Profile);
  CHECK(from.maxGap() <= o.sample_spacing);
  for (int i = 0; i < bank.pitchCount(); ++i) {
    for (int j = 0; j < bank.yawCount(); ++j) {
      // From rest the duration doubles, T' = 2 l / (0 + v_max), and the speed rising from 0 to
      // v_max over twice the time never needs a stretch for the bound.
      CHECK(from.firstStepDuration(i, j) == Approx(2 * o.trajectory_length / o.v_max));
      CHECK(from.firstStepWithinSpeedBound(i, j));
      const real::Trajectory traj = from.firstStepTrajectory(i, j, hover.time);
      const real::FlatState s0 = traj.sample(hover.time), s1 = traj.sample(traj.endTime());
      CHECK((s0.p_W - hover.p_W).norm() < 1e-12);
      CHECK(s0.v_W.norm() < 1e-12);
      CHECK(s0.yaw == Approx(hover.yaw));
      CHECK((s1.p_W - nominal.endPoint_W(i, j)).norm() < 1e-9);
      CHECK((s1.v_W - nominal.firstStep_W(i, j).evaluate(nominal.firstStepDuration(i, j), 1)).norm() < 1e-9);
      CHECK(s1.yaw == Approx(nominal.endHeading(i, j)).margin(1e-9));
      for (int k = 0; k <= 200; ++k) {
        CHECK(std::abs(traj.sample(hover.time + traj.duration() * k / 200).yaw_rate) <= o.yaw_rate_max);
      }
    }
  }
}

TEST_CASE("Braking stops at rest ahead within the allowed distance", "[traj][braking]") {
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    real::FlatState s;
    s.p_W = Vec3(u(rng), u(rng), u(rng)) * 5;
    s.v_W = Vec3(u(rng), u(rng), u(rng)) * 1.5;
    s.a_W = Vec3(u(rng), u(rng), u(rng)) * 1.0;
    s.j_W = Vec3(u(rng), u(rng), u(rng)) * 1.0;
    s.yaw = u(rng) * 3;
    s.yaw_rate = u(rng) * 0.5;
    s.time = 10.0;
    const double max_distance = 1.0;
    const real::BrakingResult r = real::planBraking(s, max_distance);
    REQUIRE(r.status == real::BrakingStatus::Found);
    const real::FlatState a = r.trajectory.sample(s.time), b = r.trajectory.sample(r.trajectory.endTime());
    // Continuous with the start state, at rest at the end (1e-9: closed-form solve).
    CHECK((a.p_W - s.p_W).norm() < 1e-9);
    CHECK((a.v_W - s.v_W).norm() < 1e-9);
    CHECK((a.a_W - s.a_W).norm() < 1e-9);
    CHECK((a.j_W - s.j_W).norm() < 1e-9);
    CHECK(a.yaw_rate == Approx(s.yaw_rate).margin(1e-12));
    CHECK(b.v_W.norm() < 1e-9);
    CHECK(b.a_W.norm() < 1e-9);
    CHECK(b.yaw_rate == Approx(0).margin(1e-9));
    // Rest point straight ahead along v, and the whole stop within max_distance (dense check
    // at 1 ms; the samples are only checked by the planner).
    const Vec3 stop = b.p_W - s.p_W;
    CHECK(stop.norm() == Approx(r.stop_distance).margin(1e-9));
    CHECK(stop.cross(s.v_W).norm() < 1e-9);
    CHECK(stop.dot(s.v_W) >= 0);
    for (double t = s.time; t <= r.trajectory.endTime(); t += 1e-3) {
      CHECK((r.trajectory.sample(t).p_W - s.p_W).norm() <= max_distance + 1e-3);
    }
    CHECK(r.samples.max_gap <= 0.1);
  }
  real::FlatState fast;
  fast.v_W = Vec3(1.5, 0, 0);
  fast.a_W = Vec3(8, 0, 0);  // still accelerating hard: no stop within 1 cm
  CHECK(real::planBraking(fast, 0.01).status == real::BrakingStatus::TooFast);
}

TEST_CASE("Peacock and braking options and inputs are rejected by name", "[traj][peacock][braking]") {
  real::PeacockOptions o;
  CHECK_NOTHROW(o.validate());
  o.pitch_samples = 0;
  REQUIRE_THROWS_WITH(real::PeacockBank(o), "PeacockOptions.pitch_samples must be >= 1, got 0");
  o = {};
  o.v_max = std::nan("");
  REQUIRE_THROWS_WITH(o.validate(), Catch::Contains("PeacockOptions.v_max must be > 0, got nan"));
  o = {};
  o.yaw_spread = 1.0;
  REQUIRE_THROWS_WITH(o.validate(), Catch::Contains("PeacockOptions.yaw_spread must be <= 0.785398"));
  o = {};
  o.yaw_spread = 0.6;  // inside the FoV but the heading would turn at ~1.9 rad/s
  REQUIRE_THROWS_WITH(o.validate(), Catch::Contains("above yaw_rate_max 1 rad/s"));
  o.yaw_rate_max = 2.5;
  CHECK_NOTHROW(o.validate());
  o = {};
  o.max_speed_ratio = 1.0;
  REQUIRE_THROWS_WITH(real::PeacockBank(o), "PeacockOptions.max_speed_ratio must be > 1 and finite (the ends fly at v_max), got 1");
  o = {};
  o.max_duration_stretch = 0.9;
  REQUIRE_THROWS_WITH(o.validate(), "PeacockOptions.max_duration_stretch must be >= 1 and finite, got 0.9");
  o = {};
  o.sample_spacing = 0.5;
  REQUIRE_THROWS_WITH(o.validate(), Catch::Contains("PeacockOptions.sample_spacing must be <= 0.3"));

  const real::PeacockBank bank;
  real::FlatState bad;
  bad.a_W.z() = std::numeric_limits<double>::infinity();
  REQUIRE_THROWS_WITH(bank.placeFrom(bad), Catch::Contains("placeFrom start.a_W must be finite"));
  REQUIRE_THROWS_WITH(bank.place(Vec3(0, std::nan(""), 0), 0.0), Catch::Contains("place p_W must be finite"));
  REQUIRE_THROWS_WITH(bank.place(Vec3::Zero(), std::nan("")), "PeacockBank::place yaw must be finite, got nan");
  REQUIRE_THROWS_WITH(real::planBraking(bad, 1.0), Catch::Contains("planBraking start.a_W must be finite"));
  REQUIRE_THROWS_WITH(real::planBraking(real::FlatState{}, -1.0),
                      Catch::Contains("planBraking max_distance must be >= 0, got -1"));
  real::BrakingOptions bo;
  bo.deceleration = 0;
  REQUIRE_THROWS_WITH(real::planBraking(real::FlatState{}, 1.0, bo),
                      Catch::Contains("BrakingOptions.deceleration must be > 0, got 0"));
}

TEST_CASE("Peacock bank with arc end headings: end point on the chord, end velocity at twice its yaw",
          "[traj][peacock]") {
  real::PeacockOptions o;
  o.end_yaw_ratio = 2.0;
  o.yaw_spread = 0.45;  // heading turns 0.9 rad; validate() accepts it only if the rate keeps 1 rad/s
  const real::PeacockBank bank(o);
  const double l = o.trajectory_length;
  double peak_rate = 0.0;
  for (int i = 0; i < bank.pitchCount(); ++i) {
    const double theta = gridAngle(i, o.pitch_samples, o.pitch_spread);
    for (int j = 0; j < bank.yawCount(); ++j) {
      const double psi = gridAngle(j, o.yaw_samples, o.yaw_spread);
      const auto& seg = bank.firstStep_B(i, j);
      const double T = seg.duration();
      // 1e-9: closed-form solve evaluated at t = T (errors ~1e-14 observed).
      CHECK((seg.evaluate(T) - l * dir(theta, psi)).norm() < 1e-9);
      CHECK((seg.evaluate(T, 1) - o.v_max * dir(theta, 2.0 * psi)).norm() < 1e-9);
      CHECK((seg.evaluate(0.0, 1) - o.v_max * Vec3::UnitX()).norm() < 1e-12);
      for (int b = 0; b < bank.secondYawCount(); ++b) {
        const double psi_bar = gridAngle(b, o.second_yaw_samples, o.second_yaw_spread);
        const auto& second = bank.secondStep_B(i, j, b);
        CHECK((second.evaluate(0.0) - l * dir(theta, psi)).norm() < 1e-9);
        CHECK((second.evaluate(second.duration()) - (l * dir(theta, psi) + l * dir(theta, 2.0 * psi + psi_bar))).norm() <
              1e-9);
        CHECK((second.evaluate(second.duration(), 1) - o.v_max * dir(theta, 2.0 * psi + 2.0 * psi_bar)).norm() < 1e-9);
      }
      // Velocity-heading rate on 4001 instants (10x validate()'s grid).
      for (int k = 0; k <= 4000; ++k) {
        const Vec3 v = seg.evaluate(T * k / 4000.0, 1), a = seg.evaluate(T * k / 4000.0, 2);
        peak_rate = std::max(peak_rate, std::abs(v.x() * a.y() - v.y() * a.x()) / v.head<2>().squaredNorm());
      }
    }
  }
  // validate() samples 400 instants; between them the smooth rate can rise by far less than 1 %.
  CHECK(peak_rate <= 1.01 * o.yaw_rate_max);
  // placeFrom re-solves to the same end states: from a cruise state at yaw 0.7 the end
  // velocity points at 0.7 + 2 psi_j.
  real::FlatState s;
  s.p_W = Vec3(1, 2, 1.5);
  s.v_W = o.v_max * dir(0.0, 0.7);
  s.yaw = 0.7;
  const auto placed = bank.placeFrom(s);
  for (int j = 0; j < bank.yawCount(); ++j) {
    const double psi = gridAngle(j, o.yaw_samples, o.yaw_spread);
    const int i = bank.pitchCount() / 2;  // level
    const auto& seg = placed.firstStep_W(i, j);
    CHECK((seg.evaluate(seg.duration()) - (s.p_W + l * dir(0.0, 0.7 + psi))).norm() < 1e-9);
    CHECK(std::abs(placed.endHeading(i, j) - (0.7 + 2.0 * psi)) < 1e-9);
  }
}

TEST_CASE("Peacock options: end_yaw_ratio outside [1, 2] is rejected", "[traj][peacock]") {
  real::PeacockOptions o;
  o.end_yaw_ratio = 0.5;
  REQUIRE_THROWS_WITH(real::PeacockBank(o), Catch::Contains("PeacockOptions.end_yaw_ratio") && Catch::Contains("0.5"));
  o.end_yaw_ratio = std::numeric_limits<double>::quiet_NaN();
  REQUIRE_THROWS_WITH(o.validate(), Catch::Contains("PeacockOptions.end_yaw_ratio"));
  o.end_yaw_ratio = 2.5;
  REQUIRE_THROWS_WITH(o.validate(), Catch::Contains("PeacockOptions.end_yaw_ratio"));
}

TEST_CASE("Peacock bank built from half its yaw fan equals solving every entry, odd and even fans",
          "[traj][peacock]") {
  // The bank solves the columns j <= Y-1-j and mirrors the rest (y -> -y). Every entry, mirrored
  // or not, must be the minimum-snap step of eq. 4 to its own grid direction: checked against
  // an independent closed-form solve over the entry's duration, for odd and even counts and a
  // non-chord end heading (end_yaw_ratio 1.5 turns the end velocity off the chord).
  for (const auto& [yaws, second_yaws, ratio] : {std::tuple{7, 5, 1.0}, std::tuple{6, 4, 1.5}, std::tuple{1, 2, 1.0}}) {
    real::PeacockOptions o;
    o.yaw_samples = yaws;
    o.second_yaw_samples = second_yaws;
    o.end_yaw_ratio = ratio;
    o.yaw_spread = 0.2;  // keeps the 1.5 end heading within yaw_rate_max
    const real::PeacockBank bank(o);
    const double l = o.trajectory_length;
    const BoundaryState<3> start = state(Vec3::Zero(), o.v_max * Vec3::UnitX());
    for (int i = 0; i < bank.pitchCount(); ++i) {
      const double theta = gridAngle(i, o.pitch_samples, o.pitch_spread);
      for (int j = 0; j < bank.yawCount(); ++j) {
        const double psi = gridAngle(j, o.yaw_samples, o.yaw_spread);
        const BoundaryState<3> end = state(l * dir(theta, psi), o.v_max * dir(theta, ratio * psi));
        const auto& seg = bank.firstStep_B(i, j);
        const auto ref = real::minSnapSegment<3>(start, end, seg.duration());
        // 1e-12 relative: the same closed form, the grid angles differ in the last digit.
        CHECK((seg.coefficients() - ref.coefficients()).norm() <= 1e-12 * ref.coefficients().norm());
        // Mirror partners share the duration and the speed bound (the stretch is per entry).
        const int jm = bank.yawCount() - 1 - j;
        CHECK(bank.firstStep_B(i, jm).duration() == seg.duration());
        CHECK(bank.firstStepPeakSpeed(i, jm) == bank.firstStepPeakSpeed(i, j));
        CHECK(bank.firstSamples_B(i, j).cols() == bank.firstSampleCount());
        for (int k = 0; k < bank.firstSampleCount(); ++k) {
          const double t = seg.duration() * k / (bank.firstSampleCount() - 1);
          CHECK((bank.firstSamples_B(i, j).col(k) - ref.evaluate(t)).norm() <= 1e-12 * l);
        }
        for (int b = 0; b < bank.secondYawCount(); ++b) {
          const double psi_bar = gridAngle(b, o.second_yaw_samples, o.second_yaw_spread);
          const double h = ratio * psi;
          const BoundaryState<3> end2 =
              state(l * dir(theta, psi) + l * dir(theta, h + psi_bar), o.v_max * dir(theta, h + ratio * psi_bar));
          const auto ref2 = real::minSnapSegment<3>(end, end2, o.stepDuration());
          const auto& second = bank.secondStep_B(i, j, b);
          CHECK(second.duration() == o.stepDuration());
          CHECK((second.coefficients() - ref2.coefficients()).norm() <= 1e-12 * ref2.coefficients().norm());
        }
      }
    }
    CHECK(bank.maxGap() <= o.sample_spacing);
  }
}
