// Global exploration (III.F, eq. 6), active loop-closing (III.G, eq. 7-9) and return home:
// each finds a graph path, flown by flyPath (III.H, eq. 10).
#include "explorer_impl.hpp"

#include <algorithm>
#include <limits>
#include "real/planning/astar.hpp"
#include "real/planning/graph_flight.hpp"

namespace real {

/// The flight along a graph path (global, loop-closing, return home): refined from the moving
/// state (III.H, eq. 10), else brake and refine from rest, else stop-and-go (planGraphFlight),
/// logged as `what`. nullopt when nothing clear exists.
std::optional<Trajectory> Explorer::Impl::flyPath(const FlatState& s, const GraphPath& path, double final_yaw,
                                  const std::string& what) {
  const GraphFlightResult flight = planGraphFlight(map(), graph, s, path, final_yaw, options.flight);
  if (log) log(what + ": " + describe(flight));
  if (flight.status == GraphFlightStatus::NoClearTrajectory) return std::nullopt;
  return flight.trajectory;
}

/// The clusters that are global targets: large enough (min_cluster_size; below
/// large_cluster_size, bordering small_cluster_min_unknown Unknown voxels) and not given up
/// (max_cluster_visits), each with about cluster_sight_points of its cells spread over it.
/// Counts the clusters left out, by reason, in `dropped`.
std::vector<FrontierTarget> Explorer::Impl::globalTargets(TargetFilterCounts& dropped) {
  std::vector<FrontierTarget> targets;
  dropped = {};
  for (const FrontierCluster& c : perception.clusters().clusters()) {
    if (static_cast<int>(c.size) < options.min_cluster_size) {
      ++dropped.small;
      continue;
    }
    if (visits(c.p_W) >= options.max_cluster_visits) {
      ++dropped.given_up;
      dropped.given_up_cells += c.size;
      continue;
    }
    if (options.small_cluster_min_unknown > 0 && static_cast<int>(c.size) < options.large_cluster_size &&
        map().unknownWithin(c.p_W, options.unknown_probe_radius, options.small_cluster_min_unknown) <
            options.small_cluster_min_unknown) {
      ++dropped.no_unknown;
      continue;
    }
    FrontierTarget t{static_cast<int>(c.id), c.p_W, static_cast<double>(c.size), {}};
    const std::size_t stride = std::max<std::size_t>(1, c.cells.size() / static_cast<std::size_t>(options.cluster_sight_points));
    for (std::size_t i = 0; i < c.cells.size(); i += stride) t.sight_points_W.push_back(map().centerOf(c.cells[i]));
    targets.push_back(std::move(t));
  }
  return targets;
}

/// Global exploration (III.F, eq. 6); when no cluster can be flown to, recoverOrFinish.
PlanResult Explorer::Impl::planGlobal(const FlatState& s, Trigger why) {
  const auto t0 = std::chrono::steady_clock::now();
  TargetFilterCounts dropped;
  const std::vector<FrontierTarget> targets = globalTargets(dropped);
  GlobalPlanResult gp = real::planGlobal(map(), graph, s, targets, options.global, target_cluster_W);
  if (gp.status == GlobalPlanStatus::StartNotConnected) {
    graph.addNode(map(), s.p_W, s.yaw, s.time);
    gp = real::planGlobal(map(), graph, s, targets, options.global, target_cluster_W);
  }
  GraphFlightResult flight;
  if (gp.status == GlobalPlanStatus::Found) {
    flight = planGraphFlight(map(), graph, s, gp.path, gp.final_yaw, options.flight);
  }
  diag.global_ms = detail::msSince(t0);
  if (log) {
    int counts[3] = {0, 0, 0};
    for (const GlobalCandidate& c : gp.candidates) ++counts[static_cast<int>(c.status)];
    log("t " + detail::toString(s.time) + " global plan at " + detail::toString(s.p_W) + ": " + std::to_string(perception.clusters().clusters().size()) +
        " clusters (" + std::to_string(dropped.small) + " small, " + std::to_string(dropped.given_up) +
        " given up, " + std::to_string(dropped.no_unknown) + " without unknown round them), " +
        std::to_string(targets.size()) + " targets (reachable " + std::to_string(counts[0]) +
        ", no node in sight " + std::to_string(counts[1]) + ", unreachable " + std::to_string(counts[2]) +
        "), status " + toString(gp.status) + ", graph " +
        std::to_string(graph.size()) + " nodes" +
        (gp.tour_cluster_ids.empty() ? std::string()
                                     : ", tour of " + std::to_string(gp.tour_cluster_ids.size()) + " clusters, " +
                                           detail::toString(gp.tour_length) + " m" +
                                           (gp.kept_commitment ? ", committed target kept" : "")));
  }
  if (gp.status == GlobalPlanStatus::Found) {
    fragmented_retries = 0;
    view_retries = 0;
    if (flight.status == GraphFlightStatus::Found) {
      handOut(flight.trajectory, ExplorerMode::Global, s.time + options.global_check_period);
      target_cluster_W = gp.target_centre_W;
      flight_goal.reset();
      if (!gp.path.nodes.empty()) flight_goal = FlightGoal{gp.path.nodes.back(), gp.final_yaw};
      const auto target = std::find_if(targets.begin(), targets.end(),
                                       [&](const FrontierTarget& t) { return t.id == gp.target_cluster_id; });
      const std::string cells =
          target == targets.end() ? std::string() : " (" + detail::toString(target->size) + " cells)";
      say("global flight to cluster " + std::to_string(gp.target_cluster_id) + cells + " at " +
          detail::toString(gp.target_centre_W) + ": " + describe(flight));
      PlanResult r = result(PlanStatus::NewTrajectory, why);
      r.graph_path_W = gp.path.waypoints_W;
      return r;
    }
    // Nothing clear from the moving state, not even a brake and a flight from rest: stop
    // first, then plan again from rest.
    if (!isAtRest(s)) return brakeThenGlobal(s, why);
    if (auto r = tryEscape(s, why)) return *r;  // the start itself was too close to a wall
    say("global path found but no clear flight (" + describe(flight) + "); giving up on its cluster");
    visit(gp.target_centre_W);
    visit(gp.target_centre_W);
    return holdAndRetry(s, why);
  }
  if (!isAtRest(s)) return brakeThenGlobal(s, why);
  return recoverOrFinish(s, gp, targets, dropped, why);
}

std::optional<Explorer::Impl::NodeFlight> Explorer::Impl::flightToNode(const FlatState& s, std::size_t node,
                                                                      double final_yaw, const std::string& what) {
  const auto links = graph.connectPosition(map(), s.p_W);
  GraphPath path = findPathFrom(graph, s.p_W, links, node);
  if (path.status != PathStatus::Found) return std::nullopt;
  auto t = flyPath(s, path, final_yaw, what);
  if (!t) return std::nullopt;
  return NodeFlight{std::move(path), std::move(*t)};
}

PlanResult Explorer::Impl::planHome(const FlatState& s) {
  if (auto f = flightToNode(s, 0, graph.node(0).yaw, "return home")) {
    handOut(std::move(f->trajectory), ExplorerMode::ReturnHome);
    flight_goal = FlightGoal{0, graph.node(0).yaw};
    say("exploration finished: returning home");
    PlanResult r = result(PlanStatus::NewTrajectory, Trigger::NoReachableFrontier);
    r.graph_path_W = f->path.waypoints_W;
    return r;
  }
  return finish(s, Trigger::NoReachableFrontier, "exploration finished; no clear way home found, holding position");
}

std::optional<PlanResult> Explorer::Impl::resumeFlight(const FlatState& s) {
  if (!flight_goal || flight_goal->node >= graph.size()) return std::nullopt;
  auto f = flightToNode(s, flight_goal->node, flight_goal->final_yaw, "flight resumed after a pose correction");
  if (!f) return std::nullopt;
  // Due as the flight it replaces: the end of a flight home, the next check of a global one.
  const std::optional<double> due =
      mode == ExplorerMode::ReturnHome ? std::nullopt : std::optional<double>(s.time + options.global_check_period);
  handOut(std::move(f->trajectory), mode, due);
  PlanResult r = result(PlanStatus::NewTrajectory, Trigger::Discontinuity);
  r.graph_path_W = f->path.waypoints_W;
  return r;
}

/// Active loop-closing at a new node (III.G, eq. 7-9).
std::optional<PlanResult> Explorer::Impl::tryLoopClosing(const FlatState& s, std::size_t node) {
  const auto t0 = std::chrono::steady_clock::now();
  const LoopClosingResult lc = loop.evaluate(graph, node);
  diag.loop_ms = detail::msSince(t0);
  if (lc.status != LoopClosingStatus::Found || lc.path.status != PathStatus::Found) return std::nullopt;
  GraphPath path = lc.path;  // from n_K, which was just added at (about) the vehicle
  path.waypoints_W.front() = s.p_W;
  const std::vector<Vec3>& waypoints = path.waypoints_W;
  // On arrival the yaw is brought to psi of n_LC* (eq. 9).
  if (auto t = flyPath(s, path, lc.target_yaw, "loop-closing to node " + std::to_string(lc.target_node))) {
    loop.commit(lc);  // only a closure that is flown makes the repeat guard wait
    handOut(*t, ExplorerMode::LoopClosing, s.time + options.global_check_period);
    ++diag.loop_closures_started;
    say("loop-closing flight to node " + std::to_string(lc.target_node));
    PlanResult r = result(PlanStatus::NewTrajectory, Trigger::LoopCandidate);
    r.graph_path_W = waypoints;
    return r;
  }
  return std::nullopt;
}
}  // namespace real
