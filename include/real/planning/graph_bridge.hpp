#pragma once

#include <cstddef>
#include <vector>

#include "real/core/types.hpp"
#include "real/map/map_view.hpp"
#include "real/planning/pose_graph.hpp"

namespace real {

/// Options of the graph bridge (recovery, not in the paper).
///
/// The pose graph of III.C joins nodes by straight edges shorter than r_max. When the map
/// changes under it (a wall seen at another time's drift lands within the clearance of a node
/// on the only route, or a loop correction moves walls and nodes by different amounts), the
/// graph can fall apart although the map still has a way through: the way bends, and no
/// straight edge between the existing nodes is clear. The global planner then sees the far
/// clusters as unreachable and exploration would end early. The bridge searches the map itself
/// for that way and adds nodes along it.
struct GraphBridgeOptions {
  /// [m] the search stops at a voxel whose centre sees (a clear edge, at most this long) a
  /// node of a component holding one of the targets.
  double join_distance = 2.0;

  /// Throws real::Error naming the field and its value.
  void validate() const;
};

enum class GraphBridgeStatus {
  Bridged,           ///< nodes were added along a way through known free space
  AlreadyConnected,  ///< every target is in the start's component (or none was given)
  NotConnected,      ///< the map has no such way from the start
};

struct GraphBridgeResult {
  GraphBridgeStatus status = GraphBridgeStatus::NotConnected;
  std::vector<std::size_t> added;  ///< indices of the nodes added, from the start side
  std::vector<Vec3> way_W;         ///< [m] voxel centres of the way found, start side first
  std::size_t voxels_searched = 0;
};

/// Joins the graph component the position `start_W` reaches (its links, as connectPosition
/// gives them, and everything connected to those) to the component of any of `target_nodes`,
/// through known free space:
///  1. breadth-first search over 6-connected voxels whose ball of radius
///     graph.options().vehicle_radius + resolution / 2 is free (unknown is never free), so the
///     capsule of the graph's radius between two neighbouring centres is free too;
///  2. stop at the first voxel whose centre has a clear edge (the graph's radius) of at most
///     join_distance to a node of a target's component;
///  3. add nodes along the way (PoseGraph::addNode, which joins each to every node within r_max
///     with a clear edge): one where the straight edge from the last added node would no longer
///     be clear or longer than node_spacing, so consecutive bridge nodes are always joined.
/// Nodes get `time` and the heading along the way. Nothing is added when no way exists.
/// Throws real::Error on invalid options, a non-finite start or an unknown target index.
GraphBridgeResult bridgeGraph(const MapView& map, PoseGraph& graph, const Vec3& start_W,
                              const std::vector<std::size_t>& target_nodes, double time,
                              const GraphBridgeOptions& options = {});

}  // namespace real
