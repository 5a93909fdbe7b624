#include "real/planning/graph_flight.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include "real/planning/trajectory_check.hpp"
#include "real/trajectory/detail/derivative_bound.hpp"
#include "real/trajectory/detail/heading_limit.hpp"
#include "real/trajectory/min_snap_segment.hpp"

namespace real {

namespace {

constexpr double kSettleDuration = 0.1;  ///< [s] see settle()

/// At rest to the precision Trajectory::append demands, so a hover can follow or precede.
/// [m] the shortest stop-and-go leg flown (the clearance margin of clearanceRadius).
constexpr double kMinLeg = 1e-3;

bool exactlyAtRest(const FlatState& s) {
  return s.v_W.norm() <= 1e-9 && s.a_W.norm() <= 1e-9 && s.j_W.norm() <= 1e-9;
}

/// Trajectory::append and appendYawTurn demand rest to 1e-6, but a brake or a refinement ends
/// at rest only up to rounding of its polynomial (|j| ~ 1e-6 after long segments). A short
/// minimum-snap settle from the exact end state to rest where it is makes the end exact; it
/// moves by far less than the 1 mm margin of clearanceRadius, so it stays inside the balls
/// already checked there.
bool settle(Trajectory& t) {
  const FlatState end = t.endState();  // exactly what append() compares the settle with
  if (exactlyAtRest(end)) return true;
  // Anything more than rounding is not a stop: the caller treats the candidate as failed.
  if (std::max({end.v_W.norm(), end.a_W.norm(), end.j_W.norm()}) >= 1e-4) return false;
  BoundaryState<3> from, to = BoundaryState<3>::Zero();
  from << end.p_W.transpose(), end.v_W.transpose(), end.a_W.transpose(), end.j_W.transpose();
  to.row(0) = end.p_W.transpose();
  t.append(minSnapSegment<3>(from, to, kSettleDuration), YawPlan::followVelocity(end.yaw));
  return true;
}

/// What refineFrom says besides the refinement.
struct RefineReport {
  bool too_fast = false;           ///< clear, but above speed_factor v_max or max_acceleration
  double peak_speed = 0.0;         ///< [m/s] speed bound of the last solve (0: none was clear)
  double peak_acceleration = 0.0;  ///< [m/s^2] its acceleration bound
  double leave_yaw = 0.0;          ///< [rad] the heading the flight leaves in (when Found)
};

/// The refinement of `waypoints_W` from `start`, turned on arrival to final_yaw. From rest the
/// vehicle first turns in place to the heading the refined curve leaves in (turn_before_departure),
/// and the yaw follows the velocity heading as far as yaw_rate_max allows (limitHeadingRate),
/// so it never jumps.
RefinementResult refineFrom(const MapView& map, const FlatState& start, const std::vector<Vec3>& waypoints_W,
                            double final_yaw, const GraphFlightOptions& o, RefineReport& report) {
  const PointPredicate clear = clearancePredicate(map, o.vehicle_radius, o.refinement.sample_spacing);
  RefinementOptions ro = o.refinement;
  RefinementResult r = refineTrajectory(start, waypoints_W, std::nullopt, clear, ro);
  // Stretch the time allocation while the speed bound overshoots (eq. 10 fixes mean speeds)
  // or, from rest, the acceleration bound exceeds max_acceleration. From rest this is an exact
  // time scaling of the same curve: the bounds (samples plus the Bernstein term at the same
  // relative instants) scale with it, speed as 1/k and acceleration as 1/k^2, so one stretch
  // brings both within. From a moving start the curve changes, and one that still overshoots
  // (a sharp reversal at speed) counts as failed, as does one beyond max_acceleration at once:
  // the caller brakes and refines from rest instead.
  const bool at_rest = exactlyAtRest(start);
  for (int k = 0; r.status == RefinementStatus::Found; ++k) {
    const double peak = detail::speedBound(r.trajectory);
    const double accel = detail::accelerationBound(r.trajectory);
    const bool violent = accel > o.max_acceleration;
    report.peak_speed = peak;
    report.peak_acceleration = accel;
    if (peak <= o.speed_factor * o.refinement.v_max && !violent) break;
    if (k == o.max_time_stretches || (violent && !at_rest)) {
      r.status = RefinementStatus::RepairFailed;
      r.trajectory = Trajectory(start.time);
      report.too_fast = true;
      return r;
    }
    ro.v_max /= std::max(peak / o.refinement.v_max, std::sqrt(accel / o.max_acceleration));
    r = refineTrajectory(start, waypoints_W, std::nullopt, clear, ro);
  }
  if (r.status != RefinementStatus::Found) return r;
  Trajectory t = std::move(r.trajectory);
  if (!settle(t)) {
    r.status = RefinementStatus::RepairFailed;
    r.trajectory = Trajectory(start.time);
    return r;
  }
  // The yaw keeps psi_dot_max: from rest it leaves along the curve's first heading (turned to
  // in place below, unless turn_before_departure is off); from a moving start it continues
  // the vehicle's yaw and yaw rate.
  const bool turn_first = at_rest && o.turn_before_departure;
  const double leave_yaw = turn_first ? t.sample(t.startTime()).yaw : start.yaw;
  report.leave_yaw = leave_yaw;
  t = detail::limitHeadingRate(t, o.yaw_rate_max, leave_yaw, at_rest ? 0.0 : start.yaw_rate).trajectory;
  if (turn_first && std::abs(wrapAngle(leave_yaw - start.yaw)) > 1e-6) {
    Trajectory turned = Trajectory::hoverTurn(start.p_W, start.yaw, leave_yaw, o.yaw_rate_max, start.time);
    turned.concatenate(t);
    t = std::move(turned);
  }
  if (o.turn_on_approach) {
    t.appendYawTurnOnApproach(final_yaw, o.yaw_rate_max);
  } else {
    t.appendYawTurn(final_yaw, o.yaw_rate_max);
  }
  r.trajectory = std::move(t);
  return r;
}

/// A new A* path from p_W to the goal node of `path` (the last of its nodes).
GraphPath rerouteFrom(const MapView& map, const PoseGraph& graph, const Vec3& p_W, const GraphPath& path) {
  return findPathFrom(graph, p_W, graph.connectPosition(map, p_W), path.nodes.back());
}

/// The brake `brake` (clear, from `start`) cut where its speed has fallen to k / (n + 1) of the
/// start's, k = n ... 1 (n = slow_down_steps), and the path re-routed from there and refined
/// from that moving state, appended; of those that refine, the one that arrives first. nullopt
/// when none does.
std::optional<RefinementResult> slowThenRefine(const MapView& map, const PoseGraph& graph, const FlatState& start,
                                               const Trajectory& brake, const GraphPath& path, double final_yaw,
                                               const GraphFlightOptions& o) {
  if (o.slow_down_steps <= 0 || path.nodes.empty()) return std::nullopt;
  const double v0 = start.v_W.norm();
  const double t0 = brake.startTime(), t1 = brake.endTime();
  constexpr int kSearchSamples = 200;  // the instant is found to half a percent of the brake
  double t = t0;
  std::optional<RefinementResult> best;
  for (int k = o.slow_down_steps; k >= 1; --k) {
    const double speed = v0 * k / (o.slow_down_steps + 1);
    while (t < t1 && brake.sample(t).v_W.norm() > speed) t += (t1 - t0) / kSearchSamples;
    if (!(t < t1)) break;
    Trajectory prefix = brake.slice(t0, t);
    const FlatState slowed = prefix.endState();
    const GraphPath route = rerouteFrom(map, graph, slowed.p_W, path);
    if (route.status != PathStatus::Found) continue;
    RefineReport report;
    RefinementResult r = refineFrom(map, slowed, route.waypoints_W, final_yaw, o, report);
    if (r.status != RefinementStatus::Found) continue;
    prefix.concatenate(r.trajectory);
    r.trajectory = std::move(prefix);
    if (!best || r.trajectory.endTime() < best->trajectory.endTime()) best = std::move(r);
  }
  return best;
}

void take(GraphFlightResult& flight, GraphFlightMethod method, RefinementResult&& r) {
  flight.status = GraphFlightStatus::Found;
  flight.method = method;
  flight.trajectory = std::move(r.trajectory);
  flight.waypoints_W = std::move(r.waypoints_W);
  flight.repair_iterations = r.repair_iterations;
}

}  // namespace

void GraphFlightOptions::validate() const {
  detail::requirePositive(vehicle_radius, "GraphFlightOptions.vehicle_radius");
  detail::requirePositive(yaw_rate_max, "GraphFlightOptions.yaw_rate_max");
  detail::requirePositive(max_braking_distance, "GraphFlightOptions.max_braking_distance");
  detail::requireInRange(speed_factor, 1.0, 2.0, "GraphFlightOptions.speed_factor", "", true);
  detail::requirePositive(leg_acceleration_max, "GraphFlightOptions.leg_acceleration_max");
  detail::requirePositive(max_acceleration, "GraphFlightOptions.max_acceleration");
  detail::require(slow_down_steps >= 0 && slow_down_steps <= 10,
                  "GraphFlightOptions.slow_down_steps must be in [0, 10], got " + std::to_string(slow_down_steps));
  detail::require(max_time_stretches >= 0, "GraphFlightOptions.max_time_stretches must be >= 0, got " +
                                               std::to_string(max_time_stretches));
  refinement.validate();
  braking.validate();
}

const char* toString(GraphFlightStatus status) {
  switch (status) {
    case GraphFlightStatus::Found: return "found";
    case GraphFlightStatus::NoClearTrajectory: return "no-clear-trajectory";
  }
  return "unknown";
}

const char* toString(GraphFlightMethod method) {
  switch (method) {
    case GraphFlightMethod::Refined: return "refined";
    case GraphFlightMethod::SlowedThenRefined: return "slowed-then-refined";
    case GraphFlightMethod::BrakedThenRefined: return "braked-then-refined";
    case GraphFlightMethod::StopAndGo: return "stop-and-go";
  }
  return "unknown";
}

std::string describe(const GraphFlightResult& flight) {
  const auto first = [&]() -> std::string {
    if (flight.first_too_fast) {
      return "faster than speed_factor v_max or above max_acceleration: peak " +
             detail::toString(flight.first_peak_speed) + " m/s, " + detail::toString(flight.first_peak_acceleration) +
             " m/s^2";
    }
    switch (flight.first_attempt) {
      case RefinementStatus::Found: return "ok";
      case RefinementStatus::AlreadyThere: return "already there";
      case RefinementStatus::PathBlocked: return "path blocked";
      case RefinementStatus::RepairFailed: return "corner-cut repair failed";
    }
    return "unknown";
  };
  const std::string points = std::to_string(flight.waypoints_W.size()) + " waypoints, " +
                             std::to_string(flight.repair_iterations) + " repair rounds";
  if (flight.status == GraphFlightStatus::NoClearTrajectory) {
    return std::string("no clear refinement (") + first() + "), no clear brake or stop-and-go flight";
  }
  switch (flight.method) {
    case GraphFlightMethod::Refined: return "refined from the current state (" + points + ")";
    case GraphFlightMethod::SlowedThenRefined:
      return std::string("refinement from the moving state failed (") + first() +
             "): slowing down, then refined from the slower state (" + points + ")";
    case GraphFlightMethod::BrakedThenRefined:
      return std::string("refinement from the moving state failed (") + first() +
             "): braking, then refined from rest (" + points + ")";
    case GraphFlightMethod::StopAndGo:
      return std::string("no clear refinement (") + first() + "): stop-and-go along the graph edges";
  }
  return "unknown";
}

Trajectory stopAndGoTrajectory(const FlatState& rest, const std::vector<Vec3>& waypoints_W, double final_yaw,
                               double v_max, double yaw_rate_max, double leg_acceleration_max) {
  Trajectory t(rest.time);
  double yaw = rest.yaw;
  Vec3 a = rest.p_W;
  for (const Vec3& b : waypoints_W) {
    const Vec3 d = b - a;
    const double length = d.norm();
    // A leg within the 1 mm clearance margin is not flown: a rest-to-rest segment over it would
    // last microseconds, and its end state would be rounding noise rather than rest.
    if (length <= kMinLeg) continue;
    if (std::hypot(d.x(), d.y()) > 1e-6) {
      const double heading = std::atan2(d.y(), d.x());
      t.concatenate(Trajectory::hoverTurn(a, yaw, heading, yaw_rate_max, t.endTime()));
      yaw = heading;
    }
    t.append(restToRestSegment<3>(a, b, restToRestDuration(length, v_max, leg_acceleration_max)),
             YawPlan::followVelocity(yaw));
    a = b;
  }
  t.concatenate(Trajectory::hoverTurn(a, yaw, final_yaw, yaw_rate_max, t.endTime()));
  if (t.empty()) t = Trajectory::hover(a, yaw, rest.time);
  return t;
}

GraphFlightResult planGraphFlight(const MapView& map, const PoseGraph& graph, const FlatState& start,
                            const GraphPath& path, double final_yaw, const GraphFlightOptions& options) {
  options.validate();
  start.validate("planGraphFlight start");
  detail::requireFinite(final_yaw, "planGraphFlight final_yaw");
  detail::require(path.status == PathStatus::Found && !path.waypoints_W.empty(),
                  "planGraphFlight path must be Found and hold waypoints");
  GraphFlightResult flight;

  // 1. One refinement from the state the vehicle is in (eq. 10).
  RefineReport first_report;
  RefinementResult first = refineFrom(map, start, path.waypoints_W, final_yaw, options, first_report);
  flight.first_attempt = first.status;
  flight.first_too_fast = first_report.too_fast;
  flight.first_peak_speed = first_report.peak_speed;
  flight.first_peak_acceleration = first_report.peak_acceleration;
  if (first.status == RefinementStatus::Found) {
    take(flight, GraphFlightMethod::Refined, std::move(first));
    return flight;
  }
  if (first.status == RefinementStatus::AlreadyThere && exactlyAtRest(start)) {
    flight.status = GraphFlightStatus::Found;
    flight.method = GraphFlightMethod::Refined;
    flight.trajectory = stopAndGoTrajectory(start, {}, final_yaw, options.refinement.v_max, options.yaw_rate_max,
                                            options.leg_acceleration_max);
    flight.waypoints_W = {start.p_W};
    return flight;
  }

  // 2. Brake (when moving): refine from a state on the brake where the vehicle has slowed
  // down, else re-route from the rest point and refine from rest.
  Trajectory prefix(start.time);
  FlatState rest = start;
  GraphPath route = path;
  const bool moving = !exactlyAtRest(start);
  if (moving) {
    const BrakingResult b = planBraking(start, options.max_braking_distance, options.braking);
    if (b.status != BrakingStatus::Found ||
        !isTrajectoryClear(map, b.trajectory, options.vehicle_radius, options.refinement.sample_spacing)) {
      return flight;
    }
    // A slowed flight is taken unless the one from rest arrives sooner (a reversal from
    // speed can swing wide and, stretched for the speed bound as a whole, fly slower).
    std::optional<RefinementResult> slowed = slowThenRefine(map, graph, start, b.trajectory, path, final_yaw, options);
    const auto takeSlowed = [&] {
      take(flight, GraphFlightMethod::SlowedThenRefined, std::move(*slowed));
      return std::move(flight);  // returned at once by the caller
    };
    prefix = b.trajectory;
    if (!settle(prefix)) return slowed ? takeSlowed() : flight;
    rest = prefix.endState();
    rest.v_W.setZero();
    rest.a_W.setZero();
    rest.j_W.setZero();
    route = path.nodes.empty() ? GraphPath{} : rerouteFrom(map, graph, rest.p_W, path);
    if (route.status != PathStatus::Found) return slowed ? takeSlowed() : flight;
    RefineReport report;
    RefinementResult second = refineFrom(map, rest, route.waypoints_W, final_yaw, options, report);
    const double leave_yaw = report.leave_yaw;
    if (second.status == RefinementStatus::Found && options.turn_while_braking && options.turn_before_departure &&
        std::abs(wrapAngle(leave_yaw - rest.yaw)) > 1e-6) {
      // The same brake and the same curve (a refinement from rest does not depend on the yaw
      // it starts with); the turn to the leaving heading begins on the brake.
      Trajectory turning = prefix;
      turning.appendYawTurnOnApproach(leave_yaw, options.yaw_rate_max);
      FlatState turned = rest;
      turned.yaw = turning.endState().yaw;
      RefinementResult again = refineFrom(map, turned, route.waypoints_W, final_yaw, options, report);
      if (again.status == RefinementStatus::Found) {
        prefix = std::move(turning);
        second = std::move(again);
      }
    }
    if (second.status == RefinementStatus::Found || second.status == RefinementStatus::AlreadyThere) {
      Trajectory t = prefix;
      if (second.status == RefinementStatus::Found) {
        t.concatenate(second.trajectory);
      } else {
        t.appendYawTurn(final_yaw, options.yaw_rate_max);
      }
      if (slowed && slowed->trajectory.endTime() <= t.endTime()) return takeSlowed();
      second.trajectory = std::move(t);
      take(flight, GraphFlightMethod::BrakedThenRefined, std::move(second));
      return flight;
    }
    if (slowed) return takeSlowed();
  }

  // 3. Stop and go along the straight edges, from rest.
  Trajectory t = prefix;
  const Trajectory edges =
      stopAndGoTrajectory(rest, route.waypoints_W, final_yaw, options.refinement.v_max, options.yaw_rate_max,
                          options.leg_acceleration_max);
  if (!isTrajectoryClear(map, edges, options.vehicle_radius, options.refinement.sample_spacing)) return flight;
  t.concatenate(edges);
  flight.status = GraphFlightStatus::Found;
  flight.method = GraphFlightMethod::StopAndGo;
  flight.trajectory = std::move(t);
  flight.waypoints_W = route.waypoints_W;
  return flight;
}

}  // namespace real
