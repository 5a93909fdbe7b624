#pragma once

#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "real/core/types.hpp"
#include "real/map/depth_image.hpp"
#include "real/map/map_view.hpp"
#include "real/sim/pose_estimator.hpp"
#include "real/sim/replay.hpp"
#include "real/trajectory/trajectory.hpp"

namespace real {
struct ExplorerOptions;
}

namespace real::sim {

struct Scenario;

/// What one planning call of an agent decided, in the simulator's terms.
struct AgentStep {
  bool finished = false;        ///< the planner says exploration is complete
  double next_plan_time = 0.0;  ///< [s] when to call plan() again
  std::string mode;             ///< e.g. "local", "global", "loop-closing"
  std::string trigger;          ///< why the mode changed ("" when routine)
  bool global_call = false;     ///< count this call's latency as global planning
  std::vector<Vec3> graph_path_W;  ///< a graph path that started being flown now
};

/// An exploration planner as the simulator drives it: REAL's Explorer, or a baseline. The
/// simulator feeds frames at the planner's (estimated) camera pose, calls plan() with the
/// setpoint state at the replanning points, and flies trajectory().
/// Receives a planner's diagnostic lines (one sentence each, no newline).
using LogCallback = std::function<void(const std::string&)>;

class Agent {
 public:
  virtual ~Agent() = default;
  /// Where the planner's diagnostic lines go (nowhere by default). The simulator sets it from
  /// SimulationOptions::log; an agent never prints.
  virtual void setLogCallback(LogCallback log) { log_ = std::move(log); }
  virtual std::string name() const = 0;
  virtual void integrate(const DepthImage& image, const Eigen::Isometry3d& T_WC, double time) = 0;
  virtual AgentStep plan(const FlatState& state) = 0;
  virtual const Trajectory& trajectory() const = 0;
  /// The estimator closed a loop and the planner frame moved (PlannerFrame::Estimate): past
  /// poses move as correctPastPose(update, ...) says. The next plan() is called at once with
  /// the corrected setpoint, which no longer lies on trajectory(); the agent must replan from it.
  virtual void correctPoses(const PoseUpdate& update) = 0;
  virtual const MapView& map() const = 0;
  virtual void saveMap(const std::string& path) const = 0;
  /// The planner's graph for drawing (nodes in the planner frame, edges as index pairs).
  virtual void graph(std::vector<Vec3>& nodes, std::vector<std::pair<int, int>>& edges) const {
    nodes.clear();
    edges.clear();
  }
  /// What the replay page draws beyond the map, graph and trajectory (the frontier cells and
  /// their clusters); an agent without them leaves `state` empty.
  virtual void replayState(ReplayAgentState& state) const { state = ReplayAgentState{}; }
 protected:
  void log(const std::string& line) const {
    if (log_) log_(line);
  }
  LogCallback log_;
};

/// The Explorer's options for a scenario: its Table I values (bounds, yaw rate, range,
/// trajectory length, resolution), its camera at width x height px, and map.clear_no_return
/// on, because the simulated camera reports "no return" only when no surface lies within
/// its range (on a real camera a missing return may be a dark or shiny surface, which is why
/// the library's default is off). Everything else keeps ExplorerOptions' defaults.
ExplorerOptions scenarioExplorerOptions(const Scenario& scenario, int width = 160, int height = 120);

/// REAL's Explorer as an agent ("real", or "real-nolc" when options.loop_closing is false).
std::unique_ptr<Agent> makeExplorerAgent(const ExplorerOptions& options);

}  // namespace real::sim
