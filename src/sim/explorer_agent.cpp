#include <algorithm>
#include <cmath>
#include <optional>

#include "real/explorer.hpp"
#include "real/sim/agent.hpp"
#include "real/sim/scenario.hpp"
#include "real/trajectory/braking.hpp"

namespace real::sim {

namespace {

class ExplorerAgent final : public Agent {
 public:
  explicit ExplorerAgent(const ExplorerOptions& options) : explorer_(options) {}

  void setLogCallback(LogCallback log) override {
    log_ = log;  // the agent's own lines (a hold)
    if (!log) {
      explorer_.setLogCallback({});
      return;
    }
    explorer_.setLogCallback([log = std::move(log)](const std::string& line) { log("[explorer] " + line); });
  }

  std::string name() const override { return explorer_.options().loop_closing ? "real" : "real-nolc"; }

  void integrate(const DepthImage& image, const Eigen::Isometry3d& T_WC, double time) override {
    explorer_.integrate(image, T_WC, time);
  }

  AgentStep plan(const FlatState& state) override {
    const ExplorerMode before = explorer_.mode();
    PlanResult r;
    try {
      r = explorer_.plan(state);
    } catch (const UnplannableState& e) {
      return hold(state, e);
    }
    hold_.reset();
    AgentStep step;
    step.finished = r.status == PlanStatus::Finished;
    step.next_plan_time = r.next_plan_time;
    step.mode = toString(r.mode);
    step.trigger = r.trigger == Trigger::None ? "" : toString(r.trigger);
    const auto globalish = [](ExplorerMode m) {
      return m == ExplorerMode::Global || m == ExplorerMode::LoopClosing || m == ExplorerMode::ReturnHome;
    };
    step.global_call = globalish(r.mode) || (globalish(before) && r.status == PlanStatus::NewTrajectory) ||
                       !r.graph_path_W.empty();
    step.graph_path_W = r.graph_path_W;
    step.goal_reached = r.goal_reached;
    return step;
  }

  const Trajectory& trajectory() const override { return hold_ ? *hold_ : explorer_.trajectory(); }

  /// Moves every graph node with the keyframe it was made after (nodes carry the sim time
  /// they were made at), through the Explorer's pose-correction hook, as a host would, and
  /// tells it how to move any past body pose (the map's anchors) the same way.
  void correctPoses(const PoseUpdate& update) override {
    const PoseGraph& g = explorer_.graph();
    std::vector<NodePoseCorrection> corrections;
    for (std::size_t k = 0; k < g.size(); ++k) {
      const PoseNode& n = g.node(k);
      const Pose4 after = correctPastPose(update, n.time, Pose4{n.p_W, n.yaw});
      corrections.push_back(NodePoseCorrection{k, after.p_W, after.yaw});
    }
    const PastPoseCorrection past = [&update](double time, const Eigen::Isometry3d& T_WB) {
      const double yaw = std::atan2(T_WB.linear()(1, 0), T_WB.linear()(0, 0));
      const Pose4 before{T_WB.translation(), yaw};
      const Pose4 after = correctPastPose(update, time, before);
      // The correction is a rigid motion about z: apply it to the full pose (roll and pitch kept).
      Eigen::Isometry3d D = Eigen::Isometry3d::Identity();
      D.linear() = Eigen::AngleAxisd(after.yaw - before.yaw, Vec3::UnitZ()).toRotationMatrix();
      D.translation() = after.p_W - D.linear() * before.p_W;
      return D * T_WB;
    };
    explorer_.correctPoses(corrections, past);
  }
  const MapView& map() const override { return explorer_.map(); }
  void saveMap(const std::string& path) const override { explorer_.map().save(path); }

  void graph(std::vector<Vec3>& nodes, std::vector<std::pair<int, int>>& edges) const override {
    const PoseGraph& g = explorer_.graph();
    nodes.clear();
    edges.clear();
    for (std::size_t k = 0; k < g.size(); ++k) {
      nodes.push_back(g.node(k).p_W);
      for (const PoseEdge& e : g.edges(k)) {
        if (e.to > k) edges.emplace_back(static_cast<int>(k), static_cast<int>(e.to));
      }
    }
  }

  /// F_map's cells, each with its cluster (the clusters partition F_map).
  void replayState(ReplayAgentState& state) const override {
    state.frontier.clear();
    for (const FrontierCluster& c : explorer_.frontierClusters()) {
      for (const VoxelIndex& v : c.cells) state.frontier.emplace_back(v, c.id);
    }
  }

 private:
  /// [s] how long a hold lasts before the Explorer is asked again
  static constexpr double kHoldRetry = 0.5;

  /// The Explorer cannot plan from `state` (a pose correction put the estimate out of V or
  /// into a wall, docs/embedding.md): stop along the motion (at rest: hover) from the state
  /// itself, as a host would, and ask again kHoldRetry later. The run's stuck rule ends it if
  /// that never changes.
  AgentStep hold(const FlatState& state, const UnplannableState& why) {
    const BrakingResult b = planBraking(state, std::max(1.0, state.v_W.squaredNorm()));
    hold_ = isAtRest(state) || b.status != BrakingStatus::Found ? Trajectory::hover(state.p_W, state.yaw, state.time)
                                                                : b.trajectory;
    if (log_) log_(std::string("[agent] plan refused, holding: ") + why.what());
    AgentStep step;
    step.next_plan_time = state.time + kHoldRetry;
    step.mode = toString(explorer_.mode());
    step.trigger = "hold";
    return step;
  }

  Explorer explorer_;
  std::optional<Trajectory> hold_;  ///< flown instead of the Explorer's while it refuses
};

}  // namespace

ExplorerOptions scenarioExplorerOptions(const Scenario& scenario, int width, int height) {
  ExplorerOptions options;
  options.bounds = scenario.bounds;
  options.yaw_rate_max = scenario.yaw_rate_max;
  options.max_range = scenario.max_range;
  options.trajectory_length = scenario.trajectory_length;
  options.resolution = scenario.resolution;
  options.camera = scenario.camera(width, height);
  options.map.clear_no_return = true;
  return options;
}

std::unique_ptr<Agent> makeExplorerAgent(const ExplorerOptions& options) {
  return std::make_unique<ExplorerAgent>(options);
}

}  // namespace real::sim
