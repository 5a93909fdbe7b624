// Flying a graph path (global, loop-closing, return home): the abort test of III.F, the
// re-check of the rest of the path, arrival; and the pose graph fed with the flown path (III.C).
#include "explorer_impl.hpp"

#include "real/planning/trajectory_check.hpp"

namespace real {

/// Whether p_W lies within 90 degrees (horizontally) of where the current flight goes: the
/// direction from s to the flight's first point one Peacock step length ahead (its end when
/// less is left). True when that point is within 1 cm (no direction to compare with).
bool Explorer::Impl::alongFlight(const FlatState& s, const Vec3& p_W) const {
  const double end = trajectory.endTime();
  Vec3 ahead_W = trajectory.sample(end).p_W;
  for (double t = std::max(s.time, trajectory.startTime()); t < end; t += 0.1) {
    const Vec3 q_W = trajectory.sample(t).p_W;
    if ((q_W - s.p_W).norm() >= options.peacock.trajectory_length) {
      ahead_W = q_W;
      break;
    }
  }
  const Eigen::Vector2d flight = (ahead_W - s.p_W).head<2>();
  if (flight.norm() < 0.01) return true;
  return flight.dot((p_W - s.p_W).head<2>()) >= 0.0;
}

/// During a global / loop-closing / home flight: abort test, re-check, arrival.
PlanResult Explorer::Impl::planFlight(const FlatState& s) {
  const bool arrived = s.time >= trajectory.endTime() - 1e-9;
  if (arrived) {
    PlanResult r;
    if (mode == ExplorerMode::ReturnHome) {
      mode = ExplorerMode::Finished;
      next_plan_time = std::numeric_limits<double>::infinity();
      say("home reached");
      r = result(PlanStatus::Finished, Trigger::GoalReached);
    } else {
      if (mode == ExplorerMode::Global && target_cluster_W) visit(*target_cluster_W);
      target_cluster_W.reset();  // served: the next global plan commits afresh
      mode = ExplorerMode::Local;
      // The local planner reports its own trigger when it finds no step from the goal.
      r = planLocal(s, Trigger::GoalReached);
    }
    r.goal_reached = true;
    return r;
  }
  // Abort test of III.F: new frontier in view (F_new comes from the camera, so it is in
  // the field of view by construction), or the rest of the path is no longer clear.
  if (mode == ExplorerMode::Global && static_cast<int>(f_new_since_plan.size()) >= options.abort_new_frontier) {
    // From a state mid-manoeuvre (braking hard to reverse, say) a first step re-solved for it
    // can peak at several times v_max (1.9 and 4.0 v_max measured on small_maze seed 2).
    // Only a step within the bank's speed bound (PlacedPeacockBank::speedLimit(): it never
    // speeds up past max_speed_ratio v_max or the flight's own speed) is flown; otherwise the
    // global flight, checked and within speed_factor v_max, goes on, and the abort is tried
    // again at the next check. Without any clear entry the local planner's fallbacks run as
    // before (escape, turn, new global plan).
    //
    // Extension for tunnel networks (ExplorerOptions::abort_back_min_cells, off by default):
    // a step that leads back, away from where the flight is heading, aborts it only when it
    // leads to at least that many new cells. New frontier seen in the turn before departure
    // or while braking is often a sliver behind the flight, and the step towards it undid
    // the flight: in the mine's 3 m drifts REAL flew the entrance drift back and forth
    // instead of turning into the side drifts (docs/architecture.md, "Abort of a global
    // flight").
    const PlacedPeacockBank placed = bank.placeFrom(s);
    const LocalPlanResult lp = scoreLocal(s, placed);
    const bool sliver_behind = options.abort_back_min_cells > 0 && lp.chosen &&
                               lp.frontier_cells(lp.chosen->pitch, lp.chosen->yaw) < options.abort_back_min_cells &&
                               !alongFlight(s, placed.endPoint_W(lp.chosen->pitch, lp.chosen->yaw));
    if (sliver_behind) {
      if (log) log("abort skipped: the best local step leads away from the global flight towards " +
                   std::to_string(lp.frontier_cells(lp.chosen->pitch, lp.chosen->yaw)) + " new cells");
    } else {
      int too_fast = 0;
      const double limit = placed.speedLimit();
      if (auto r = flyBestEntry(s, placed, lp, Trigger::NewFrontier, limit, &too_fast)) return *r;
      if (too_fast == 0) return planLocal(s, Trigger::NewFrontier);
      if (log) log("abort skipped: " + std::to_string(too_fast) + " clear first steps exceed " + detail::toString(limit) + " m/s from this state");
    }
  }
  if (!restClear(s.time)) {
    say("remaining path no longer clear");
    return planGlobal(s, Trigger::PathBlocked);
  }
  f_new_since_plan.clear();
  next_plan_time = std::min(trajectory.endTime(), s.time + options.global_check_period);
  return result(PlanStatus::Unchanged, Trigger::None);
}

/// Feeds the pose graph (III.C, nodes at regular intervals of travel) the path flown since the
/// last plan, not only the positions at plan time. Plans come one Peacock step (l_traj, 2.5 m
/// by default) apart, and nodes that far apart on a curve round a wall end are joined by a
/// chord that cuts the corner: the graph then lost the very route the vehicle had flown
/// (small_maze seed 1 ended "complete" with 22 clusters behind such a gap). The flown
/// trajectory was checked clear when it was planned, so its samples are valid node positions.
/// Only while on track: otherwise the trajectory is not where the vehicle went.
std::optional<std::size_t> Explorer::Impl::observeFlown(const FlatState& s, bool on_track, double since) {
  std::optional<std::size_t> node;
  if (on_track && !trajectory.empty()) {
    // A quarter of the node spacing per sample at up to 1.1 v_max (a margin over the flights'
    // bounds: 1.02 v_max, or |v| + 0.01 m/s from a faster start) keeps every node within
    // 0.28 node spacings of where observing the continuous path would put it.
    const double step = 0.25 * options.graph.node_spacing / options.v_max;
    for (double t = std::max(since, trajectory.startTime()) + step; t < s.time - 1e-9; t += step) {
      if (const auto k = graph.observe(map(), trajectory.sample(t))) node = k;
    }
  }
  if (const auto k = graph.observe(map(), s)) node = k;
  return node;
}
}  // namespace real
