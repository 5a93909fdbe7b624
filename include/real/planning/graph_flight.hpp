#pragma once

#include <string>
#include <vector>

#include "real/core/types.hpp"
#include "real/map/map_view.hpp"
#include "real/planning/astar.hpp"
#include "real/planning/pose_graph.hpp"
#include "real/trajectory/braking.hpp"
#include "real/trajectory/refinement.hpp"
#include "real/trajectory/trajectory.hpp"

namespace real {

/// Options of flying a graph path: the global (III.F), loop-closing (III.G) and return-home
/// flights, all refined the same way (III.H, eq. 10).
struct GraphFlightOptions {
  /// [m] clearance kept by every sample: a ball of vehicle_radius + sample_spacing / 2 (plus
  /// margin, clearanceRadius in trajectory_check.hpp) must be known free.
  double vehicle_radius = 0.4;
  /// [rad/s] psi_dot_max: the turns in place, and the yaw of every flight (its heading is
  /// held to it by limitHeadingRate, the yaw lagging the velocity in sharp corners)
  double yaw_rate_max = 1.0;
  double max_braking_distance = 2.5;  ///< [m] longest fallback stop (the Peacock step l_traj)
  RefinementOptions refinement;       ///< v_max of eq. 10, sample spacing, repair rounds
  /// [-] eq. 10 sets every interior segment's MEAN speed to v_max; the minimum-snap curve
  /// through fixed points peaks above it on long segments (by ~30 % at worst in our tests).
  /// When a rigorous bound on the speed (detail::speedBound over every piece) exceeds
  /// speed_factor * v_max, the segment times are stretched by the overshoot and the problem
  /// solved again (at most max_time_stretches times; from rest that is an exact time scaling,
  /// from a moving start a curve still too fast counts as failed). The default is the
  /// guarantee of local steps (PeacockOptions::max_speed_ratio).
  double speed_factor = 1.02;
  /// [m/s^2] a rigorous bound on the refined flight's acceleration (detail::accelerationBound)
  /// above this stretches a flight from rest like the speed bound, and fails one from a
  /// moving start (it brakes and refines from rest instead). Eq. 10 times segments by their
  /// length: a path whose first node lies centimetres from a moving vehicle was flown to rest
  /// there within 60 ms, 40-80 m/s^2 (small_maze with drift). The default, 2 g, is above
  /// anything else the Explorer flies at the paper's speeds.
  double max_acceleration = 20.0;
  int max_time_stretches = 3;         ///< [-] re-solves allowed for the speed bound
  BrakingOptions braking;             ///< the fallback stop
  /// [m/s^2] peak acceleration of each stop-and-go leg (GraphFlightMethod::StopAndGo): a leg
  /// takes the longer of the time that peaks at v_max and the time that peaks at this. Timed
  /// by v_max alone, the centimetre legs between nearby nodes peaked at 30-58 m/s^2.
  double leg_acceleration_max = 4.0;
  /// Start the turn to the target yaw on the refined flight's last segment, within
  /// yaw_rate_max (Trajectory::appendYawTurnOnApproach; III.G matches the node's yaw while
  /// flying), and turn in place only for what is left. false (default): the whole turn is in
  /// place on arrival; it measured neutral (docs/performance.md, "Defaults chosen by whole-run
  /// measurement").
  bool turn_on_approach = false;
  /// From rest, turn in place to the heading the refined curve leaves in before flying
  /// (default). false: leave at once with the current yaw, which then turns towards the
  /// heading in flight within yaw_rate_max (limitHeadingRate); the vehicle flies sideways
  /// until it has, through the known free space the flight was checked in. On by default
  /// because leaving at once measured slower (docs/performance.md, "Defaults chosen by
  /// whole-run measurement").
  bool turn_before_departure = true;
  /// When the flight brakes first (GraphFlightMethod::BrakedThenRefined) and turns in place
  /// before departing (turn_before_departure): start that turn while braking, within
  /// yaw_rate_max (Trajectory::appendYawTurnOnApproach on the brake), so only what is left is
  /// turned at rest. The positions are the brake's and the refinement's as without it, so every
  /// clearance check holds unchanged; only the camera turns earlier, over space the brake was
  /// checked clear in. Off: it measured within the noise (docs/performance.md, "Defaults
  /// chosen by whole-run measurement"); a brake from v_max is too short for much of a half turn.
  bool turn_while_braking = false;
  /// When the refinement from a moving start fails (too fast, or a curve that cannot be
  /// repaired clear), also try slowing down instead of stopping: the fallback's brake
  /// (GraphFlightMethod::BrakedThenRefined) cut where its speed has fallen to k / (n + 1) of the
  /// start's, k = n ... 1 for n = slow_down_steps, and the path re-routed and refined from that
  /// moving state (GraphFlightMethod::SlowedThenRefined). Of these and the flight from rest,
  /// the one that arrives first is flown; a slowed reversal leaves without the turn in place,
  /// the yaw turning in flight within yaw_rate_max. 0 (default): off, the brake to rest as
  /// before. Measured on small_maze with drift (docs/performance.md, "Defaults chosen by
  /// whole-run measurement"): with 2, a third less rest and 8 % less exploration time at
  /// 1.5 m/s, but 5 % more at 2.5 m/s, so it is not the default.
  int slow_down_steps = 0;

  /// Throws real::Error naming the field and value.
  void validate() const;
};

/// Whether a flight along a graph path was found.
enum class GraphFlightStatus {
  Found,              ///< `trajectory` flies the path (GraphFlightResult::method says how)
  NoClearTrajectory,  ///< nothing clear was found; the trajectory is empty
};

/// | Method            | how planGraphFlight found the flight                                 |
/// |-------------------|----------------------------------------------------------------------|
/// | Refined           | one refinement (eq. 10) from the given state, moving or not          |
/// | SlowedThenRefined | that failed: slow down on the brake, re-route, refine from there     |
/// | BrakedThenRefined | that failed: brake to rest, re-route from the rest point, refine     |
/// | StopAndGo         | no clear refinement: each straight edge flown rest to rest, turning  |
/// |                   | in place at the corners (slow, but never leaves the checked edges)   |
enum class GraphFlightMethod { Refined, SlowedThenRefined, BrakedThenRefined, StopAndGo };

const char* toString(GraphFlightStatus status);
const char* toString(GraphFlightMethod method);

struct GraphFlightResult;

/// One sentence for a log: which of the steps of planGraphFlight gave the trajectory, and why
/// the refinement from the moving state failed when it did.
std::string describe(const GraphFlightResult& flight);

/// A flight along a graph path.
struct GraphFlightResult {
  GraphFlightStatus status = GraphFlightStatus::NoClearTrajectory;
  GraphFlightMethod method = GraphFlightMethod::Refined;  ///< how (when Found)
  /// Starts at start.time at the start's p, v, a, j (continuous with whatever the vehicle
  /// flies), passes the path's nodes, ends at rest at its last node turned to final_yaw.
  /// Every sample keeps vehicle_radius from occupied and unknown space.
  Trajectory trajectory;
  /// Outcome of the refinement from the given state (the first attempt).
  RefinementStatus first_attempt = RefinementStatus::RepairFailed;
  /// The first attempt was clear but stayed faster than speed_factor v_max (or was above
  /// max_acceleration) after
  /// max_time_stretches (first_attempt then reads RepairFailed).
  bool first_too_fast = false;
  /// [m/s], [m/s^2] the speed and acceleration bounds of the first attempt's last solve
  /// (detail::speedBound, detail::accelerationBound) when it was clear; 0 otherwise.
  double first_peak_speed = 0.0;
  double first_peak_acceleration = 0.0;
  /// Points the refined part passes: its start, the graph nodes, inserted midpoints.
  std::vector<Vec3> waypoints_W;
  int repair_iterations = 0;  ///< rounds of corner-cut repair of the refinement flown
};

/// The trajectory along a graph path `path` (waypoints from start.p_W, as findPathFrom gives
/// them) from the vehicle's state `start`, which may be moving, to rest at the last node,
/// turned to `final_yaw` (facing a cluster, eq. 9's psi of n_LC*, or the home yaw):
///  1. refineTrajectory from start's p, v, a, j (eq. 10) with a conservative point predicate
///     (clearancePredicate: known-free balls, unknown is never free); yaw follows velocity;
///     re-solved with longer segment times while the speed bound exceeds speed_factor v_max
///     (from a moving start it fails when it still does after max_time_stretches);
///  2. if that fails and the start moves: a clear brake (planBraking), a new A* path from the
///     rest point to the same goal node, and its refinement from rest appended; with
///     slow_down_steps > 0, also the brake cut where the speed has fallen to k /
///     (slow_down_steps + 1) of the start's and the refinement from that moving state along a
///     new A* path from there, and whichever of these flights arrives first is taken;
///  3. if that fails too: the stop-and-go flight along the (re-routed) path's straight edges.
/// Throws real::Error on invalid options, a non-finite state or final_yaw, or a path that is
/// not Found.
GraphFlightResult planGraphFlight(const MapView& map, const PoseGraph& graph, const FlatState& start,
                            const GraphPath& path, double final_yaw,
                            const GraphFlightOptions& options = {});

/// The stop-and-go flight from `rest` (at rest) along straight edges rest.p_W -> waypoints_W[0]
/// -> ... : turn in place to each edge's heading, a rest-to-rest minimum-snap segment along the
/// edge (it stays on the edge, so it is exactly as clear as the edge) whose speed peaks at
/// v_max and acceleration at leg_acceleration_max at most, then the turn to final_yaw. Legs up
/// to 1 mm long are skipped (the flight then ends up to 1 mm from the last waypoint). Not
/// checked against a map here.
Trajectory stopAndGoTrajectory(const FlatState& rest, const std::vector<Vec3>& waypoints_W,
                               double final_yaw, double v_max, double yaw_rate_max,
                               double leg_acceleration_max = GraphFlightOptions{}.leg_acceleration_max);

}  // namespace real
