#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "real/core/error.hpp"
#include "real/core/types.hpp"
#include "real/planning/detail/graph_search.hpp"
#include "real/planning/graph_path.hpp"
#include "real/planning/pose_graph.hpp"

namespace real {

/// A* from node `start` to node `goal` with the Euclidean heuristic (III.F, III.G). Returns
/// PathStatus::Unreachable when no path exists; throws real::Error only for a bad index.
inline GraphPath findPath(const PoseGraph& graph, std::size_t start, std::size_t goal) {
  const Vec3 start_p = graph.node(start).p_W;  // throws for a bad index
  std::vector<char> wanted(graph.size(), 0);
  wanted[graph.node(goal).index] = 1;
  detail::SearchState st = detail::bestFirstSearch(graph, start, {}, goal, wanted, 1);
  GraphPath path = detail::tracePath(graph, st.slot, goal, false, start_p);
  path.expanded = st.expanded;
  return path;
}

/// A* from a position that is not a node (the vehicle's current position), joined to the
/// graph by `start_links` (PoseGraph::connectPosition), to node `goal`. The path's waypoints
/// begin at start_p_W.
inline GraphPath findPathFrom(const PoseGraph& graph, const Vec3& start_p_W,
                              const std::vector<PoseEdge>& start_links, std::size_t goal) {
  detail::requireFinite(start_p_W, "findPathFrom start_p_W");
  detail::requireLinks(graph, start_links, "findPathFrom");
  std::vector<char> wanted(graph.size(), 0);
  wanted[graph.node(goal).index] = 1;
  detail::SearchState st =
      detail::bestFirstSearch(graph, std::nullopt, start_links, goal, wanted, 1);
  GraphPath path = detail::tracePath(graph, st.slot, goal, true, start_p_W);
  path.expanded = st.expanded;
  return path;
}

/// Single-source shortest paths (Dijkstra) from a free position: the one search the global
/// planner runs instead of one A* per cluster (III.F). Only settled nodes are reported, so
/// every finite distance is exact.
struct ShortestPathTree {
  std::vector<detail::SearchSlot> slot;
  Vec3 start_p_W = Vec3::Zero();

  bool reachable(std::size_t k) const { return k < slot.size() && slot[k].closed; }
  /// [m] cost from the start; +inf when not reached.
  double distance(std::size_t k) const {
    return reachable(k) ? slot[k].g : std::numeric_limits<double>::infinity();
  }
  /// The path to `goal` in the same form as A*'s (waypoints from start_p_W).
  GraphPath pathTo(const PoseGraph& graph, std::size_t goal) const {
    if (!reachable(goal)) return GraphPath{};
    return detail::tracePath(graph, slot, goal, true, start_p_W);
  }
};

/// Dijkstra from start_p_W joined to the graph by `start_links`. It stops as soon as every
/// node listed in `targets` is settled (runs to exhaustion when `targets` is empty).
inline ShortestPathTree shortestPathTree(const PoseGraph& graph, const Vec3& start_p_W,
                                         const std::vector<PoseEdge>& start_links,
                                         const std::vector<std::size_t>& targets = {}) {
  detail::requireFinite(start_p_W, "shortestPathTree start_p_W");
  detail::requireLinks(graph, start_links, "shortestPathTree");
  std::vector<char> wanted(graph.size(), 0);
  std::size_t count = 0;
  for (std::size_t t : targets) {
    if (!wanted[graph.node(t).index]) ++count;
    wanted[t] = 1;
  }
  ShortestPathTree tree;
  tree.start_p_W = start_p_W;
  tree.slot = detail::bestFirstSearch(graph, std::nullopt, start_links, std::nullopt, wanted, count)
                  .slot;
  return tree;
}

}  // namespace real
