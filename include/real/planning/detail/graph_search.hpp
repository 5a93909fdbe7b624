#pragma once

// The best-first search over the pose graph behind findPath, findPathFrom and
// shortestPathTree (astar.hpp). Not part of the API.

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
#include "real/planning/pose_graph.hpp"
#include "real/planning/graph_path.hpp"
#include "real/planning/pose_graph.hpp"

namespace real {

namespace detail {

constexpr std::uint32_t kNoNode = std::numeric_limits<std::uint32_t>::max();

/// Per-node record of a search: cost, parent and closed flag in 16 bytes, so that four share a
/// cache line (graphs hold far fewer than 2^32 nodes).
struct SearchSlot {
  double g = std::numeric_limits<double>::infinity();
  std::uint32_t parent = kNoNode;
  bool closed = false;
};

struct SearchState {
  std::vector<SearchSlot> slot;
  std::size_t expanded = 0;
};

/// Best-first search over the graph from either a node (`start_node`) or a free position joined
/// by `start_links`. With `heuristic_goal` it is A* with the Euclidean distance to that node,
/// which is consistent because every edge costs its Euclidean length, so a node's cost is
/// final when it is closed. Without it, it is Dijkstra. The search stops once every node
/// flagged in `wanted` is closed (`wanted_count` of them; 0 means run to exhaustion).
inline SearchState bestFirstSearch(const PoseGraph& graph, std::optional<std::size_t> start_node,
                                   const std::vector<PoseEdge>& start_links,
                                   std::optional<std::size_t> heuristic_goal,
                                   const std::vector<char>& wanted, std::size_t wanted_count) {
  const std::vector<PoseNode>& nodes = graph.nodes();
  const std::vector<std::vector<PoseEdge>>& adjacency = graph.adjacency();
  const Vec3 goal_p = heuristic_goal ? nodes[*heuristic_goal].p_W : Vec3::Zero();
  SearchState st;
  st.slot.resize(nodes.size());
  using Entry = std::pair<double, std::size_t>;  // (g + h, node)
  std::vector<Entry> heap;
  heap.reserve(64);
  const auto later = std::greater<Entry>();

  // A node is pushed only when its cost improves. A closed node cannot improve (consistent
  // heuristic); the closed test, on the same cache line, only guards against rounding.
  const auto relax = [&](std::size_t to, double cost, std::size_t from) {
    SearchSlot& s = st.slot[to];
    if (!s.closed && cost < s.g) {
      s.g = cost;
      s.parent = static_cast<std::uint32_t>(from);
      heap.emplace_back(heuristic_goal ? cost + (nodes[to].p_W - goal_p).norm() : cost, to);
      std::push_heap(heap.begin(), heap.end(), later);
    }
  };
  if (start_node) {
    relax(*start_node, 0.0, kNoNode);
  } else {
    for (const PoseEdge& e : start_links) relax(e.to, e.length, kNoNode);
  }
  std::size_t remaining = wanted_count;
  while (!heap.empty()) {
    std::pop_heap(heap.begin(), heap.end(), later);
    const std::size_t u = heap.back().second;
    heap.pop_back();
    SearchSlot& su = st.slot[u];
    if (su.closed) continue;
    su.closed = true;
    ++st.expanded;
    if (remaining > 0 && wanted[u] && --remaining == 0) break;
    const double gu = su.g;
    for (const PoseEdge& e : adjacency[u]) relax(e.to, gu + e.length, u);
  }
  return st;
}

/// The path to `goal` from a finished search: waypoints from start_p_W when the search began
/// at a free position (`from_position`), else from the start node.
inline GraphPath tracePath(const PoseGraph& graph, const std::vector<SearchSlot>& slot,
                           std::size_t goal, bool from_position, const Vec3& start_p_W) {
  GraphPath path;
  if (!slot[goal].closed) return path;
  path.status = PathStatus::Found;
  path.length = slot[goal].g;
  for (std::size_t v = goal; v != kNoNode; v = slot[v].parent) path.nodes.push_back(v);
  std::reverse(path.nodes.begin(), path.nodes.end());
  // A start that sits on its first node (within 1 mm) is not repeated: the refinement gets no
  // zero-length segment.
  if (from_position && (graph.node(path.nodes.front()).p_W - start_p_W).norm() > 1e-3) {
    path.waypoints_W.push_back(start_p_W);
  }
  for (std::size_t v : path.nodes) path.waypoints_W.push_back(graph.node(v).p_W);
  return path;
}

inline void requireLinks(const PoseGraph& graph, const std::vector<PoseEdge>& links,
                         const std::string& what) {
  for (const PoseEdge& e : links) {
    (void)graph.node(e.to);
    requireNonNegative(e.length, what + " link length");
  }
}

}  // namespace detail

}  // namespace real
