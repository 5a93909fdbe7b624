#pragma once

#include <cstddef>
#include <vector>

#include "real/core/types.hpp"

namespace real {

/// Expected outcomes of a graph search.
enum class PathStatus {
  Found,        ///< a path exists; GraphPath holds it
  Unreachable,  ///< the goal is not connected to the start
};

/// The value's name, e.g. "found" (static storage).
inline const char* toString(PathStatus value) {
  switch (value) {
    case PathStatus::Found: return "found";
    case PathStatus::Unreachable: return "unreachable";
  }
  return "unknown";
}

/// A path over the pose graph. `nodes` lists graph nodes up to the goal (the start node first
/// when the search started at a node); `waypoints_W` lists positions from the start (a node or
/// a free position; a free start within 1 mm of the first node is left out) to the goal. Consecutive waypoints are joined by straight, clear segments
/// (graph edges or the start's links): the input of the trajectory refinement (III.H).
struct GraphPath {
  PathStatus status = PathStatus::Unreachable;
  std::vector<std::size_t> nodes;  ///< node indices
  std::vector<Vec3> waypoints_W;   ///< [m] start position, then every node of `nodes`
  double length = 0.0;             ///< [m] sum of the segment lengths (the search cost)
  std::size_t expanded = 0;        ///< nodes taken from the open list (for inspection)
};

}  // namespace real
