// REAL's flowchart (Fig. 2): local exploration -> (dead end / revisit / collision) -> global
// exploration -> back to local as soon as new frontier appears; loop-closing when a candidate
// is selected (III.G); finished when no reachable frontier is left. This file holds the mode
// dispatch; explorer_impl.hpp lists where each part lives.
//
// | mode        | plan() at a replanning point                   | leaves it when                     |
// |-------------|------------------------------------------------|------------------------------------|
// | Startup     | nothing (the turn in place goes on)            | the turn ends: Local               |
// | Local       | loop-closing check at a new node, else a new    | no step (trigger): the recovery    |
// |             | Peacock step (planLocal)                       | moves or Global; a loop candidate  |
// | Global      | abort test and re-check (planFlight)           | new frontier: Local; arrival:      |
// | LoopClosing | re-check (planFlight)                          | Local; blocked: a new global plan  |
// | ReturnHome  | re-check (planFlight)                          | arrival: Finished                  |
// | Finished    | nothing                                        | never                              |
//
// In every mode a host state off the trajectory (an estimator correction) drops it: Local.
#include "explorer_impl.hpp"

#include <cmath>

#include "real/planning/trajectory_check.hpp"

namespace real {

const char* toString(ExplorerMode mode) {
  switch (mode) {
    case ExplorerMode::Startup: return "startup";
    case ExplorerMode::Local: return "local";
    case ExplorerMode::Global: return "global";
    case ExplorerMode::LoopClosing: return "loop-closing";
    case ExplorerMode::ReturnHome: return "return-home";
    case ExplorerMode::Finished: return "finished";
  }
  return "unknown";
}

const char* toString(PlanStatus status) {
  switch (status) {
    case PlanStatus::NewTrajectory: return "new-trajectory";
    case PlanStatus::Unchanged: return "unchanged";
    case PlanStatus::Finished: return "finished";
  }
  return "unknown";
}

const char* toString(Trigger trigger) {
  switch (trigger) {
    case Trigger::None: return "none";
    case Trigger::DeadEnd: return "dead-end";
    case Trigger::CollisionAhead: return "collision-ahead";
    case Trigger::Blocked: return "blocked";
    case Trigger::NewFrontier: return "new-frontier";
    case Trigger::PathBlocked: return "path-blocked";
    case Trigger::LoopCandidate: return "loop-candidate";
    case Trigger::GoalReached: return "goal-reached";
    case Trigger::NoReachableFrontier: return "no-reachable-frontier";
    case Trigger::Discontinuity: return "discontinuity";
  }
  return "unknown";
}

Explorer::Impl::Impl(const ExplorerOptions& o)
    : options((o.validate(), o.resolved())),
      perception(options),
      bank(options.peacock),
      local(options.local),
      graph(options.graph),
      loop(options.loop) {
  braking.sample_spacing = options.peacock.sample_spacing;
  if (options.slow_step_ratio > 0.0 || options.recovery.given_up_rounds > 0) {
    const double ratio = options.slow_step_ratio > 0.0 ? options.slow_step_ratio : 0.5;
    PeacockOptions slow = options.peacock;
    slow.v_max *= ratio;
    slow.trajectory_length *= ratio;
    slow_bank.emplace(slow);
  }
}

void Explorer::Impl::say(const std::string& s) {
  diag.last_reason = s;
  if (log) log(s);
}

void Explorer::Impl::handOut(Trajectory t, ExplorerMode m, std::optional<double> due) {
  held_turn = 0.0;  // holdAndRetry adds its own turn back
  trajectory = std::move(t);
  mode = m;
  next_plan_time = due ? *due : trajectory.endTime();
}

PlanResult Explorer::Impl::finish(const FlatState& s, Trigger why, const std::string& reason) {
  mode = ExplorerMode::Finished;
  trajectory = Trajectory::hover(s.p_W, s.yaw, s.time);
  next_plan_time = std::numeric_limits<double>::infinity();
  say(reason);
  if (log) {
    log("cells that entered F_map: " + std::to_string(diag.frontier_discovered) + " from unknown, " +
        std::to_string(diag.frontier_reentered) + " from known space");
  }
  return result(PlanStatus::Finished, why);
}

PlanResult Explorer::Impl::result(PlanStatus status, Trigger trigger) {
  PlanResult r;
  r.status = status;
  r.mode = mode;
  r.trigger = trigger;
  r.next_plan_time = next_plan_time;
  if (trigger != Trigger::None) diag.last_trigger = trigger;
  return r;
}

bool Explorer::Impl::restClear(double t) const {
  return isTrajectoryClear(map(), trajectory.from(t), options.vehicle_radius);
}

Eigen::Isometry3d Explorer::Impl::bodyPose(const FlatState& s) {
  Eigen::Isometry3d T_WB = Eigen::Isometry3d::Identity();
  T_WB.linear() = Eigen::AngleAxisd(s.yaw, Vec3::UnitZ()).toRotationMatrix();
  T_WB.translation() = s.p_W;
  return T_WB;
}

Eigen::Isometry3d Explorer::Impl::cameraPose(const FlatState& s) const { return bodyPose(s) * options.T_BC; }

void Explorer::Impl::requireTime(double time, double last, const char* what) const {
  detail::requireFinite(time, std::string(what) + " time");
  detail::require(time >= last, std::string(what) + " time must not go backwards, got " + detail::toString(time) +
                                    " after " + detail::toString(last));
}

void Explorer::Impl::requireWithinLimits(const FlatState& s) const {
  const StateLimitOptions& l = options.state_limits;
  const auto require = [](double value, double limit, const char* field, const std::string& bound) {
    if (!(value <= limit)) {
      throw UnplannableState(std::string("Explorer.plan state.") + field + " has magnitude " + detail::toString(value) +
                             ", beyond ExplorerOptions.state_limits." + bound);
    }
  };
  const double v_limit = l.speed_ratio * options.v_max;
  require(s.v_W.stableNorm(), v_limit, "v_W",
          "speed_ratio " + detail::toString(l.speed_ratio) + " x v_max " + detail::toString(options.v_max) +
              " = " + detail::toString(v_limit) + " m/s");
  const double yaw_rate_limit = l.yaw_rate_ratio * options.yaw_rate_max;
  require(std::abs(s.yaw_rate), yaw_rate_limit, "yaw_rate",
          "yaw_rate_ratio " + detail::toString(l.yaw_rate_ratio) + " x yaw_rate_max " +
              detail::toString(options.yaw_rate_max) + " = " + detail::toString(yaw_rate_limit) + " rad/s");
  require(s.a_W.stableNorm(), l.max_acceleration, "a_W", "max_acceleration " + detail::toString(l.max_acceleration) + " m/s^2");
  require(s.j_W.stableNorm(), l.max_jerk, "j_W", "max_jerk " + detail::toString(l.max_jerk) + " m/s^3");
}

void Explorer::Impl::requirePlannablePosition(const FlatState& s) const {
  const std::string what = "Explorer.plan state.p_W " + detail::toString(s.p_W);
  if (!map().bounds().contains(s.p_W)) throw UnplannableState(what + " is outside the exploration volume");
  if (!started) return;  // the start's own test comes after the take-off ball is declared free
  const Occupancy here = map().occupancy(map().voxelOf(s.p_W));
  if (here != Occupancy::Free) {
    throw UnplannableState(what + " is in a voxel the map holds " + toString(here) +
                           ": no trajectory from there keeps vehicle_radius clear");
  }
}

void Explorer::Impl::perceived(const detail::PerceptionUpdate& update, double time) {
  f_new_since_plan.insert(f_new_since_plan.end(), update.F_new_W.begin(), update.F_new_W.end());
  changed_since_plan.insert(changed_since_plan.end(), update.changed.begin(), update.changed.end());
  diag.frontier_discovered += update.discovered;
  diag.frontier_reentered += update.reentered;
  diag.integrate_ms = update.map_ms;
  diag.frontier_ms = update.frontier_ms;
  diag.frontier_cells = perception.frontier().size();
  diag.dormant_cells = perception.frontier().dormantCount();
  diag.clusters = perception.clusters().clusters().size();
  ++diag.frames;
  last_integrate_time = time;
  if (update.put_to_sleep > 0 && log) {
    log(std::to_string(update.put_to_sleep) + " frontier cells put to sleep near " + detail::toString(update.sleep_near_W) +
        " (" + std::to_string(perception.frontier().dormantCount()) + " asleep)");
  }
}

PlanResult Explorer::Impl::startup(const FlatState& s) {
  started = true;
  if (log && options.peacock.trajectory_length < options.trajectory_length) {
    log("Peacock steps of " + detail::toString(options.peacock.trajectory_length) + " m, not trajectory_length " +
        detail::toString(options.trajectory_length) + " m: two steps and the vehicle radius must fit the camera range of " +
        detail::toString(options.camera.max_range) + " m");
  }
  const double r0 = options.startup.free_radius.value_or(2.0 * options.vehicle_radius);
  if (r0 > 0.0) {
    const detail::PerceptionUpdate declared = perception.declareFree(s.p_W, r0, bodyPose(s), s.time);
    f_new_since_plan.insert(f_new_since_plan.end(), declared.F_new_W.begin(), declared.F_new_W.end());
  }
  detail::require(map().isSphereFree(s.p_W, options.vehicle_radius),
                  "Explorer start " + detail::toString(s.p_W) + " is inside an obstacle or outside the exploration volume");
  graph.addNode(map(), s.p_W, s.yaw, s.time);
  if (options.startup.spin_angle > 0.0 && isAtRest(s)) {
    handOut(Trajectory::spin(s.p_W, s.yaw, options.startup.spin_angle, options.yaw_rate_max, s.time,
                             Trajectory::kDefaultHoverDuration),
            ExplorerMode::Startup);
    say("start-up: take-off ball declared free, turning in place");
    return result(PlanStatus::NewTrajectory, Trigger::None);
  }
  mode = ExplorerMode::Local;
  return planLocal(s, Trigger::None);
}

PlanResult Explorer::Impl::plan(const FlatState& s) {
  s.validate("Explorer.plan state");
  requireTime(s.time, last_plan_time, "Explorer.plan state");
  requireWithinLimits(s);
  requirePlannablePosition(s);
  const auto t0 = std::chrono::steady_clock::now();
  const double previous_plan_time = last_plan_time;
  last_plan_time = s.time;
  PlanResult r;
  if (!started) {
    r = startup(s);
  } else {
    if (!changed_since_plan.empty()) {
      graph.revalidateVoxels(map(), changed_since_plan);
      changed_since_plan.clear();
    }
    const bool near_track = !trajectory.empty() &&
                            (trajectory.sample(s.time).p_W - s.p_W).norm() <= options.tracking_tolerance;
    // A trajectory carried through a correction is flown on where the corrected state is on it
    // and its rest is clear in the corrected map; otherwise a correction drops it.
    const bool corrected = pending_discontinuity && !(carried && near_track && restClear(s.time));
    const bool on_track = near_track && !corrected;
    if (pending_discontinuity && !corrected) ++diag.carried_corrections;
    pending_discontinuity = false;
    carried = false;
    std::optional<std::size_t> node;
    if (mode == ExplorerMode::Local) node = observeFlown(s, on_track, previous_plan_time);
    if (mode == ExplorerMode::Finished) {
      r = result(PlanStatus::Finished, Trigger::None);
    } else if (!on_track) {
      // The old trajectory is no longer where the vehicle is (or in the frame it was planned
      // in): drop it, so that no fallback below keeps flying it. A global or home flight cut by
      // a pose correction flies on to the same goal node from the corrected state.
      trajectory = Trajectory(s.time);
      std::optional<PlanResult> resumed;
      if (corrected && options.resume_after_correction &&
          (mode == ExplorerMode::Global || mode == ExplorerMode::ReturnHome)) {
        resumed = resumeFlight(s);
      }
      if (resumed) {
        r = *resumed;
      } else {
        mode = ExplorerMode::Local;
        r = planLocal(s, Trigger::Discontinuity);
      }
    } else if (mode == ExplorerMode::Startup) {
      if (s.time >= trajectory.endTime() - 1e-9) {
        mode = ExplorerMode::Local;
        r = planLocal(s, Trigger::None);
      } else {
        next_plan_time = trajectory.endTime();
        r = result(PlanStatus::Unchanged, Trigger::None);
      }
    } else if (mode == ExplorerMode::Local && global_pending && s.time >= trajectory.endTime() - 1e-9) {
      const Trigger why = *global_pending;
      global_pending.reset();
      r = planGlobal(s, why);
    } else if (mode == ExplorerMode::Local) {
      std::optional<PlanResult> lc;
      if (node && options.loop_closing) lc = tryLoopClosing(s, *node);
      if (lc) {
        r = *lc;
      } else if (s.time < next_plan_time - 1e-9) {
        // Called before the plan is due (a host on its own clock): the step, turn or brake
        // handed out goes on while it stays clear. Replanning here cut turns in place short
        // (a 30 Hz host replaced each one 33 ms later) and spent a full scoring per call.
        // What is no longer clear is replaced at once, and says why.
        r = restClear(s.time) ? result(PlanStatus::Unchanged, Trigger::None) : planLocal(s, Trigger::PathBlocked);
      } else {
        r = planLocal(s, Trigger::None);
      }
    } else {
      r = planFlight(s);
    }
  }
  diag.plan_ms = detail::msSince(t0);
  diag.nodes = graph.size();
  diag.edges = graph.edgeCount();
  r.mode = mode;
  r.next_plan_time = next_plan_time;
  return r;
}

// ---- the public API ----------------------------------------------------------------------------

Explorer::Explorer(const ExplorerOptions& options) : impl_(std::make_unique<Impl>(options)) {}
Explorer::~Explorer() = default;
Explorer::Explorer(Explorer&&) noexcept = default;
Explorer& Explorer::operator=(Explorer&&) noexcept = default;

void Explorer::integrate(const DepthImage& image, const Eigen::Isometry3d& T_WC, double time) {
  impl_->requireTime(time, impl_->last_integrate_time, "Explorer.integrate");
  impl_->perceived(impl_->perception.integrate(image, T_WC, T_WC * impl_->options.T_BC.inverse(), time), time);
}

void Explorer::integrate(const std::vector<Vec3>& points_W, const Vec3& o_W, double time) {
  impl_->requireTime(time, impl_->last_integrate_time, "Explorer.integrate");
  impl_->perceived(impl_->perception.integrate(points_W, o_W, time), time);
}

PlanResult Explorer::plan(const FlatState& state) { return impl_->plan(state); }
const Trajectory& Explorer::trajectory() const { return impl_->trajectory; }

void Explorer::correctPoses(const std::vector<NodePoseCorrection>& corrections, const PastPoseCorrection& past) {
  // Everything is validated before anything changes; then the map is re-fused first, so that
  // the graph's edges are re-checked (and moved nodes re-joined) against the corrected map
  // rather than against the map the correction is about to replace.
  Impl& x = *impl_;
  const std::vector<Eigen::Isometry3d> moved = x.perception.movedAnchors(past);
  x.graph.validateCorrections(corrections);
  const detail::ReanchorResult re = x.perception.reanchor(moved);
  if (re.rebuilt) {
    // A correction moves known space; it observes nothing new, so its F_new is not F_new.
    x.changed_since_plan.insert(x.changed_since_plan.end(), re.update.changed.begin(), re.update.changed.end());
    x.diag.reanchor_ms = re.update.map_ms + re.update.frontier_ms;
    ++x.diag.reanchors;
    x.diag.frontier_cells = x.perception.frontier().size();
    x.diag.clusters = x.perception.clusters().clusters().size();
    if (x.log) {
      x.log("map re-anchored: voxels moved up to " + detail::toString(re.shift) + " m, " +
            std::to_string(re.update.changed.size()) + " labels changed, " + std::to_string(re.submaps_moved) + " of " +
            std::to_string(x.perception.submapCount()) + " submaps moved, " + detail::toString(x.diag.reanchor_ms) +
            " ms");
    }
  }
  x.graph.updateNodePoses(x.map(), corrections);
  x.pending_discontinuity = true;
  x.carried = false;
  if (x.options.carry_through_correction && past && !x.trajectory.empty()) {
    // The trajectory's own correction: the newest keyframe's, which moved the host's current
    // estimate; applied at its end point, it is the rigid motion D = past(X) X^-1.
    const double t_end = x.trajectory.endTime();
    const Eigen::Isometry3d X = Impl::bodyPose(x.trajectory.sample(t_end));
    const Eigen::Isometry3d D = past(t_end, X) * X.inverse();
    if (D.matrix().allFinite() && detail::isTurnAboutZ(D.linear())) {
      x.trajectory = x.trajectory.transformed(D);
      x.carried = true;
    }
  }
}

void Explorer::setLogCallback(std::function<void(const std::string&)> log) { impl_->log = std::move(log); }
ExplorerMode Explorer::mode() const { return impl_->mode; }
const ExplorerOptions& Explorer::options() const { return impl_->options; }
const OccupancyMap& Explorer::map() const { return impl_->map(); }
const PoseGraph& Explorer::graph() const { return impl_->graph; }
const ExplorerDiagnostics& Explorer::diagnostics() const { return impl_->diag; }
const std::vector<FrontierCluster>& Explorer::frontierClusters() const { return impl_->perception.clusters().clusters(); }
std::vector<Vec3> Explorer::frontierCells() const {
  std::vector<Vec3> out;
  for (const VoxelIndex& v : impl_->perception.frontier().cells()) out.push_back(impl_->map().centerOf(v));
  return out;
}

}  // namespace real
