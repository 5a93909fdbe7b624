// The Peacock speed bound (issue 7): every first step the bank hands out keeps
// |v| <= max_speed_ratio v_max, checked against dense sampling (independent of the bound the
// bank computes), for the nominal bank and the start states the Explorer meets.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include <real/trajectory/peacock_bank.hpp>

using real::FlatState;
using real::Vec3;

namespace {

/// Largest |v| over 4001 uniform instants of the segment.
double denseMaxSpeed(const real::PolynomialSegment<3>& seg) {
  double peak = 0.0;
  for (int k = 0; k <= 4000; ++k) peak = std::max(peak, seg.evaluate(seg.duration() * k / 4000.0, 1).norm());
  return peak;
}

FlatState moving(const Vec3& p, const Vec3& v, const Vec3& a, const Vec3& j) {
  FlatState s;
  s.p_W = p;
  s.v_W = v;
  s.a_W = a;
  s.j_W = j;
  s.yaw = std::atan2(v.y(), v.x());
  return s;
}

/// The state at local time t of a segment, yaw along its velocity.
FlatState along(const real::PolynomialSegment<3>& seg, double t) {
  return moving(seg.evaluate(t), seg.evaluate(t, 1), seg.evaluate(t, 2), seg.evaluate(t, 3));
}

/// Start states the Explorer plans from: rest, part speed, v_max along and across the
/// heading, and the end and middle of every nominal first step (replan_fraction 1 and 0.5).
std::vector<std::pair<std::string, FlatState>> startStates(const real::PeacockBank& bank) {
  const double v = bank.options().v_max;
  const auto dir = real::PeacockBank::direction;
  std::vector<std::pair<std::string, FlatState>> out;
  FlatState hover;
  hover.yaw = 0.4;
  out.emplace_back("hover", hover);
  out.emplace_back("half speed", moving(Vec3::Zero(), 0.5 * v * Vec3::UnitX(), Vec3::Zero(), Vec3::Zero()));
  out.emplace_back("v_max pitched 0.3 and yawed 0.3 off the heading",
                   [&] {
                     FlatState s = moving(Vec3::Zero(), v * dir(0.3, 0.3), Vec3::Zero(), Vec3::Zero());
                     s.yaw = 0.0;
                     return s;
                   }());
  for (int i = 0; i < bank.pitchCount(); ++i) {
    for (int j = 0; j < bank.yawCount(); ++j) {
      const auto& seg = bank.firstStep_B(i, j);
      const std::string name = " of first step (" + std::to_string(i) + ", " + std::to_string(j) + ")";
      out.emplace_back("end" + name, along(seg, seg.duration()));
      out.emplace_back("middle" + name, along(seg, 0.5 * seg.duration()));
    }
  }
  return out;
}

}  // namespace

TEST_CASE("Every Peacock first step keeps within max_speed_ratio v_max, by dense sampling",
          "[traj][peacock]") {
  real::PeacockOptions o;
  const real::PeacockBank bank(o);
  const double limit = o.max_speed_ratio * o.v_max;
  // The bank's bound is rigorous: dense samples never exceed it (1e-12 m/s: rounding), and it
  // is tight to its slack J dt^2 / 8 plus the dense grid's own miss (< 1e-4 m/s at 4001
  // instants): 7.2e-3 m/s measured (peacock_bank.cpp), 1e-2 allowed.
  const auto checkStep = [&](const real::PolynomialSegment<3>& seg, double bound, double step_limit) {
    const double dense = denseMaxSpeed(seg);
    CHECK(dense <= step_limit);
    CHECK(dense <= bound + 1e-12);
    CHECK(bound <= dense + 1e-2);
  };
  for (int i = 0; i < bank.pitchCount(); ++i) {
    for (int j = 0; j < bank.yawCount(); ++j) {
      INFO("nominal first step (" << i << ", " << j << ")");
      checkStep(bank.firstStep_B(i, j), bank.firstStepPeakSpeed(i, j), limit);
      // Still v_max at both ends: the paper's boundary states are kept, only T grows.
      const auto& seg = bank.firstStep_B(i, j);
      CHECK((seg.evaluate(0.0, 1) - o.v_max * Vec3::UnitX()).norm() < 1e-9);
      CHECK(seg.evaluate(seg.duration(), 1).norm() == Approx(o.v_max).epsilon(1e-12));
    }
  }
  // The straight step is exactly linear at v_max: it keeps T, no stretch (no root finding).
  CHECK(bank.firstStep_B(o.pitch_samples / 2, o.yaw_samples / 2).duration() == o.stepDuration());

  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-5.0, 5.0), ang(-3.1, 3.1);
  for (const auto& [name, body_state] : startStates(bank)) {
    // Placed at a random pose: rotate the body-frame state about z and move it.
    const double yaw = ang(rng);
    const Eigen::Matrix3d R = Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix();
    FlatState s = body_state;
    s.p_W = R * s.p_W + Vec3(u(rng), u(rng), u(rng));
    s.v_W = R * s.v_W;
    s.a_W = R * s.a_W;
    s.j_W = R * s.j_W;
    s.yaw = real::wrapAngle(s.yaw + yaw);
    const real::PlacedPeacockBank placed = bank.placeFrom(s);
    // max_speed_ratio v_max, or 0.01 m/s above a start that is already that fast (mid-step of
    // a bounded step): these starts never raise the bound by more than that.
    CHECK(placed.speedLimit() == Approx(o.speedLimitFrom(s.v_W.norm())));
    CHECK(placed.speedLimit() <= limit + 0.01);
    for (int i = 0; i < bank.pitchCount(); ++i) {
      for (int j = 0; j < bank.yawCount(); ++j) {
        INFO("start " << name << ", first step (" << i << ", " << j << ")");
        // Every entry of these starts can be bounded within the default 1.5 stretch.
        CHECK(placed.firstStepWithinSpeedBound(i, j));
        checkStep(placed.firstStep_W(i, j), placed.firstStepPeakSpeed(i, j), placed.speedLimit());
      }
    }
  }
}

TEST_CASE("Without the stretch the bent Peacock steps overshoot v_max and are marked", "[traj][peacock]") {
  // The former bank (every first step over T = l_traj / v_max): the corner entries peak at
  // 1.09 v_max, so the check above is not vacuous; the bank flags them instead of hiding it.
  real::PeacockOptions o;
  o.max_duration_stretch = 1.0;
  const real::PeacockBank bank(o);
  const double limit = o.max_speed_ratio * o.v_max;
  int flagged = 0;
  for (int i = 0; i < bank.pitchCount(); ++i) {
    for (int j = 0; j < bank.yawCount(); ++j) {
      const auto& seg = bank.firstStep_B(i, j);
      CHECK(seg.duration() == o.stepDuration());
      const bool over = denseMaxSpeed(seg) > limit;
      // An overshoot is never let through (the bound may also mark a step just below it).
      if (over) CHECK_FALSE(bank.place(Vec3::Zero(), 0.0).firstStepWithinSpeedBound(i, j));
      flagged += over ? 1 : 0;
    }
  }
  CHECK(denseMaxSpeed(bank.firstStep_B(0, 0)) > 1.08 * o.v_max);  // measured 1.0915
  CHECK(flagged > 0);

  // A start faster than the bound (a graph flight at up to speed_factor v_max): the bound is
  // 0.01 m/s above its own speed, and no step exceeds it (dense check).
  real::PeacockOptions on;
  on.max_duration_stretch = 1.5;
  const real::PeacockBank stretched(on);
  FlatState fast;
  fast.v_W = Vec3(1.1 * o.v_max, 0.0, 0.0);
  const real::PlacedPeacockBank from_fast = stretched.placeFrom(fast);
  const double fast_limit = 1.1 * o.v_max + 0.01;
  CHECK(from_fast.speedLimit() == Approx(fast_limit));
  for (int i = 0; i < stretched.pitchCount(); ++i) {
    for (int j = 0; j < stretched.yawCount(); ++j) {
      CHECK(from_fast.firstStepWithinSpeedBound(i, j));
      CHECK(denseMaxSpeed(from_fast.firstStep_W(i, j)) <= fast_limit);
    }
  }
  // A start still accelerating hard along its velocity speeds up whatever the duration: no
  // stretch can bound it, so every entry is marked.
  FlatState pushing;
  pushing.v_W = Vec3(o.v_max, 0.0, 0.0);
  pushing.a_W = Vec3(8.0, 0.0, 0.0);
  const real::PlacedPeacockBank from_pushing = stretched.placeFrom(pushing);
  for (int i = 0; i < stretched.pitchCount(); ++i) {
    for (int j = 0; j < stretched.yawCount(); ++j) {
      CHECK_FALSE(from_pushing.firstStepWithinSpeedBound(i, j));
      CHECK(denseMaxSpeed(from_pushing.firstStep_W(i, j)) > limit);
    }
  }
}
