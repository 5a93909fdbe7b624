// What the paper's flowchart leaves open (beyond the paper; docs/architecture.md): a turn
// towards open space, an escape from a ball no longer free, repairs of the graph, waiting for
// the map to change, and giving up on clusters that cannot be reached.
#include "explorer_impl.hpp"

#include <algorithm>
#include "real/planning/escape.hpp"
#include "real/planning/graph_flight.hpp"
#include "real/planning/trajectory_check.hpp"
#include "real/planning/detail/graph_bridge.hpp"

namespace real {

namespace {

detail::GraphBridgeOptions bridgeOptions(const ExplorerOptions& o) {
  detail::GraphBridgeOptions b;
  b.join_distance = o.recovery.bridge_join_distance;
  b.view_distance = o.recovery.bridge_view_distance;
  b.sight_radius = o.global.sight_radius;
  return b;
}

}  // namespace

/// At rest, the Peacock fan only covers the current heading. Before leaving local
/// exploration, try the fan at recovery.turn_headings - 1 other headings (by default every 45
/// degrees) against the frontier
/// cells within r_max, and turn in place to the best heading that has a clear entry. The turn
/// itself never leaves the vehicle's (checked) ball.
std::optional<PlanResult> Explorer::Impl::turnTowardsOpenSpace(const FlatState& s, Trigger why) {
  if (!map().isSphereFree(s.p_W, options.vehicle_radius)) return std::nullopt;
  std::vector<Vec3> nearby;
  for (const VoxelIndex& v : perception.frontier().cells()) {
    const Vec3 c = map().centerOf(v);
    if ((c - s.p_W).norm() <= options.max_range) nearby.push_back(c);
  }
  const FrontierInViewQuery anything = [] { return true; };
  // In flight (validate() allows it with the leading yaw only): the fan at each heading is
  // placed from the state itself, whose yaw turns on the way; the best one is kept to fly.
  const bool in_flight = options.recovery.turn_in_flight;
  double best_score = 0.0, best_yaw = s.yaw;
  std::optional<PlacedPeacockBank> best_placed;
  LocalPlanResult best_lp;
  const int headings = options.recovery.turn_headings;
  const int min_cells = options.recovery.turn_min_frontier;
  for (int k = 1; k < headings; ++k) {
    FlatState c = s;
    c.yaw = wrapAngle(s.yaw + k * (2.0 * 3.14159265358979323846 / headings));
    PlacedPeacockBank placed = in_flight ? bank.placeFrom(s, c.yaw) : bank.placeFrom(c);
    LocalPlanResult lp = local.plan(map(), placed, nearby, anything);
    if (!lp.chosen) continue;
    // The best clear entry of this heading that sees at least turn_min_frontier frontier cells
    // (every entry does when that is 0).
    const double score = (lp.frontier_cells.array() >= min_cells).select(lp.G_L, 0.0).maxCoeff();
    if (score > best_score) {
      best_score = score;
      best_yaw = c.yaw;
      if (in_flight) {
        best_placed = std::move(placed);
        best_lp = std::move(lp);
      }
    }
  }
  if (!(best_score > 0.0)) return std::nullopt;
  if (best_placed) {
    if (auto r = flyBestEntry(s, *best_placed, best_lp, why, best_placed->speedLimit(), nullptr)) {
      say("flying towards open space at heading " + detail::toString(best_yaw) + ", turning on the way");
      return r;
    }
  }
  ++turns_in_place;
  handOut(Trajectory::hoverTurn(s.p_W, s.yaw, best_yaw, options.yaw_rate_max, s.time), ExplorerMode::Local);
  say("turning in place towards open space");
  return result(PlanStatus::NewTrajectory, why);
}

/// At rest, new frontier `fresh` in view and no clear local step: a straight move towards it.
/// Every cell of `fresh` (sampled to at most kCandidates) gives a heading at the vehicle's
/// height; along each the move goes as far as the capsule of the graph's clearance is free,
/// at most the step length and approach_standoff short of the cell, and the longest wins
/// (ties: the cell nearest the current heading). The trajectory is a rest-to-rest leg along
/// that segment (stopAndGoTrajectory: turn, fly, face the cell), checked like every other.
std::optional<PlanResult> Explorer::Impl::approachFrontier(const FlatState& s, const std::vector<Vec3>& fresh,
                                                           Trigger why) {
  constexpr std::size_t kCandidates = 32;
  if (fresh.empty()) return std::nullopt;
  const double clearance = options.graph.vehicle_radius;
  const double step = bank.options().trajectory_length;
  const std::size_t stride = std::max<std::size_t>(1, fresh.size() / kCandidates);
  double best_length = 0.0, best_turn = 0.0;
  Vec3 best_end = s.p_W, best_cell = s.p_W;
  for (std::size_t i = 0; i < fresh.size(); i += stride) {
    const Vec3 cell(fresh[i].x(), fresh[i].y(), s.p_W.z());
    const Vec3 d = cell - s.p_W;
    const double reach = std::min(step, d.norm() - options.recovery.approach_standoff);
    if (reach < options.recovery.approach_min_length) continue;
    const Vec3 u = d.normalized();
    const double turn = std::abs(wrapAngle(std::atan2(u.y(), u.x()) - s.yaw));
    // The longest clear stretch in 0.1 m steps. The capsule over [0, l + 0.1] is the one over
    // [0, l] joined with the one over [l, l + 0.1], so each step checks only its own piece.
    double length = 0.0;
    for (double l = options.recovery.approach_min_length; l <= reach + 1e-9; l += 0.1) {
      if (!map().isCapsuleFree(s.p_W + length * u, s.p_W + l * u, clearance)) break;
      length = l;
    }
    if (length > best_length + 1e-9 || (length > 0.0 && std::abs(length - best_length) <= 1e-9 && turn < best_turn)) {
      best_length = length;
      best_turn = turn;
      best_end = s.p_W + length * u;
      best_cell = cell;
    }
  }
  if (best_length < options.recovery.approach_min_length) return std::nullopt;
  const double final_yaw = std::atan2(best_cell.y() - best_end.y(), best_cell.x() - best_end.x());
  const Trajectory t = stopAndGoTrajectory(s, {best_end}, final_yaw, options.v_max, options.yaw_rate_max);
  if (!isTrajectoryClear(map(), t, options.vehicle_radius)) return std::nullopt;
  ++approaches;
  ++diag.approaches;
  handOut(t, ExplorerMode::Local);
  say("approaching new frontier: " + detail::toString(best_length) + " m towards " + detail::toString(best_cell));
  return result(PlanStatus::NewTrajectory, why);
}

/// At rest with the vehicle's ball (plus the trajectory check's margin) no longer free, e.g. a
/// later frame labelled a voxel inside it occupied, nothing is clear from here: move straight
/// out, never closer to any non-free voxel than now (planning/escape.hpp). nullopt when the
/// ball is free or no such move exists.
std::optional<PlanResult> Explorer::Impl::tryEscape(const FlatState& s, Trigger why) {
  if (!isAtRest(s)) return std::nullopt;
  // isTrajectoryClear checks balls of clearanceRadius(radius, gap <= 0.1 m): a start with less
  // clearance than that fails every check, so the escape aims for a little more.
  const double check_radius = options.vehicle_radius + options.recovery.escape_margin;
  const EscapeResult e = planEscape(map(), s, check_radius, options.escape);
  if (e.status != EscapeStatus::Found) return std::nullopt;
  handOut(e.trajectory, ExplorerMode::Local);
  ++diag.escapes;
  say("vehicle ball no longer free (clearance " + detail::toString(e.start_clearance) +
      " m): escaping to " + detail::toString(e.goal_W));
  return result(PlanStatus::NewTrajectory, why);
}

/// [m] distance from c_W to the nearest graph node, r_max when none is within r_max.
double Explorer::Impl::nearestNodeDistance(const Vec3& c_W) const {
  double d = options.max_range;
  for (std::size_t k : graph.nodesWithin(c_W, options.max_range)) d = std::min(d, (graph.node(k).p_W - c_W).norm());
  return d;
}

/// Remembers that the cluster near `c_W` was the goal of a flight once more.
void Explorer::Impl::visit(const Vec3& c_W) {
  for (ClusterVisits& v : cluster_visits) {
    if ((v.p_W - c_W).norm() >= options.recovery.same_cluster_distance) continue;
    ++v.count;
    v.nearest_node = nearestNodeDistance(c_W);
    return;
  }
  cluster_visits.push_back(ClusterVisits{c_W, 1, nearestNodeDistance(c_W)});
}

/// How often the cluster near `c_W` was a goal. A give-up is not for ever: once the graph has
/// a node at least one node spacing nearer to the cluster than at the last visit (new sight
/// lines, new edges towards it) the count starts again. Nearer by a fixed step within r_max
/// bounds how often that can happen.
int Explorer::Impl::visits(const Vec3& c_W) {
  for (ClusterVisits& v : cluster_visits) {
    if ((v.p_W - c_W).norm() >= options.recovery.same_cluster_distance) continue;
    if (v.count > 0 && nearestNodeDistance(c_W) <= v.nearest_node - options.graph.node_spacing) v.count = 0;
    return v.count;
  }
  return 0;
}

/// Local exploration stopped while moving: brake, and make the plan at rest a global one.
/// Without this the decision was lost: the plan at rest ran the local planner again, which
/// found a sliver of frontier nearby (or turned in place towards it), and the vehicle dithered
/// in explored space instead of flying to the frontier the global planner had chosen.
PlanResult Explorer::Impl::brakeThenGlobal(const FlatState& s, Trigger why) {
  global_pending = why;
  // A local trajectory is one Peacock step and a checked brake: keep it when it is the one
  // being flown and its rest is still clear. A global, loop-closing or home flight goes on for
  // the whole graph path, possibly the very path found blocked: brake now instead.
  const bool on_track = !trajectory.empty() && s.time <= trajectory.endTime() &&
                        (trajectory.sample(s.time).p_W - s.p_W).norm() <= options.tracking_tolerance;
  if (on_track && mode == ExplorerMode::Local && restClear(s.time)) {
    next_plan_time = trajectory.endTime();
    return result(PlanStatus::Unchanged, why);
  }
  if (auto b = brakeFrom(s)) {
    handOut(*b, ExplorerMode::Local);
    return result(PlanStatus::NewTrajectory, why);
  }
  if (on_track && restClear(s.time)) {
    next_plan_time = trajectory.endTime();
    return result(PlanStatus::Unchanged, why);
  }
  // Nothing clear at all: the map changed under the vehicle, or it flies within the check's
  // sample margin of a wall just mapped (its own ball free, the ball of clearanceRadius not),
  // so every trajectory from here fails at its first sample. A hover here would stop a moving
  // vehicle in no time (a host's controller cannot fly it; a simulator that flies it exactly
  // jumps). Stop along the motion instead, the one continuous trajectory left, and say so:
  // the nominal brake when the vehicle's own ball stays free along it, else one twice as hard
  // (half the distance) when that keeps the ball free, else that harder one anyway.
  if (!isAtRest(s)) {
    BrakingOptions hard = braking;
    hard.deceleration *= 2.0;
    std::optional<BrakingResult> stop;
    bool ball_free = false;
    for (const BrakingOptions& b : {braking, hard}) {
      BrakingResult candidate = planBraking(s, options.peacock.trajectory_length, b);
      if (candidate.status != BrakingStatus::Found) continue;
      ball_free = std::all_of(candidate.samples.points_W.begin(), candidate.samples.points_W.end(),
                              [&](const Vec3& p_W) { return map().isSphereFree(p_W, options.vehicle_radius); });
      stop = std::move(candidate);
      if (ball_free) break;
    }
    if (stop) {
      handOut(stop->trajectory, ExplorerMode::Local);
      ++diag.unchecked_stops;
      say("no clear stop from " + detail::toString(s.p_W) + " at " + detail::toString(s.v_W.stableNorm()) +
          " m/s: braking along the motion within " + detail::toString(stop->stop_distance) + " m, vehicle ball " +
          (ball_free ? "free" : "not free") + " all along, then planning from rest");
      return result(PlanStatus::NewTrajectory, why);
    }
  }
  return holdAndRetry(s, why);
}

/// Waits for the map to change: a turn in place of recovery.wait_turn, or, once
/// recovery.max_hold_turn has been turned in such waits in a row, a hover as long as that turn.
PlanResult Explorer::Impl::holdAndRetry(const FlatState& s, Trigger why) {
  const double turned = held_turn;
  const double turn = options.recovery.wait_turn;
  if (turned + std::abs(turn) <= options.recovery.max_hold_turn) {
    handOut(Trajectory::hoverTurn(s.p_W, s.yaw, wrapAngle(s.yaw + turn), options.yaw_rate_max, s.time), ExplorerMode::Local);
    held_turn = turned + std::abs(turn);
  } else {
    const double wait = hoverTurnDuration(s.yaw, wrapAngle(s.yaw + turn), options.yaw_rate_max);
    handOut(Trajectory::hover(s.p_W, s.yaw, s.time, wait), ExplorerMode::Local);
    held_turn = turned;
    if (log) log("waiting without turning: " + detail::toString(turned) + " rad turned in place while waiting already");
  }
  return result(PlanStatus::NewTrajectory, why);
}

/// After a global plan that found no cluster to fly to (the vehicle at rest): the start is cut
/// off from the graph, the graph is cut in parts, clusters are seen by no node, or the map walls
/// the vehicle in; each is repaired or waited out before exploration may finish (home first
/// when return_home is on).
PlanResult Explorer::Impl::recoverOrFinish(const FlatState& s, const GlobalPlanResult& gp,
                                           const std::vector<FrontierTarget>& targets,
                                           const TargetFilterCounts& dropped, Trigger why) {
  if (gp.status == GlobalPlanStatus::StartNotConnected) {
    // Not the end of exploration (frontier may be left): the graph is out of reach from this
    // position only. Move out if the ball is blocked, else turn in place and look again; a
    // host that sees no progress for long decides the run is stuck.
    if (auto r = tryEscape(s, why)) return *r;
    say("no graph node reachable from here; turning in place to look again");
    return holdAndRetry(s, why);
  }
  // The nodes paired with clusters that the start cannot reach (one per such cluster).
  std::vector<std::size_t> out_of_reach;
  for (const GlobalCandidate& c : gp.candidates) {
    if (c.status == CandidateStatus::Unreachable) out_of_reach.push_back(c.node);
  }
  if (!out_of_reach.empty() && fragmented_retries < options.recovery.graph_repairs) {
    // Clusters are paired with nodes the start cannot reach: the graph lost edges (voxels
    // that turned occupied) and edges are never re-added by revalidation. Not the end:
    // re-join the nodes around the vehicle by the straight edges clear now and, when those do
    // not reach a target, by a way through the map (detail::repairGraph); look around, and plan
    // again.
    ++fragmented_retries;
    const detail::GraphRepairResult g = detail::repairGraph(map(), graph, s.p_W, out_of_reach, 2.0 * options.max_range,
                                                            s.time, bridgeOptions(options));
    std::string bridged;
    if (g.bridge_tried) {
      bridged = g.bridge.status == detail::GraphBridgeStatus::Bridged
                    ? ", bridged through the map with " + std::to_string(g.bridge.added.size()) + " nodes"
                    : ", no way through the map (" + std::to_string(g.bridge.voxels_searched) + " voxels searched)";
    }
    say("no reachable cluster but " + std::to_string(out_of_reach.size()) + " paired with nodes out of reach: re-joined the graph (" + std::to_string(g.edges_added) +
        " edges added" + bridged + "), looking again");
    return holdAndRetry(s, why);
  }
  // Clusters that no node sees: seen from afar, through a doorway or over a wall, their cells
  // are more than r_max from every node or hidden from each. Not the end either: search the
  // map for a place that sees one of their cells, add nodes along the way, and plan again.
  std::vector<Vec3> unseen_cells;
  for (std::size_t w = 0; w < gp.candidates.size(); ++w) {
    if (gp.candidates[w].status != CandidateStatus::NoNodeInSight) continue;
    unseen_cells.insert(unseen_cells.end(), targets[w].sight_points_W.begin(), targets[w].sight_points_W.end());
  }
  if (!unseen_cells.empty() && view_retries < options.recovery.graph_repairs) {
    ++view_retries;
    const detail::GraphBridgeResult b = detail::bridgeToView(map(), graph, s.p_W, unseen_cells, s.time, bridgeOptions(options));
    if (b.status == detail::GraphBridgeStatus::Bridged) {
      say("no node sees " + std::to_string(unseen_cells.size()) + " cells of unpaired clusters: added " +
          std::to_string(b.added.size()) + " nodes along a way to a view of one (" + std::to_string(b.voxels_searched) +
          " voxels searched), looking again");
      return holdAndRetry(s, why);
    }
  }
  // Clusters are left but the map encloses the vehicle (drift put walls round the estimate):
  // no search can start here, so "nothing reachable" is not the end. Move out if the ball
  // allows, else turn in place and look again; the map may change, and a host that sees no
  // progress for long decides the run is stuck (small_maze real-nolc seed 13 and the
  // built-in maze seed 13 "finished" this way at 224 s and 219 s with 59 % and 67 % known).
  // The same when the map cuts the vehicle off most of the graph it flew through: its free
  // region holds fewer than half the nodes. Walls mapped at another drift do that (the
  // built-in maze seed 30 at 1379f03 "finished" so with 31 % coverage); in a map that is right
  // every node is connected to the vehicle. Not finishing while any cluster is paired with a
  // node out of reach was tried and is too strict: three small_maze runs that completed at
  // 965-1121 s then turned in place until the 1200 s timeout.
  if (!targets.empty() && (detail::isEnclosed(map(), s.p_W, graph.options().vehicle_radius) ||
                           2 * detail::reachableNodes(map(), graph, s.p_W) < graph.size())) {
    if (auto r = tryEscape(s, why)) return *r;
    say("frontier left but the map walls the vehicle in or off its graph; turning in place to look again");
    return holdAndRetry(s, why);
  }
  // Only given-up clusters left (globalTargets counted them): give them another round
  // (recovery.given_up_rounds) before finishing, with the slowing bank tried at rest.
  if (dropped.given_up > 0 && diag.given_up_rounds < options.recovery.given_up_rounds) {
    ++diag.given_up_rounds;
    cluster_visits.clear();
    fragmented_retries = 0;
    view_retries = 0;
    say("only given-up clusters left (" + std::to_string(dropped.given_up) + ", " +
        std::to_string(dropped.given_up_cells) + " cells): another round for them");
    return planGlobal(s, why);
  }
  if (options.return_home && mode != ExplorerMode::ReturnHome && graph.size() > 1) {
    return planHome(s);
  }
  return finish(s, Trigger::NoReachableFrontier, "exploration finished: no reachable frontier cluster");
}

}  // namespace real
