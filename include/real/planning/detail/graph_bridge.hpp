#pragma once

#include <cstddef>
#include <vector>

#include "real/core/types.hpp"
#include "real/map/map_view.hpp"
#include "real/planning/pose_graph.hpp"

namespace real::detail {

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
  /// [m] bridgeToView stops at a voxel whose centre sees a given cell at most this far away.
  double view_distance = 2.0;
  /// [m] radius of bridgeToView's sight line (the global planner's GlobalPlannerOptions::sight_radius).
  double sight_radius = 0.1;

  /// Throws real::Error naming the field and its value.
  void validate() const;
};

enum class GraphBridgeStatus {
  Bridged,           ///< nodes were added along a way through known free space
  AlreadyConnected,  ///< every target is in the start's component (or none was given; for
                     ///< bridgeToView: no cell was given)
  NotConnected,      ///< the map has no such way from the start
};

/// The value's name, e.g. "bridged" (static storage).
inline const char* toString(GraphBridgeStatus value) {
  switch (value) {
    case GraphBridgeStatus::Bridged: return "bridged";
    case GraphBridgeStatus::AlreadyConnected: return "already-connected";
    case GraphBridgeStatus::NotConnected: return "not-connected";
  }
  return "unknown";
}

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

/// What repairGraph did.
struct GraphRepairResult {
  std::size_t edges_added = 0;  ///< straight edges re-joined round the start (updateNodePoses)
  bool joined = false;          ///< afterwards the start reaches at least one of the targets
  bool bridge_tried = false;    ///< the straight edges joined none, so bridgeGraph ran
  GraphBridgeResult bridge;     ///< its result (when bridge_tried)
};

/// Re-joins a graph that lost every way from `start_W` to `target_nodes` (the nodes paired with
/// clusters that the global planner found out of reach): revalidation only removes edges, so
/// first every node within `radius` of the start is re-joined to every node within r_max whose
/// straight edge is clear now (PoseGraph::updateNodePoses with the nodes' own poses); when that
/// still leaves every target out of reach, which happens when the new edges all lie inside the
/// start's own part, bridgeGraph searches the map for the way round and adds nodes along it.
/// Throws real::Error as bridgeGraph does, and for a negative or non-finite radius.
GraphRepairResult repairGraph(const MapView& map, PoseGraph& graph, const Vec3& start_W,
                              const std::vector<std::size_t>& target_nodes, double radius, double time,
                              const GraphBridgeOptions& options = {});

/// True when the bridges' search from `p_W` is confined to a pocket: the 6-connected voxels
/// whose ball of `radius` + half a voxel is free (unknown is never free), flooded from p_W's
/// voxel, number fewer than `pocket_voxels` (200 voxels of 0.3 m: 5.4 m³). The vehicle's own map
/// then encloses it, typically after drift put walls round the estimate; "no reachable
/// frontier" from there says nothing about the world. Throws real::Error on a non-finite p_W,
/// a negative radius or pocket_voxels < 1.
bool isEnclosed(const MapView& map, const Vec3& p_W, double radius, std::size_t pocket_voxels = 200);

/// How many of the graph's nodes the bridges' search space connects to `p_W`: the 6-connected
/// voxels whose ball of graph.options().vehicle_radius + half a voxel is free, flooded from
/// p_W's voxel; a node counts when its voxel or one of that voxel's 26 neighbours is flooded (a
/// node may sit closer to a wall than the search's ball allows). Every node was placed where the
/// vehicle flew, so in a map that is right they are all connected; a vehicle that reaches only
/// a few is walled off by the map, not by the world. Throws real::Error on a non-finite p_W.
std::size_t reachableNodes(const MapView& map, const PoseGraph& graph, const Vec3& p_W);

/// Extends the graph to a place that sees one of `cells_W` (frontier cells that no node sees,
/// so the global planner can pair no node with their cluster): the search of bridgeGraph, from
/// start_W and its component's nodes, stopping at the first voxel whose centre has a free sight
/// line (a capsule of options.sight_radius) to a cell at most options.view_distance away; nodes
/// are added along the way as bridgeGraph adds them, the last at that voxel. Without it a
/// cluster seen from afar through a doorway (the unknown room behind it) is never paired, and
/// exploration ends with the room unexplored (the built-in maze, seed 34: "finished" at 23 %).
/// Status NotConnected when no free voxel sees a cell. Throws real::Error on invalid options or
/// a non-finite start, time or cell.
GraphBridgeResult bridgeToView(const MapView& map, PoseGraph& graph, const Vec3& start_W,
                               const std::vector<Vec3>& cells_W, double time,
                               const GraphBridgeOptions& options = {});

}  // namespace real::detail
