// Local exploration (III.E): the Peacock bank placed at the current state, scored by the
// score matrix G_L = Λ ⊙ Γ (eq. 5); the chosen first step is flown with a cruise and a brake.
#include "explorer_impl.hpp"

#include <algorithm>
#include <limits>
#include <numeric>
#include "real/planning/trajectory_check.hpp"

namespace real {

/// The Peacock first step (i, j) placed at `s`, a cruise at its end velocity
/// (ExplorerOptions::cruise_after_step) and a brake to rest along its end direction, when
/// the whole of it is clear.
std::optional<Trajectory> Explorer::Impl::localTrajectory(const FlatState& s, const PlacedPeacockBank& placed,
                                          const EntryIndex& e) const {
  Trajectory t = placed.firstStepTrajectory(e.pitch, e.yaw, s.time);
  appendCruise(t);
  if (!appendBrake(t)) return std::nullopt;
  if (!isTrajectoryClear(map(), t, options.vehicle_radius)) return std::nullopt;
  return t;
}

/// Appends options.cruise_after_step [s] of straight flight at the end velocity of `t`, whose
/// end has no acceleration or jerk (a Peacock first step's), so p to jerk stay continuous. A
/// plan that comes that much after the step's end still starts from (v_max, a = 0, j = 0):
/// without it, a host late by one 0.05 s period planned from inside the brake, whose jerk
/// is ~16 m/s^3 by then, and the step re-solved from there peaked at 1.58 v_max.
void Explorer::Impl::appendCruise(Trajectory& t) const {
  if (!(options.cruise_after_step > 0.0)) return;
  const FlatState end = t.endState();
  PolynomialSegment<3>::Coefficients c = PolynomialSegment<3>::Coefficients::Zero();
  c.row(0) = end.p_W.transpose();
  c.row(1) = end.v_W.transpose();
  // The yaw goes on as the step left it: held where a leading profile (HeadingMode::Lead)
  // brought it to rest, which may be off the velocity; else along the velocity, where the
  // step's yaw ends either way.
  const bool hold = options.heading == HeadingMode::Lead &&
                    t.piece(t.pieceCount() - 1).yaw.mode == YawMode::Profile;
  t.append(PolynomialSegment<3>(c, options.cruise_after_step),
           !hold ? YawPlan::followVelocity(end.yaw)
                   : YawPlan::fromProfile(PolynomialSegment<1>::constant(Eigen::Matrix<double, 1, 1>(end.yaw),
                                                                         options.cruise_after_step)));
}

/// Appends a brake to rest (min-snap, straight along the current motion) within one
/// Peacock step length; false when no such stop exists.
bool Explorer::Impl::appendBrake(Trajectory& t) const {
  const FlatState end = t.endState();  // exactly what concatenate() compares the brake with
  if (isAtRest(end)) return true;
  const BrakingResult b = planBraking(end, options.peacock.trajectory_length, braking);
  if (b.status != BrakingStatus::Found) return false;
  t.concatenate(b.trajectory);
  return true;
}

/// A trajectory that brings the vehicle at `s` to rest, if it is clear.
std::optional<Trajectory> Explorer::Impl::brakeFrom(const FlatState& s) const {
  return clearBrake(map(), s, options.peacock.trajectory_length, options.vehicle_radius, 0.1, braking);
}

/// Local exploration (III.E). Falls through to global planning on a trigger.
/// The score matrix (III.E) of the bank placed at `s` against the F_new seen since the last
/// plan, with "is any F_map cell in the camera's view from `s`?" for the dead-end test.
LocalPlanResult Explorer::Impl::scoreLocal(const FlatState& s, const PlacedPeacockBank& placed) const {
  const Eigen::Isometry3d T_WC = cameraPose(s);
  const FrontierInViewQuery in_view = [&] {
    return perception.frontier().inFrustum(options.camera, T_WC, options.camera.max_range, false).any;
  };
  return local.plan(map(), placed, f_new_since_plan, in_view);
}

/// Flies the chosen entry of `lp`, or the best other one whose cruise and brake are clear too,
/// skipping first steps whose speed bound exceeds `max_speed` [m/s] (`too_fast` counts them).
std::optional<PlanResult> Explorer::Impl::flyBestEntry(const FlatState& s, const PlacedPeacockBank& placed,
                                       const LocalPlanResult& lp, Trigger why, double max_speed,
                                       int* too_fast) {
  if (lp.status != LocalPlanStatus::Found || !lp.chosen) return std::nullopt;
  std::vector<int> order(static_cast<std::size_t>(lp.G_L.size()));
  std::iota(order.begin(), order.end(), 0);
  const auto linear = [&](const EntryIndex& e) { return e.pitch * static_cast<int>(lp.G_L.cols()) + e.yaw; };
  const int first = linear(*lp.chosen);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    if (a == first || b == first) return a == first && b != first;
    return lp.G_L(a / lp.G_L.cols(), a % lp.G_L.cols()) > lp.G_L(b / lp.G_L.cols(), b % lp.G_L.cols());
  });
  for (int k : order) {
    const EntryIndex e{static_cast<int>(k / lp.G_L.cols()), static_cast<int>(k % lp.G_L.cols())};
    if (!(lp.G_L(e.pitch, e.yaw) > 0.0)) break;
    if (placed.firstStepPeakSpeed(e.pitch, e.yaw) > max_speed) {
      if (too_fast) ++*too_fast;
      continue;
    }
    if (auto t = localTrajectory(s, placed, e)) {
      turns_in_place = 0;
      approaches = 0;
      global_pending.reset();
      handOut(*t, ExplorerMode::Local, s.time + options.replan_fraction * placed.firstStepDuration(e.pitch, e.yaw));
      f_new_since_plan.clear();
      return result(PlanStatus::NewTrajectory, why);
    }
  }
  return std::nullopt;
}

PlanResult Explorer::Impl::planLocal(const FlatState& s, Trigger why) {
  const auto t0 = std::chrono::steady_clock::now();
  const PlacedPeacockBank placed = bank.placeFrom(s);
  const LocalPlanResult lp = scoreLocal(s, placed);
  diag.local_ms = detail::msSince(t0);
  // Only steps within the bank's speed bound. When every clear one exceeds it (a state the
  // host reports mid-brake, e.g. after a pose correction: a step re-solved from its jerk
  // peaked at 2.6 v_max on small_maze seed 3), brake and plan from rest, where every step is
  // bounded. Going global instead livelocked the abort scenario of test_explorer_abort.cpp
  // (every entry too fast, back to global, abort again). The best-scoring step is flown, as
  // before, only when no brake is clear either.
  int too_fast = 0;
  if (auto r = flyBestEntry(s, placed, lp, why, placed.speedLimit(), &too_fast)) return *r;
  if (too_fast > 0) {
    if (!isAtRest(s)) {
      if (auto b = brakeFrom(s)) {
        handOut(*b, ExplorerMode::Local);
        say("every clear first step exceeds " + detail::toString(placed.speedLimit()) +
            " m/s from this state: braking, then planning from rest");
        return result(PlanStatus::NewTrajectory, why);
      }
    }
    if (auto r = flyBestEntry(s, placed, lp, why, std::numeric_limits<double>::infinity())) return *r;
  }
  // No step clear at speed (or from rest, with slow_step_at_rest or in a round for given-up
  // clusters): a shorter, slower step of the slowing bank before the recovery moves and global
  // planning.
  const bool slowing = options.slow_step_ratio > 0.0;
  const bool slow_here = isAtRest(s) ? (slowing && options.slow_step_at_rest) || diag.given_up_rounds > 0 : slowing;
  if (slow_bank && slow_here &&
      (lp.status == LocalPlanStatus::Blocked || lp.status == LocalPlanStatus::CollisionAhead)) {
    const PlacedPeacockBank slow = slow_bank->placeFrom(s);
    const LocalPlanResult slow_lp = scoreLocal(s, slow);
    if (slow_lp.status == LocalPlanStatus::Found) {
      if (auto r = flyBestEntry(s, slow, slow_lp, why, slow.speedLimit(), nullptr)) {
        ++diag.slow_steps;
        say(std::string(isAtRest(s) ? "no clear step from rest (" : "no clear step at speed (") + toString(lp.status) +
            "): a slowing step");
        return *r;
      }
    }
  }
  if (log) {
    int counts[4] = {0, 0, 0, 0};
    for (EntryState e : lp.states) ++counts[static_cast<int>(e)];
    log("local plan at " + detail::toString(s.p_W) + " yaw " + detail::toString(s.yaw) + ": " +
        toString(lp.status) + ", entries yaw-rate " + std::to_string(counts[0]) + " first-blocked " +
        std::to_string(counts[1]) + " no-second " + std::to_string(counts[2]) + " clear " +
        std::to_string(counts[3]) + ", F_new " + std::to_string(f_new_since_plan.size()));
  }
  const Trigger trigger = lp.status == LocalPlanStatus::DeadEnd          ? Trigger::DeadEnd
                          : lp.status == LocalPlanStatus::Blocked        ? Trigger::Blocked
                                                                         : Trigger::CollisionAhead;
  const std::vector<Vec3> fresh = std::move(f_new_since_plan);
  f_new_since_plan.clear();
  if (auto r = tryEscape(s, trigger)) return *r;
  if (lp.status == LocalPlanStatus::Blocked && isAtRest(s) && options.recovery.approach_frontier &&
      approaches < options.recovery.approaches_before_turn) {
    if (auto r = approachFrontier(s, fresh, trigger)) return *r;
  }
  if (isAtRest(s) && turns_in_place < options.recovery.turns_before_global) {
    if (auto r = turnTowardsOpenSpace(s, trigger)) return *r;
  }
  turns_in_place = 0;
  approaches = 0;
  say(std::string("local exploration stopped: ") + toString(trigger));
  return planGlobal(s, trigger);
}
}  // namespace real
