// The Explorer's state and the declarations of its parts. Each part lives in its own file:
//   explorer.cpp           the mode dispatch (the paper's flowchart, Fig. 2) and the public API
//   perception.cpp         depth frame -> map -> frontier -> clusters (III.B), re-anchoring
//   local_exploration.cpp  Peacock steps scored by the score matrix (III.E)
//   global_exploration.cpp the global planner (III.F), loop closing (III.G), return home
//   flight.cpp             flying a graph path: abort test, re-check, arrival (III.F-H)
//   recovery.cpp           what the flowchart leaves open (beyond the paper): turning towards
//                          open space, escaping, repairing the graph, giving up on clusters
#pragma once

#include <chrono>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "perception.hpp"
#include "real/explorer.hpp"
#include "real/planning/global_planner.hpp"
#include "real/planning/local_planner.hpp"
#include "real/planning/loop_closing.hpp"
#include "real/planning/pose_graph.hpp"
#include "real/trajectory/braking.hpp"
#include "real/trajectory/peacock_bank.hpp"

namespace real {

namespace detail {

inline double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace detail

struct Explorer::Impl {
  explicit Impl(const ExplorerOptions& o);

  // ---- what the Explorer owns ---------------------------------------------------------------
  ExplorerOptions options;  ///< resolved (ExplorerOptions::resolved)
  detail::Perception perception;
  PeacockBank bank;
  /// The slowing bank (ExplorerOptions::slow_step_ratio; half-length steps when that is 0 and
  /// recovery.given_up_rounds > 0, tried at rest once diag.given_up_rounds > 0); empty when
  /// neither.
  std::optional<PeacockBank> slow_bank;
  LocalPlanner local;
  PoseGraph graph;
  LoopClosingSelector loop;
  BrakingOptions braking;

  Trajectory trajectory;
  ExplorerMode mode = ExplorerMode::Startup;
  ExplorerDiagnostics diag;
  std::function<void(const std::string&)> log;

  bool started = false;
  double last_integrate_time = -std::numeric_limits<double>::infinity();
  double last_plan_time = -std::numeric_limits<double>::infinity();
  double next_plan_time = 0.0;
  /// F_new of every frame integrated since it was last consumed by a plan (cell centres).
  std::vector<Vec3> f_new_since_plan;
  /// Voxels whose label changed since the last plan (the graph's edges are re-checked).
  std::vector<VoxelIndex> changed_since_plan;
  bool pending_discontinuity = false;
  /// The trajectory was moved with the last correction (ExplorerOptions::carry_through_correction).
  bool carried = false;

  /// The frontier cluster the current global flight serves.
  std::optional<Vec3> target_cluster_W;
  /// The goal node and arrival yaw of the global or home flight being flown, so that a pose
  /// correction flies on to it from the corrected state (resumeFlight).
  struct FlightGoal {
    std::size_t node = 0;
    double final_yaw = 0.0;
  };
  std::optional<FlightGoal> flight_goal;

  // ---- recovery state (recovery.cpp) ----------------------------------------------------------
  struct ClusterVisits {
    Vec3 p_W;             ///< [m] centre of the cluster that was a goal
    int count = 0;        ///< how often, since the graph last came nearer to it
    double nearest_node;  ///< [m] distance to the nearest graph node at the last visit
  };
  std::vector<ClusterVisits> cluster_visits;
  int turns_in_place = 0;  ///< consecutive turns in place without a local step in between
  int approaches = 0;      ///< consecutive approaches to new frontier without a local step in between
  /// [rad] turned in holdAndRetry's waits since anything else was handed out.
  double held_turn = 0.0;
  /// Set when local exploration stopped while moving: the plan after the brake is global.
  std::optional<Trigger> global_pending;
  int fragmented_retries = 0;  ///< global plans in a row that found only unreachable clusters
  int view_retries = 0;        ///< global plans in a row that bridged to a view of unpaired clusters

  const OccupancyMap& map() const { return perception.map(); }

  // ---- explorer.cpp: the dispatch and what every part uses ------------------------------------
  PlanResult plan(const FlatState& s);
  PlanResult startup(const FlatState& s);
  /// Takes in what a perception call changed (diagnostics, F_new and changes since the plan).
  void perceived(const detail::PerceptionUpdate& update, double time);
  void say(const std::string& s);
  /// Hands out trajectory `t` in mode `m`; the next plan is due at `due`, or at the end of `t`.
  void handOut(Trajectory t, ExplorerMode m, std::optional<double> due = std::nullopt);
  /// Ends exploration: hover where the vehicle is, no further plan due.
  PlanResult finish(const FlatState& s, Trigger why, const std::string& reason);
  PlanResult result(PlanStatus status, Trigger trigger);
  /// Whether what is left of the trajectory handed out, from host time t on, is still clear.
  bool restClear(double t) const;
  /// The body pose of a state (yaw only: the flat outputs carry no roll or pitch) and its camera's.
  static Eigen::Isometry3d bodyPose(const FlatState& s);
  Eigen::Isometry3d cameraPose(const FlatState& s) const;
  void requireTime(double time, double last, const char* what) const;
  /// Throws real::Error naming the field and value when `s` exceeds options.state_limits.
  void requireWithinLimits(const FlatState& s) const;
  /// Throws real::Error naming the position when it is outside V or, after the start, in a
  /// voxel the map does not hold Free (a vehicle there is inside a wall, or its estimate is).
  void requirePlannablePosition(const FlatState& s) const;

  // ---- local_exploration.cpp (III.E) ----------------------------------------------------------
  std::optional<Trajectory> localTrajectory(const FlatState& s, const PlacedPeacockBank& placed,
                                            const EntryIndex& e) const;
  void appendCruise(Trajectory& t) const;
  bool appendBrake(Trajectory& t) const;
  std::optional<Trajectory> brakeFrom(const FlatState& s) const;
  LocalPlanResult scoreLocal(const FlatState& s, const PlacedPeacockBank& placed) const;
  std::optional<PlanResult> flyBestEntry(const FlatState& s, const PlacedPeacockBank& placed,
                                         const LocalPlanResult& lp, Trigger why, double max_speed,
                                         int* too_fast = nullptr);
  PlanResult planLocal(const FlatState& s, Trigger why);

  // ---- global_exploration.cpp (III.F, III.G, return home) -----------------------------------
  /// Why clusters were left out of globalTargets() (for the log).
  struct TargetFilterCounts {
    int small = 0;       ///< below min_cluster_size
    int given_up = 0;    ///< visited max_cluster_visits times
    std::size_t given_up_cells = 0;  ///< cells of those
    int no_unknown = 0;  ///< small, with too few Unknown voxels round it
  };
  std::vector<FrontierTarget> globalTargets(TargetFilterCounts& dropped);
  PlanResult planGlobal(const FlatState& s, Trigger why);
  PlanResult planHome(const FlatState& s);
  std::optional<PlanResult> tryLoopClosing(const FlatState& s, std::size_t node);
  std::optional<Trajectory> flyPath(const FlatState& s, const GraphPath& path, double final_yaw,
                                    const std::string& what);
  /// A graph path from the vehicle to a node and the flight along it.
  struct NodeFlight {
    GraphPath path;
    Trajectory trajectory;
  };
  /// The graph path from `s` to `node` and its flight (flyPath, logged as `what`); nullopt
  /// when the node cannot be reached from s or nothing along the path is clear.
  std::optional<NodeFlight> flightToNode(const FlatState& s, std::size_t node, double final_yaw,
                                         const std::string& what);
  /// After a pose correction during a global or home flight: the same goal, a new graph path
  /// and flight from the corrected state (ExplorerOptions::resume_after_correction).
  std::optional<PlanResult> resumeFlight(const FlatState& s);

  // ---- flight.cpp (III.F-H) -------------------------------------------------------------------
  bool alongFlight(const FlatState& s, const Vec3& p_W) const;
  PlanResult planFlight(const FlatState& s);
  std::optional<std::size_t> observeFlown(const FlatState& s, bool on_track, double since);

  // ---- recovery.cpp (beyond the paper) --------------------------------------------------------
  std::optional<PlanResult> turnTowardsOpenSpace(const FlatState& s, Trigger why);
  std::optional<PlanResult> approachFrontier(const FlatState& s, const std::vector<Vec3>& fresh, Trigger why);
  std::optional<PlanResult> tryEscape(const FlatState& s, Trigger why);
  /// After a global plan that found no cluster to fly to: repair, wait, go home or finish.
  PlanResult recoverOrFinish(const FlatState& s, const GlobalPlanResult& gp, const std::vector<FrontierTarget>& targets,
                             const TargetFilterCounts& dropped, Trigger why);
  PlanResult brakeThenGlobal(const FlatState& s, Trigger why);
  PlanResult holdAndRetry(const FlatState& s, Trigger why);
  double nearestNodeDistance(const Vec3& c_W) const;
  void visit(const Vec3& c_W);
  int visits(const Vec3& c_W);
};

}  // namespace real
