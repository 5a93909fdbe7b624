// The nearest-frontier baseline (Yamauchi 1997) as a simulator agent: fly the shortest path to
// the nearest accessible, unvisited frontier region, sweep the sensor round, repeat.
#include <cmath>
#include <vector>

#include "baseline_agent.hpp"
#include "real/map/frontier.hpp"
#include "real/map/frontier_clusters.hpp"
#include "real/baselines/agents.hpp"

namespace real::sim {

namespace {

class NearestFrontierAgent final : public detail::BaselineAgent {
 public:
  explicit NearestFrontierAgent(const NearestFrontierOptions& options)
      : BaselineAgent((options.validate(), options.vehicle)),
        options_(options),
        frontier_(map_),
        clusters_(frontier_),
        grid_(map_),
        ignored_(grid_.size(), 0) {}

  std::string name() const override { return "nearest-frontier"; }

  AgentStep plan(const FlatState& s) override {
    s.validate("nearest-frontier plan state");
    if (!started_) {
      if (startup(s)) {
        phase_ = Phase::Turning;
        return step("startup", trajectory_.endTime());
      }
      return planFrom(s, "");
    }
    if (takeCorrection() && phase_ != Phase::Finished) {
      if ((phase_ == Phase::Turning || phase_ == Phase::Sweeping) && continueTurnAfterCorrection(s)) {
        return step(mode(), trajectory_.endTime(), "pose-correction");
      }
      trajectory_ = Trajectory(s.time);  // the old plan is in the old frame: never fly it again
      phase_ = Phase::Flying;
      return planFrom(s, "pose-correction");
    }
    const bool at_end = s.time >= trajectory_.endTime() - 1e-9;
    switch (phase_) {
      case Phase::Finished: {
        AgentStep st = step("finished", s.time + 1.0);
        st.finished = true;
        return st;
      }
      case Phase::Turning:
      case Phase::Sweeping:
        if (!at_end) return step(mode(), trajectory_.endTime());
        if (phase_ == Phase::Sweeping) markVisited(s.p_W);
        return planFrom(s, phase_ == Phase::Sweeping ? "sweep-done" : "");
      case Phase::Flying:
        break;
    }
    if (at_end) {
      const bool arrived = sweep_at_end_;  // a flight to a frontier goal, not a brake
      AgentStep st;
      if (arrived && options_.sweep_on_arrival && options_.sweep_angle > 0.0) {
        trajectory_ = Trajectory::spin(s.p_W, s.yaw, options_.sweep_angle, vehicle_.yaw_rate_max, s.time, 0.1);
        phase_ = Phase::Sweeping;
        st = step(mode(), trajectory_.endTime(), "goal-reached");
      } else {
        if (arrived) markVisited();
        st = planFrom(s, arrived ? "goal-reached" : "");
      }
      st.goal_reached = arrived;
      return st;
    }
    if (!restClear(s.time)) return planFrom(s, "path-blocked");
    if (options_.retarget_in_flight && retarget_allowed_ && targetSeen()) {
      AgentStep st = planFrom(s, "target-seen");
      return st;
    }
    return step(mode(), std::min(trajectory_.endTime(), s.time + vehicle_.check_period));
  }

  void graph(std::vector<Vec3>& nodes, std::vector<std::pair<int, int>>& edges) const override {
    nodes = goals_;  // the goals flown to, joined in order
    edges.clear();
    for (std::size_t k = 1; k < goals_.size(); ++k) edges.emplace_back(static_cast<int>(k - 1), static_cast<int>(k));
  }

 private:
  enum class Phase { Turning, Flying, Sweeping, Finished };

  std::string mode() const {
    switch (phase_) {
      case Phase::Turning: return "startup";
      case Phase::Flying: return "frontier";
      case Phase::Sweeping: return "sweep";
      case Phase::Finished: return "finished";
    }
    return "frontier";
  }

  void onInsert(const InsertResult& inserted) override {
    if (inserted.changed.empty()) return;
    clusters_.update(frontier_.update(inserted.changed));
  }

  bool ignored(const VoxelIndex& v) const { return grid_.contains(v) && ignored_[grid_.linear(v)] != 0; }

  /// Frontier cells of the regions of at least min_region_size cells, visited ones left out.
  std::vector<Vec3> targets() const {
    std::vector<Vec3> out;
    for (const FrontierCluster& c : clusters_.clusters()) {
      if (static_cast<int>(c.size) < options_.min_region_size) continue;
      for (const VoxelIndex& v : c.cells) {
        if (!ignored(v)) out.push_back(map_.centerOf(v));
      }
    }
    return out;
  }

  /// The target region was reached (and swept): what of it is still frontier cannot be seen
  /// from there, so it joins the visited list (Yamauchi's) and is not targeted again.
  void markVisited(const std::optional<Vec3>& swept_at = std::nullopt) {
    for (const VoxelIndex& v : target_cells_) {
      if (frontier_.contains(v) && grid_.contains(v)) ignored_[grid_.linear(v)] = 1;
    }
    target_cells_.clear();
    if (!swept_at) return;
    const double r2 = options_.visited_radius * options_.visited_radius;
    for (const VoxelIndex& v : frontier_.cells()) {
      if ((map_.centerOf(v) - *swept_at).squaredNorm() <= r2) ignored_[grid_.linear(v)] = 1;
    }
  }

  bool targetSeen() const {
    if (target_cells_.empty()) return false;
    for (const VoxelIndex& v : target_cells_) {
      if (frontier_.contains(v)) return false;
    }
    return true;
  }

  void setTargetCells(const std::vector<Vec3>& targets, const Vec3& goal_W) {
    target_cells_.clear();
    const double d2 = options_.goal_distance * options_.goal_distance;
    for (const Vec3& f : targets) {
      if ((f - goal_W).squaredNorm() <= d2) target_cells_.push_back(map_.voxelOf(f));
    }
  }

  /// The rest-to-rest flight along the straight, clear segments of `path` (turning towards each
  /// segment on it): slow, but exactly as clear as the segments.
  Trajectory straightPath(const FlatState& s, const std::vector<Vec3>& path, double final_yaw) const {
    Trajectory t = Trajectory::hover(s.p_W, s.yaw, s.time, 0.1);
    double yaw = s.yaw;
    for (std::size_t i = 1; i < path.size(); ++i) {
      const Vec3 d = path[i] - path[i - 1];
      const double heading = std::hypot(d.x(), d.y()) > 1e-6 ? std::atan2(d.y(), d.x()) : yaw;
      t.concatenate(straightFlight(path[i - 1], yaw, path[i], heading, 0.0, vehicle_.v_max, vehicle_.yaw_rate_max,
                                   vehicle_.leg_acceleration_max));
      yaw = t.sample(t.endTime()).yaw;
    }
    t.appendYawTurn(final_yaw, vehicle_.yaw_rate_max);
    return t;
  }

  AgentStep fly(const Trajectory& t, const std::vector<Vec3>& path, const std::string& trigger) {
    trajectory_ = t;
    phase_ = Phase::Flying;
    sweep_at_end_ = true;
    retarget_allowed_ = true;
    goals_.push_back(path.back());
    AgentStep st = step(mode(), std::min(trajectory_.endTime(), trajectory_.startTime() + vehicle_.check_period), trigger);
    st.global_call = true;
    st.graph_path_W = path;
    return st;
  }

  /// Stop (when moving) and plan again at rest.
  AgentStep brake(const FlatState& s, const std::string& trigger) {
    if (restClear(s.time) && !trajectory_.empty() && s.time < trajectory_.endTime()) {
      retarget_allowed_ = false;  // keep flying the checked trajectory to its end
      return step(mode(), std::min(trajectory_.endTime(), s.time + vehicle_.check_period), trigger);
    }
    const std::optional<Trajectory> b = clearBrake(map_, s, vehicle_);
    trajectory_ = b ? *b : Trajectory::hover(s.p_W, s.yaw, s.time);
    phase_ = Phase::Flying;
    sweep_at_end_ = false;
    retarget_allowed_ = false;
    AgentStep st = step(mode(), trajectory_.endTime(), trigger);
    st.global_call = true;
    return st;
  }

  AgentStep planFrom(const FlatState& s, const std::string& trigger) {
    const std::vector<Vec3> goals = targets();
    const FrontierSearchResult found = searchNearestFrontier(map_, s.p_W, goals, options_);
    const bool rest = isAtRest(s);
    if (log_) {
      log("[nearest-frontier] at " + real::detail::toString(s.p_W) + " " + trigger + ": " + std::to_string(goals.size()) +
          " targets, search " + toString(found.status) + ", goal " + real::detail::toString(found.goal_W) + ", " +
          std::to_string(found.expanded) + " expanded");
    }
    if (found.status != FrontierSearchStatus::Found) {
      if (!rest) return brake(s, trigger);
      if (found.status == FrontierSearchStatus::StartBlocked) {
        if (const std::optional<Trajectory> e = escape(s)) {
          trajectory_ = *e;  // flown to its end (Turning: not re-checked at the full radius)
          phase_ = Phase::Turning;
          return step(mode(), trajectory_.endTime(), "escape");
        }
        // Boxed in by what it has just seen: look around; the simulator's stuck rule ends a
        // run that stays so (the planner does not claim to be finished).
        trajectory_ = Trajectory::hoverTurn(s.p_W, s.yaw, wrapAngle(s.yaw + 1.0), vehicle_.yaw_rate_max, s.time);
        phase_ = Phase::Turning;
        return step(mode(), trajectory_.endTime(), "start-blocked");
      }
      phase_ = Phase::Finished;
      trajectory_ = Trajectory::hover(s.p_W, s.yaw, s.time);
      AgentStep st = step("finished", s.time + 1.0, "no-reachable-frontier");
      st.finished = true;
      st.global_call = true;
      return st;
    }
    const std::vector<Vec3> path = shortcutPath(map_, found.path_W, vehicle_.sampleClearance());
    const Vec3 look = found.frontier_W - found.goal_W;
    const double final_yaw = std::hypot(look.x(), look.y()) > 0.1 ? std::atan2(look.y(), look.x()) : s.yaw;
    setTargetCells(goals, found.goal_W);
    // From rest, first turn towards the first segment, so that the heading (which follows the
    // velocity) starts where the vehicle looks.
    Trajectory lead(s.time);
    FlatState from = s;
    if (rest && path.size() >= 2) {
      const Vec3 d = path[1] - path[0];
      if (std::hypot(d.x(), d.y()) > 1e-6) {
        lead = Trajectory::hoverTurn(s.p_W, s.yaw, std::atan2(d.y(), d.x()), vehicle_.yaw_rate_max, s.time);
        if (!lead.empty()) from = lead.sample(lead.endTime());
      }
    }
    const std::vector<Vec3> waypoints(path.begin() + 1, path.end());
    SmoothFlightResult smooth;
    smooth.status = SmoothFlightStatus::AlreadyThere;
    if (!waypoints.empty()) smooth = smoothFlight(map_, from, waypoints, final_yaw, vehicle_);
    if (smooth.status == SmoothFlightStatus::Found) {
      Trajectory t = lead.empty() ? smooth.trajectory : lead;
      if (!lead.empty()) t.concatenate(smooth.trajectory);
      return fly(t, path, trigger);
    }
    if (!rest) return brake(s, trigger);
    Trajectory t = smooth.status == SmoothFlightStatus::AlreadyThere
                       ? Trajectory::hoverTurn(s.p_W, s.yaw, final_yaw, vehicle_.yaw_rate_max, s.time)
                       : straightPath(s, path, final_yaw);
    if (t.empty()) t = Trajectory::hover(s.p_W, s.yaw, s.time);
    if (!isTrajectoryClear(map_, t, vehicle_.vehicle_radius, vehicle_.sample_spacing)) {
      markVisited();  // inaccessible: Yamauchi's list of inaccessible frontiers
      trajectory_ = Trajectory::hover(s.p_W, s.yaw, s.time);
      phase_ = Phase::Turning;
      return step(mode(), trajectory_.endTime(), "inaccessible");
    }
    return fly(t, path, trigger);
  }

  NearestFrontierOptions options_;
  Frontier frontier_;
  FrontierClusters clusters_;
  real::detail::VoxelGrid grid_;
  std::vector<std::uint8_t> ignored_;    ///< visited or inaccessible frontier cells
  std::vector<VoxelIndex> target_cells_;  ///< frontier cells of the current goal's region
  std::vector<Vec3> goals_;
  Phase phase_ = Phase::Turning;
  bool sweep_at_end_ = false;
  bool retarget_allowed_ = false;
};

}  // namespace

std::unique_ptr<Agent> makeNearestFrontierAgent(const NearestFrontierOptions& options) {
  return std::make_unique<NearestFrontierAgent>(options);
}

}  // namespace real::sim
