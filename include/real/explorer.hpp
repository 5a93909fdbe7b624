#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "real/core/types.hpp"
#include "real/explorer/explorer_options.hpp"
#include "real/map/depth_image.hpp"
#include "real/map/frontier_clusters.hpp"
#include "real/map/occupancy_map.hpp"
#include "real/planning/pose_graph.hpp"
#include "real/trajectory/trajectory.hpp"

namespace real {

/// What the Explorer is doing (the boxes of the paper's flowchart, Fig. 2).
enum class ExplorerMode {
  Startup,      ///< turning in place at take-off to see around (StartupOptions)
  Local,        ///< flying Peacock first steps chosen by the score matrix (III.E)
  Global,       ///< flying a refined graph path to a frontier cluster (III.F)
  LoopClosing,  ///< flying a refined graph path back to an earlier node (III.G)
  ReturnHome,   ///< exploration done, flying back to the first node (optional)
  Finished,     ///< no reachable frontier left; the trajectory holds the last position
};

/// The outcome of one Explorer::plan() call. Documented in the README.
enum class PlanStatus {
  NewTrajectory,  ///< trajectory() was replaced; it joins the old one at the state given
  Unchanged,      ///< keep flying the current trajectory (a global flight goes on, or braking)
  Finished,       ///< exploration is complete (and home reached when return_home is on)
};

/// Why the Explorer left local exploration, or why a flight ended (for logs and pictures).
enum class Trigger {
  None,
  DeadEnd,             ///< (a): no new frontier and no F_map cell in the field of view
  CollisionAhead,      ///< (b): no new frontier and no clear Peacock entry
  Blocked,             ///< new frontier seen but no clear Peacock entry
  NewFrontier,         ///< a global flight was aborted: new frontier in view (III.F)
  PathBlocked,         ///< the rest of the global path, or of a local step, turn or brake
                       ///< before its replanning time, is no longer clear: replanned
  LoopCandidate,       ///< a loop-closing node was selected (eq. 9)
  GoalReached,         ///< a global / loop-closing / home flight arrived
  NoReachableFrontier, ///< the global planner found no reachable cluster
  Discontinuity,       ///< the host state left the trajectory (estimator correction)
};

const char* toString(ExplorerMode mode);
const char* toString(PlanStatus status);
const char* toString(Trigger trigger);

/// The result of Explorer::plan().
struct PlanResult {
  PlanStatus status = PlanStatus::Unchanged;
  ExplorerMode mode = ExplorerMode::Startup;
  Trigger trigger = Trigger::None;  ///< what caused this call's decision (None: routine)
  /// [s] host time at which plan() should be called next (the receding-horizon replanning
  /// point); calling earlier is allowed and cheap: until then the trajectory handed out goes on
  /// (Unchanged) while its rest stays clear in the map, unless a loop closure is selected.
  double next_plan_time = 0.0;
  /// The graph path being flown when a global / loop-closing / home flight started now.
  std::vector<Vec3> graph_path_W;
  /// The global / loop-closing / home flight being flown reached its goal at this call. The
  /// trigger is then GoalReached, unless the local plan from the goal failed at once and the
  /// trigger says why (DeadEnd, Blocked, CollisionAhead) and what followed (a turn, an escape,
  /// a new global plan); an aborted or replanned flight never sets it.
  bool goal_reached = false;
};

/// Per-call timings [ms] and counts a host can log.
struct ExplorerDiagnostics {
  double integrate_ms = 0.0;   ///< last integrate(): map insertion
  double frontier_ms = 0.0;    ///< last integrate(): F_new, F_map and cluster update
  double local_ms = 0.0;       ///< last local scoring
  double global_ms = 0.0;      ///< last global planning step (pairing, search, refinement)
  double loop_ms = 0.0;        ///< last loop-closing selection
  double plan_ms = 0.0;        ///< last plan() in total
  double reanchor_ms = 0.0;    ///< last map re-anchoring (correctPoses, MapReanchorOptions)
  std::size_t frontier_cells = 0;
  std::size_t dormant_cells = 0;  ///< eq. (1) cells asleep (DormantFrontierOptions), not in F_map
  std::size_t clusters = 0;
  std::size_t nodes = 0;
  std::size_t edges = 0;
  std::size_t frames = 0;
  int loop_closures_started = 0;
  int escapes = 0;              ///< escape moves made (planning/escape.hpp)
  /// Rounds begun that gave the given-up clusters another chance (RecoveryOptions::given_up_rounds).
  int given_up_rounds = 0;
  int approaches = 0;           ///< straight moves towards new frontier (RecoveryOptions::approach_frontier)
  int reanchors = 0;            ///< pose corrections that rebuilt the map (MapReanchorOptions)
  int carried_corrections = 0;  ///< corrections the trajectory was flown on through (carry_through_correction)
  /// Brakes handed out that the map could not clear: moving with no clear trajectory at all,
  /// the vehicle stops along its motion rather than hover in no time (docs/architecture.md).
  int unchecked_stops = 0;
  /// Slowing steps flown (ExplorerOptions::slow_step_ratio): no step of the bank was clear at
  /// speed (or from rest, ExplorerOptions::slow_step_at_rest), one of the shorter, slower bank
  /// was.
  int slow_steps = 0;
  /// Cells that entered F_map over the whole run, from Unknown (newly observed: F_new) and
  /// from known space (a wall voxel re-labelled free by a drifted or corrected ray, a woken
  /// dormant cell; not F_new unless ExplorerOptions::new_frontier_unknown_only is false).
  /// A re-anchoring's own changes count in neither.
  std::size_t frontier_discovered = 0;
  std::size_t frontier_reentered = 0;
  Trigger last_trigger = Trigger::None;
  std::string last_reason;      ///< one sentence on the last mode change
};


/// What Explorer::plan() throws for a state it cannot plan from: beyond
/// ExplorerOptions::state_limits, outside the exploration volume, or (after the start) in a
/// voxel the map does not hold free. A real::Error like any misuse, and a type of its own so
/// that a host can tell it apart: under drift a pose correction can move the estimate into a
/// wall or out of V. Nothing changed; hold the vehicle (brake, or hover) and plan again from
/// the next estimate (docs/embedding.md).
class UnplannableState : public Error {
 public:
  using Error::Error;
};

/// REAL's flowchart (Fig. 2) as one embeddable object: it owns the map, the frontier and its
/// clusters, the Peacock bank, the local planner, the pose graph, the global planner and the
/// loop-closing selection.
///
/// Use: call integrate() for every depth frame (or point cloud) at the *estimated* sensor pose,
/// and plan() with the vehicle's state whenever the time reaches PlanResult::next_plan_time;
/// fly trajectory(), which is sampled at any time for p, v, a, j, yaw and yaw rate. Every
/// trajectory handed out keeps vehicle_radius from occupied and unknown space over its whole
/// length and ends at rest, so a host that stops calling plan() still stops safely. The one
/// exception is a moving vehicle from which nothing at all is clear any more (a wall mapped
/// within the check's margin of it): then it brakes along its motion, counted in
/// ExplorerDiagnostics::unchecked_stops.
///
/// Thread safety: none inside. All calls must come from one thread, or be serialised by the
/// host; const accessors may run concurrently with each other but not with integrate(),
/// plan() or correctPoses().
class Explorer {
 public:
  /// Throws real::Error (from ExplorerOptions::validate) on invalid options.
  explicit Explorer(const ExplorerOptions& options);
  ~Explorer();
  Explorer(Explorer&&) noexcept;
  Explorer& operator=(Explorer&&) noexcept;

  /// Integrates a depth frame taken by options().camera at the camera pose T_WC at `time`.
  /// Throws real::Error, nothing changed, on a non-finite pose or time, a time earlier than the
  /// previous call's, or an image whose size differs from the camera's.
  void integrate(const DepthImage& image, const Eigen::Isometry3d& T_WC, double time);
  /// Integrates a point cloud in W measured from o_W (LiDAR, stereo). Same errors.
  void integrate(const std::vector<Vec3>& points_W, const Vec3& o_W, double time);

  /// Runs the flowchart from the vehicle's state. Throws real::Error, nothing changed, on a
  /// non-finite state, a time earlier than the previous call's, a state beyond
  /// options().state_limits, a position outside the exploration volume, a start inside an
  /// obstacle, or, after the start, a position in a voxel the map does not hold free (inside a
  /// wall, or in space never seen): no trajectory from there keeps vehicle_radius clear, and
  /// the Explorer hands out none. A far-off position in free space is not an error: the plan
  /// starts from it (an estimator's jump, Trigger::Discontinuity).
  PlanResult plan(const FlatState& state);

  /// The trajectory to fly (empty before the first plan()).
  const Trajectory& trajectory() const;

  /// The host's estimator corrected past poses (e.g. its own loop closure): moves the graph's
  /// nodes to `corrections` and re-checks their edges. With `past` (and options().reanchor
  /// enabled, the default) the map follows too: every frame is filed under a map anchor, the
  /// body pose where a stretch of frames began (a new one every reanchor.anchor_spacing or
  /// anchor_yaw, like a VIO keyframe); each anchor is moved to past(its time, its pose) and the
  /// map is rebuilt with every frame carried by its anchor. Without `past` the map stays as it
  /// is. The next plan() replans from the state it is given. Throws real::Error, nothing
  /// changed, on an unknown node index, a non-finite pose, or a non-finite or non-rigid pose
  /// returned by `past`.
  void correctPoses(const std::vector<NodePoseCorrection>& corrections, const PastPoseCorrection& past = {});

  /// Optional log callback (the library never prints).
  void setLogCallback(std::function<void(const std::string&)> log);

  ExplorerMode mode() const;
  const ExplorerOptions& options() const;
  const OccupancyMap& map() const;
  const PoseGraph& graph() const;
  const ExplorerDiagnostics& diagnostics() const;
  /// F_map cell centres (for drawing); dormant cells (DormantFrontierOptions) are not among them.
  std::vector<Vec3> frontierCells() const;
  /// The clusters of F_map (III.F) with their member cells (for drawing).
  const std::vector<FrontierCluster>& frontierClusters() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace real
