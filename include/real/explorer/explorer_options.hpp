#pragma once

#include <Eigen/Geometry>

#include "real/core/types.hpp"
#include "real/map/map_reanchoring.hpp"
#include "real/map/depth_image.hpp"
#include "real/map/dormant_frontier.hpp"
#include "real/map/frontier.hpp"
#include "real/map/frontier_clusters.hpp"
#include "real/map/occupancy_map.hpp"
#include "real/planning/escape.hpp"
#include "real/planning/global_planner.hpp"
#include "real/planning/graph_flight.hpp"
#include "real/planning/local_planner.hpp"
#include "real/planning/loop_closing.hpp"
#include "real/planning/pose_graph.hpp"
#include "real/trajectory/peacock_bank.hpp"

namespace real {

/// How the Explorer begins. At the first plan the vehicle's surroundings are unknown, and
/// unknown space is never clear, so no trajectory could be handed out. The Explorer declares
/// the voxels touched by the ball the vehicle physically occupies free (the vehicle is there,
/// so that space is empty — FUEL does the same for its take-off volume), then turns in place
/// once around at the yaw-rate limit so the camera sees all around before the first flight.
/// Neither step loosens the clearance rule: it is applied unchanged from the first trajectory on.
struct StartupOptions {
  /// [m] radius of the take-off ball declared free (only its Unknown voxels; 0 = none).
  /// Default: twice the vehicle radius. The camera cannot see the space just below and beside
  /// itself (a 67.5 deg vertical field of view at 1 m height first meets the floor 1.5 m
  /// ahead), yet the first trajectory's clearance ball reaches into it; the vehicle took off
  /// through that space, so it is empty.
  std::optional<double> free_radius;
  /// [rad] how far to turn in place before the first local plan (0 = none). 2 pi by default.
  double spin_angle = 6.283185307179586;

  void validate() const;
};

/// What the Explorer does where the paper's flowchart (Fig. 2) has no next step; all of it is
/// beyond the paper (docs/architecture.md, "Data flow" and "Abort of a global flight").
struct RecoveryOptions {
  /// [-] turns in place towards open space in a row (at rest, no clear local step) before the
  /// global planner is asked.
  int turns_before_global = 2;
  /// [cells] a heading is worth that turn only when a clear entry of the fan placed at it is the
  /// nearest end (eq. 5's n_f) for at least this many of the frontier cells within r_max.
  /// 0 (default): any clear entry will do, so the vehicle also turns where no frontier is near
  /// and asks the global planner only after the turns. 20 measured faster but left a run short
  /// of the known volume (docs/performance.md, "Defaults chosen by whole-run measurement").
  int turn_min_frontier = 0;
  /// [-] headings the Peacock fan is tried at for that turn, evenly round the current one.
  int turn_headings = 8;
  /// With the leading yaw (HeadingMode::Lead): instead of turning in place to the best of those
  /// headings and planning there, fly the best step of the fan placed at it at once, the yaw
  /// turning towards the step's end on the way (PeacockBank::placeFrom with a fan yaw). The
  /// step is checked clear as every other; the turn in place stays the fallback. Off: it
  /// measured no faster and collided twice in ten drift runs at 2.5 m/s (docs/performance.md,
  /// "Defaults chosen by whole-run measurement"). validate() refuses it with another heading.
  bool turn_in_flight = false;
  /// At rest with new frontier in view and no clear local step (eq. 5's Lambda all zero: a
  /// corridor's end wall ahead, the side branch of a junction barely seen), move straight
  /// towards that frontier first, at the vehicle's height, as far as the way is clear with the
  /// trajectories' clearance (up to the step length, stopping approach_standoff short of the
  /// cell), and plan there. Without it the turn towards open space scored every frontier cell
  /// within r_max and chose the corridor flown in through as often as the branch, and a
  /// pittsburgh_mine run went back and forth between a junction and the drift behind it for
  /// 100 s. Off: over whole runs it measured within the noise in small_maze and a little
  /// ahead in the mine, not clearly (docs/architecture.md, "Approaching new frontier").
  bool approach_frontier = false;
  /// [-] such moves in a row (without a local step in between) before the turn and the global
  /// planner are asked.
  int approaches_before_turn = 2;
  /// [m] shortest approach worth flying.
  double approach_min_length = 0.5;
  /// [m] an approach ends at least this far (horizontally) from the frontier cell it heads for.
  double approach_standoff = 1.0;
  /// [rad] the turn in place made while waiting for the map to change (no reachable cluster,
  /// a graph cut off from the vehicle, a flight with nothing clear).
  double wait_turn = 1.0;
  /// [rad] at most this much is turned in such waits in a row; after that the vehicle hovers
  /// without turning until a plan hands out anything else. A whole turn has shown everything
  /// there is to see from the spot, and under drift every turn in place moves the estimate
  /// (yawing is what makes a visual estimator drift, III.G): a vehicle that turned for a minute
  /// in a mine drift walked into the floor with 3.9 m of pose error. A very large value (1e9)
  /// turns the bound off.
  double max_hold_turn = 6.283185307179586;
  /// [m] clearance above vehicle_radius an escape move aims for: more than the 0.0515 m that
  /// isTrajectoryClear adds at its 0.1 m sample spacing, so trajectories from its end pass.
  double escape_margin = 0.06;
  /// [-] global plans in a row that may repair the graph (re-join it towards clusters paired
  /// with nodes out of reach, or bridge to a view of clusters no node sees) before "no
  /// reachable cluster" is believed.
  int graph_repairs = 3;
  /// [-] rounds that give the clusters given up (max_cluster_visits) another chance before
  /// exploration is finished (beyond the paper). A cluster is given up after flights to it that
  /// saw nothing new, often because the local planner could not start at the flight's goal (a
  /// drift's mouth 7 m away, a side branch too narrow for the bank's steps) or because a path
  /// was blocked for a while; at the end of the run that is not known to hold any more. A
  /// round starts the visit counts again, and from the first round on the slowing bank
  /// (ExplorerOptions::slow_step_ratio, half-length steps when that is 0) is tried at rest where
  /// no step of the bank is clear, before the recovery moves. Until then a run is the same as
  /// with 0, which finishes as soon as only given-up clusters are left (docs/architecture.md,
  /// "Another round for given-up clusters").
  int given_up_rounds = 1;
  /// [m] two cluster centres this close are the same cluster for max_cluster_visits.
  double same_cluster_distance = 1.5;
  /// [m] the graph bridge (a search of the map for a bent way between parts of the graph) stops
  /// at a voxel with a clear edge of at most this length to a node of the part it looks for.
  double bridge_join_distance = 2.0;
  /// [m] the bridge to a view of clusters no node sees stops at a voxel that sees one of their
  /// cells at most this far away (through the global planner's sight_radius).
  double bridge_view_distance = 2.0;

  /// Throws real::Error naming the field and its value.
  void validate() const;
};

/// What Explorer::plan() accepts as the vehicle's state (beyond the paper). Each plan re-solves
/// Peacock steps, a brake or a graph flight from the state, whose length and samples grow with
/// its speed, acceleration and jerk. A state far beyond anything the vehicle flies (an
/// estimator glitch, a unit mix-up) is refused with real::Error naming the field and the value,
/// nothing changed. Within the limits a plan's memory is bounded: a few MB from any state the
/// Explorer flies, up to about 100 MB and 1 s at the limits (a fan re-solved from a 1e5 m/s^3
/// jerk is kilometres long; lower max_jerk if that is too much). The defaults lie far above the
/// Explorer's own trajectories, which a host feeding back its setpoint hands in: measured in
/// test rooms, 1.02 v_max, 11 m/s^2, 93 m/s^3 at v_max 1.5 m/s; 1.66 v_max, 126 m/s^2,
/// 1.1e4 m/s^3 at 3.5 m/s; yaw rates up to yaw_rate_max.
struct StateLimitOptions {
  double speed_ratio = 4.0;          ///< [-] |v| <= speed_ratio v_max
  double yaw_rate_ratio = 4.0;       ///< [-] |yaw_rate| <= yaw_rate_ratio yaw_rate_max
  double max_acceleration = 1000.0;  ///< [m/s^2] |a| (about 100 g)
  double max_jerk = 1.0e5;           ///< [m/s^3] |j|

  /// Throws real::Error naming the field and its value unless each is > 0 and finite.
  void validate() const;
};

/// Every option of the Explorer. The vehicle-wide values at the top are copied into the module
/// options by ExplorerOptions::resolved() (they win over what the module structs hold), so a
/// host sets v_max, the radius or r_max in one place. Defaults are the paper's Table I
/// (small-scale map).
struct ExplorerOptions {
  /// [m/s] the largest v_max validate() accepts, far beyond any multirotor; a scenario's speeds
  /// and real-explore's --vmax are held to it as well.
  static constexpr double kMaxSpeed = 20.0;
  /// [rad] the default first-step yaw spread with HeadingMode::Lead, if half the FoV allows.
  static constexpr double kLeadYawSpread = 0.6;

  Aabb bounds;                        ///< [m] the exploration volume V (required)
  double v_max = 1.5;                 ///< [m/s] v_max, in (0, kMaxSpeed]
  double yaw_rate_max = 1.0;          ///< [rad/s] psi_dot_max
  /// [rad/s^2] yaw acceleration limit of the local steps' leading yaw (HeadingMode::Lead); the
  /// hover turn's 3.75 rad/s^2 (Trajectory::hoverTurn)
  double yaw_acceleration_max = 3.75;
  /// How a local step turns the camera. Lead (default): the yaw is its own profile within
  /// yaw_rate_max and yaw_acceleration_max, turning towards where the step ends, so the first-
  /// step fan is limited by the FoV, not by the yaw rate, and a corridor corner can be turned
  /// without a stop (docs/architecture.md, "Heading"). FollowVelocity: the paper's eq. 4, yaw
  /// locked to the velocity heading (docs/paper-literal.yaml sets it with the paper's fan).
  HeadingMode heading = HeadingMode::Lead;
  double vehicle_radius = 0.4;        ///< [m] clearance kept by every trajectory
  double max_range = 6.0;             ///< [m] r_max: sensor range and longest graph edge
  /// [m] l_traj of each Peacock step, as asked for. Both steps of the fan, and the clearance
  /// at the second's end, must lie within what the camera has just seen (III.D-E): a second
  /// step reaching into the unknown beyond the range is never clear, and without a clear entry
  /// local exploration never moves. So the step flown (peacock.trajectory_length after
  /// resolved(), also the braking distance) is at most
  /// (camera range - vehicle_radius - resolution) / 2. Table I's pairs (r_max, l_traj) = (6,
  /// 2.5) and (8, 3.5) lie within it; a 4 m camera flies 1.65 m steps, a 3 m one 1.15 m.
  double trajectory_length = 2.5;
  double resolution = 0.3;            ///< [m] voxel edge rho_oct
  /// The depth camera. Its frame C is the optical frame (depth_image.hpp).
  PinholeCamera camera = PinholeCamera::fromFov(1.5707963267948966, 1.1780972450961724, 160, 120, 6.0);
  /// Camera pose in the body frame B (x forward, y left, z up): forward-looking by default.
  Eigen::Isometry3d T_BC = defaultCameraMount();

  bool loop_closing = true;           ///< active loop-closing (III.G); false = "Ours w/o LC"
  bool return_home = false;           ///< fly back to the first node when exploration ends
  /// [m] a host state further than this from the current trajectory at its time is a
  /// discontinuity (e.g. an estimator correction): the next plan starts from the state given.
  double tracking_tolerance = 0.3;
  /// [-] when, as a fraction of the first Peacock step's duration, the next local plan is due.
  /// 1 replans when the step ends, as in the paper; smaller reacts sooner to new frontier.
  double replan_fraction = 1.0;
  /// [s] a local trajectory flies on straight at its first step's end velocity for this long
  /// before it brakes (>= 0). The next plan is due at the step's end, but a host calls plan()
  /// on its own clock, up to one period later: within this cruise that plan still starts from
  /// the step's end state (v_max, no acceleration or jerk), the start state the Peacock speed
  /// bound holds for. 0.1 s covers a 10 Hz planning loop (the simulator's step is 0.02 s).
  double cruise_after_step = 0.1;
  /// [-] the slowing step (beyond the paper): when no first step of the bank is clear while
  /// the vehicle moves (Blocked or CollisionAhead, typically a corner the fan cannot turn at
  /// v_max), a second bank whose steps are this fraction as long and end this fraction as fast
  /// is placed at the same state and scored the same way (eq. 5) before global planning is
  /// asked. A step of half the length turns the same angle in half the distance, and the next
  /// plan starts slower. In [0, 1); 0: off (the paper's rule: go global), since 0.5 measured
  /// no faster (docs/performance.md, "Defaults chosen by whole-run measurement").
  double slow_step_ratio = 0.0;
  /// Also try the slowing step at rest (slow_step_ratio > 0; ignored otherwise): where no
  /// first step of the bank is clear from rest (a global flight ended at a junction facing a
  /// side branch too narrow for the bank's steps), the shorter steps of the slowing bank are
  /// scored before the recovery moves (escape, approach, turn in place) and global planning.
  /// false (default): only while moving, as slow_step_ratio alone. Off because it ended some
  /// small-maze runs with drift early, below 0.97 known, though it explored the mine with
  /// perfect odometry much faster (docs/architecture.md, "Slowing steps from rest").
  bool slow_step_at_rest = false;
  /// [s] period of the checks made during a global or loop-closing flight (abort test,
  /// re-check of the remaining path).
  double global_check_period = 0.5;
  /// [cells] new frontier seen during a global flight that aborts it back to local
  /// exploration (III.F). Fewer new cells than this are noise at the edge of known space.
  int abort_new_frontier = 8;
  /// Whether F_new, the new frontier the planners act on (the gain Γ of eq. 5, the Blocked and
  /// dead-end triggers, the abort test of III.F), holds only frontier cells that were Unknown
  /// before the frame (FrontierUpdate::discovered). With drift, a frame taken in space already
  /// flown re-labels wall voxels free and a re-anchored map moves voxels, and those cells enter
  /// F_map again without anything new being seen: counted as new, they aborted flights and
  /// drew local steps back into explored corridors. false: every cell that entered F_map
  /// (FrontierUpdate::F_new), the paper's literal reading. F_map and the clusters are the same
  /// either way (docs/architecture.md, "New frontier under drift").
  bool new_frontier_unknown_only = true;
  /// Whether a global or return-home flight cut by a pose correction (correctPoses) flies on
  /// to the same goal node: a new graph path and flight from the corrected state (III.F-H),
  /// rather than local exploration from there. Under drift the estimator closes a loop every
  /// few seconds, and two thirds of a small_maze run's closures came during a graph flight, which
  /// each ended. false: the flight ends and local exploration plans from the corrected state.
  /// A loop-closing flight ends either way: a correction during it is what it flew for.
  bool resume_after_correction = true;
  /// Whether the trajectory being flown is carried through a pose correction (correctPoses
  /// with a PastPoseCorrection): moved rigidly with the correction of its end time (the newest
  /// keyframe's), and flown on when the host's corrected state is on it and what is left of it
  /// is clear in the corrected map; nothing is replanned then. false: every correction drops
  /// the trajectory and plans again from the corrected state (Trigger::Discontinuity).
  bool carry_through_correction = false;
  /// Whether the global planner pairs a cluster first with nodes that have it within the
  /// camera's view: global.sight_elevation_limit, unless set, becomes half the camera's vertical
  /// FoV less the pitch of its optical axis (T_BC). Frontier on the floor or the ceiling is in
  /// line of sight from the node right above or below it but outside a level camera's view;
  /// the flight there saw nothing (docs/architecture.md, "Pairing within the camera's view").
  bool pair_within_view = false;
  /// [cells] extension for tunnel networks (not in the paper): a new-frontier abort whose best
  /// local step leads away from the global flight (its end more than 90 degrees off the
  /// flight's direction one Peacock step ahead) is made only when at least this many F_new
  /// cells are nearest that step's end (n_f of eq. 5); otherwise the flight goes on. 0
  /// (default) aborts into any step, as the paper does; 20 suits a mine's 3 m drifts and costs
  /// the small maze time (docs/performance.md, "Defaults chosen by whole-run measurement").
  int abort_back_min_cells = 0;
  /// [cells] clusters smaller than this are not global targets, and do not keep exploration
  /// from finishing: the last percent of a run was spent flying to slivers of a few cells under
  /// the ceiling or over the floor, re-created by loop corrections (docs/performance.md,
  /// "Defaults chosen by whole-run measurement").
  int min_cluster_size = 12;
  /// [voxels] beyond the paper: a cluster smaller than `large_cluster_size` is a global target
  /// only when at least this many Unknown voxels of V have their centre within
  /// `unknown_probe_radius` of its centre (MapView::unknownWithin). A thin sliver over the floor
  /// or under the top of V borders a layer of unknown voxels one thick; a small cluster in a
  /// doorway borders the room behind it. On small_maze the last 10 % of the known volume took
  /// half a run, and in one run half of the global flights went to such slivers
  /// (docs/architecture.md, "Small clusters"). 0: off, every cluster of min_cluster_size is a
  /// target.
  int small_cluster_min_unknown = 45;
  int large_cluster_size = 40;        ///< [cells] clusters this large are always targets
  double unknown_probe_radius = 1.5;  ///< [m] ball round a small cluster's centre
  /// [-] about how many of a cluster's cells, spread over it, are handed to the global planner
  /// as sight points (FrontierTarget::sight_points_W) for pairing a cluster whose centre no
  /// node sees.
  int cluster_sight_points = 12;
  /// A cluster whose paired node was reached this many times (or whose path had no clear
  /// trajectory) is given up (its frontier cannot be seen from the graph), until the graph has
  /// a node at least graph.node_spacing nearer to it than at the last visit: then it is a
  /// candidate again. (A give-up used to be for ever; in the maze that left whole clusters in
  /// the west unexplored after two failed attempts early on.)
  int max_cluster_visits = 2;

  StartupOptions startup;
  OccupancyMapOptions map;            ///< bounds, resolution and max_range are overwritten
  /// Whether the map follows correctPoses (on by default; beyond the paper, see
  /// docs/architecture.md "Map re-anchoring").
  MapReanchorOptions reanchor;
  FrontierClusterOptions clusters;
  /// Frontier cells that depth frames show cannot be resolved sleep until their neighbourhood
  /// changes (on by default; beyond the paper, docs/architecture.md "Dormant frontier"). Only
  /// depth images feed it: a point cloud carries no per-pixel "surface before u".
  DormantFrontierOptions dormant_frontier;
  /// Peacock options; v_max, trajectory_length (the step flown, see trajectory_length),
  /// yaw_rate_max and the FoV are overwritten.
  /// The second-step fan defaults to +-1.2 rad: second steps are only checked, never flown
  /// (III.D), so a wide fan lets the score see a corridor turning a corner ahead.
  PeacockOptions peacock = widePeacock();
  /// [rad] first-step yaw spread; unset = kLeadYawSpread (within half the horizontal FoV) with
  /// heading Lead, and with FollowVelocity the widest (<= 0.6 rad, in 0.05 steps) whose
  /// outermost first step keeps yaw_rate_max at v_max (PeacockOptions::validate decides).
  std::optional<double> peacock_yaw_spread;
  LocalPlannerOptions local;          ///< vehicle_radius, yaw_rate_max overwritten
  PoseGraphOptions graph;             ///< r_max, vehicle_radius overwritten
  GlobalPlannerOptions global;       ///< eq. 6 and the pairing of clusters with nodes
  /// How every graph path is flown (global, loop-closing, return home; III.H, eq. 10);
  /// vehicle_radius, yaw_rate_max, refinement.v_max and max_braking_distance (= the step
  /// flown, peacock.trajectory_length) are overwritten.
  GraphFlightOptions flight;
  /// The recovery move when a frame labels a voxel inside the vehicle's ball occupied.
  EscapeOptions escape;
  RecoveryOptions recovery;
  /// The states plan() accepts; a state beyond them is refused.
  StateLimitOptions state_limits;
  LoopClosingOptions loop;            ///< enabled, r_max and v_max overwritten

  static PeacockOptions widePeacock() {
    PeacockOptions p;
    p.second_yaw_spread = 1.2;
    return p;
  }

  static Eigen::Isometry3d defaultCameraMount() {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = rotationBodyFromOptical();
    return T;
  }

  /// A copy with the vehicle-wide values written into every module's options.
  ExplorerOptions resolved() const;

  /// Throws real::Error naming the first invalid field ("ExplorerOptions.v_max must be > 0,
  /// got -1"), including the module options after resolution.
  void validate() const;
};

}  // namespace real
