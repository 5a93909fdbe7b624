#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "real/core/error.hpp"
#include "real/core/types.hpp"
#include "real/map/map_view.hpp"
#include "real/planning/detail/spatial_hash.hpp"

namespace real {

/// Options of the pose graph N_K of section III.C.
struct PoseGraphOptions {
  /// [m] path length travelled between two consecutive nodes. The paper only says "at regular
  /// intervals"; 1 m keeps about r_max / 1 m = 6 nodes on every straight stretch of r_max, enough
  /// for A* to find detours while the graph of a 2,000 m flight stays at ~2,000 nodes.
  double node_spacing = 1.0;
  /// [m] longest edge: the maximum sensor range r_max (Table I: 6 m small map, 8 m large map).
  double r_max = 6.0;
  /// [m] radius of the sphere that encloses the vehicle; every edge keeps this clearance.
  double vehicle_radius = 0.4;
  /// [m] a pose correction (updateNodePoses) that moves a node by less than this moves it but
  /// does not re-check its edges or join it to new neighbours: under drift an estimator
  /// corrects every node at every loop closure, mostly by centimetres, and re-checking all of
  /// them cost a quarter of a mine run's time (docs/performance.md). An edge's clearance then
  /// errs by at most twice this; where the map itself changed, revalidateVoxels re-checks it,
  /// and every trajectory flown along the graph is checked against the map on its own. 0
  /// re-checks every corrected node.
  double correction_tolerance = 0.05;

  /// Throws real::Error naming the first bad field and its value.
  void validate() const {
    detail::requirePositive(node_spacing, "PoseGraphOptions.node_spacing");
    detail::requirePositive(r_max, "PoseGraphOptions.r_max");
    detail::requireNonNegative(vehicle_radius, "PoseGraphOptions.vehicle_radius");
    detail::requireFinite(correction_tolerance, "PoseGraphOptions.correction_tolerance");
    detail::requireNonNegative(correction_tolerance, "PoseGraphOptions.correction_tolerance");
  }
};

/// One node n_k = (p_k, psi_k) of the graph (III.C), with the host's time stamp.
struct PoseNode {
  Vec3 p_W = Vec3::Zero();  ///< [m] position in the world frame
  double yaw = 0.0;         ///< [rad] heading psi_k
  double time = 0.0;        ///< [s] host clock when the node was created
  std::size_t index = 0;    ///< k, 0-based creation order (the paper counts from 1)
};

/// One half of an undirected edge, stored at both of its nodes.
struct PoseEdge {
  std::size_t to = 0;   ///< the node at the other end
  double length = 0.0;  ///< [m] edge cost l = |p_a - p_b|
};

/// A correction of a past node's pose by the host's estimator (e.g. after its loop closure).
struct NodePoseCorrection {
  std::size_t index = 0;    ///< which node
  Vec3 p_W = Vec3::Zero();  ///< [m] corrected position
  double yaw = 0.0;         ///< [rad] corrected heading
};

/// What an edge re-validation or a pose update did.
struct GraphUpdateResult {
  std::size_t edges_checked = 0;  ///< clearance queries made against the map
  std::size_t edges_removed = 0;  ///< edges that were no longer clear (or too long)
  std::size_t edges_added = 0;    ///< new edges of moved nodes
  /// Nodes moved by less than PoseGraphOptions::correction_tolerance: not re-checked.
  std::size_t nodes_within_tolerance = 0;
};

/// The pose graph N_K of section III.C: nodes at regular intervals of travel, undirected edges
/// where the straight segment between two nodes is shorter than r_max and clear of occupied and
/// unknown space by the vehicle radius (MapView::isCapsuleFree), weighted by their length.
///
/// Neighbour search uses a spatial hash of cell edge r_max, so adding a node costs one look-up
/// of 27 cells plus one clearance query per node within r_max, independent of the graph size.
/// The graph never owns the map: every call that needs clearance takes the MapView.
class PoseGraph {
 public:
  explicit PoseGraph(const PoseGraphOptions& options = {})
      : options_((options.validate(), options)), hash_(options.r_max) {}

  const PoseGraphOptions& options() const { return options_; }
  std::size_t size() const { return nodes_.size(); }
  bool empty() const { return nodes_.empty(); }
  std::size_t edgeCount() const { return edge_count_; }

  /// Node k; throws real::Error when k is not a node.
  const PoseNode& node(std::size_t k) const {
    requireNode(k, "PoseGraph.node index");
    return nodes_[k];
  }
  /// Edges of node k (each undirected edge appears at both ends).
  const std::vector<PoseEdge>& edges(std::size_t k) const {
    requireNode(k, "PoseGraph.edges index");
    return adjacency_[k];
  }
  /// All nodes by index, and all adjacency lists by index (for searches that visit many).
  const std::vector<PoseNode>& nodes() const { return nodes_; }
  const std::vector<std::vector<PoseEdge>>& adjacency() const { return adjacency_; }
  bool hasEdge(std::size_t a, std::size_t b) const {
    if (a >= size() || b >= size()) return false;
    return std::any_of(adjacency_[a].begin(), adjacency_[a].end(),
                       [b](const PoseEdge& e) { return e.to == b; });
  }

  /// Feeds the vehicle's state along its flown path (the states must follow the path closely,
  /// as flown positions a fraction of node_spacing apart do). Adds a node (and returns its
  /// index) for the first state and whenever the path length travelled since the last node
  /// reaches options().node_spacing. On a curve round a wall end the chord from the last node
  /// can cut the corner although the path did not: then the newest state observed since the
  /// last node whose chord from it is clear becomes a node first, so the nodes of a flown path
  /// stay joined. Throws real::Error on a non-finite state, with nothing changed.
  std::optional<std::size_t> observe(const MapView& map, const FlatState& state) {
    state.validate("PoseGraph.observe state");
    if (last_observed_) travelled_ += (state.p_W - *last_observed_).norm();
    last_observed_ = state.p_W;
    if (!empty() && travelled_ < options_.node_spacing) {
      if (since_node_.size() == kMaxSinceNode) since_node_.erase(since_node_.begin());
      since_node_.push_back(state);
      return std::nullopt;
    }
    if (!empty()) {
      const Vec3& last = nodes_.back().p_W;
      if (!map.isCapsuleFree(last, state.p_W, options_.vehicle_radius)) {
        for (auto it = since_node_.rbegin(); it != since_node_.rend(); ++it) {
          if ((it->p_W - last).norm() > 1e-6 && map.isCapsuleFree(last, it->p_W, options_.vehicle_radius)) {
            addNode(map, it->p_W, it->yaw, it->time);
            break;
          }
        }
      }
    }
    return addNode(map, state.p_W, state.yaw, state.time);
  }

  /// Adds node n_K unconditionally and joins it to every earlier node within r_max whose
  /// segment is clear (III.C). Returns K. Throws on non-finite input, with nothing changed.
  std::size_t addNode(const MapView& map, const Vec3& p_W, double yaw, double time) {
    detail::requireFinite(p_W, "PoseGraph.addNode p_W");
    detail::requireFinite(yaw, "PoseGraph.addNode yaw");
    detail::requireFinite(time, "PoseGraph.addNode time");
    const std::size_t k = nodes_.size();
    detail::require(k < 0xffffffffu, "PoseGraph holds at most 2^32 - 1 nodes");
    const std::vector<std::size_t> near = nodesWithin(p_W, options_.r_max);
    nodes_.push_back(PoseNode{p_W, wrapAngle(yaw), time, k});
    adjacency_.emplace_back();
    hash_.insert(k, p_W);
    for (std::size_t j : near) tryConnect(map, k, j);
    travelled_ = 0.0;
    last_observed_ = p_W;
    since_node_.clear();
    return k;
  }

  /// Indices of the nodes within `radius` [m] of p_W (closed ball), in increasing index order.
  std::vector<std::size_t> nodesWithin(const Vec3& p_W, double radius) const {
    std::vector<std::size_t> out;
    const double r2 = radius * radius;
    hash_.forEachInBox(p_W.array() - radius, p_W.array() + radius, [&](std::size_t k) {
      if ((nodes_[k].p_W - p_W).squaredNorm() <= r2) out.push_back(k);
    });
    std::sort(out.begin(), out.end());
    return out;
  }

  /// Joins a position that is not a node (the vehicle's current position) to its visible
  /// nodes: every node within r_max whose segment from p_W is clear with the vehicle radius.
  /// Sorted by length. This is the virtual start of A* (astar.hpp).
  std::vector<PoseEdge> connectPosition(const MapView& map, const Vec3& p_W) const {
    detail::requireFinite(p_W, "PoseGraph.connectPosition p_W");
    std::vector<PoseEdge> links;
    for (std::size_t k : nodesWithin(p_W, options_.r_max)) {
      if (map.isCapsuleFree(p_W, nodes_[k].p_W, options_.vehicle_radius)) {
        links.push_back(PoseEdge{k, (nodes_[k].p_W - p_W).norm()});
      }
    }
    std::sort(links.begin(), links.end(),
              [](const PoseEdge& a, const PoseEdge& b) { return a.length < b.length; });
    return links;
  }

  /// Re-checks, against the map, every edge whose vehicle capsule can touch `region` (an
  /// axis-aligned box, e.g. the bounds of the voxels a depth frame changed) and removes the
  /// edges that are no longer clear. Edges are never added here.
  GraphUpdateResult revalidateRegion(const MapView& map, const Aabb& region) {
    region.validate("PoseGraph.revalidateRegion region");
    std::unordered_set<std::uint64_t> seen;
    GraphUpdateResult result;
    revalidateBox(map, region, seen, result);
    return result;
  }

  /// Same for a list of changed voxels. Only voxels that are not Free now can break an edge,
  /// and only an edge whose capsule can touch one of them: every other edge was clear before
  /// these changes and still is. The voxels are grouped per r_max hash cell (the node search)
  /// and, inside it, per cell of four voxels; an edge is re-checked against the map, at most
  /// once per call, when the centre of some such voxel lies within vehicle_radius plus half a
  /// voxel diagonal of its segment (MapView's touch rule can hold no farther), and removed
  /// when it is no longer clear. Edges are never added here.
  GraphUpdateResult revalidateVoxels(const MapView& map, const std::vector<VoxelIndex>& changed) {
    const double res = map.resolution();
    detail::SpatialHash outer(options_.r_max);
    detail::SpatialHash inner(4.0 * res);
    std::unordered_map<std::int64_t, ChangedGroup> groups;
    for (const VoxelIndex& v : changed) {
      if (map.occupancy(v) == Occupancy::Free) continue;
      const Vec3 lo = v.cast<double>() * res;
      const Vec3 hi = lo.array() + res;
      const Vec3 centre = 0.5 * (lo + hi);
      ChangedGroup& g = groups[outer.keyOf(centre)];
      g.box = g.cells.empty() ? Aabb{lo, hi} : Aabb{g.box.min.cwiseMin(lo), g.box.max.cwiseMax(hi)};
      ChangedCell& c = g.cells[inner.keyOf(centre)];
      c.box = c.centres.empty() ? Aabb{lo, hi} : Aabb{c.box.min.cwiseMin(lo), c.box.max.cwiseMax(hi)};
      c.centres.push_back(centre);
    }
    std::unordered_set<std::uint64_t> seen;
    GraphUpdateResult result;
    const double reach = options_.vehicle_radius + 0.8660254037844387 * res + 1e-9;
    for (const auto& entry : groups) {
      const ChangedGroup& g = entry.second;
      revalidateBox(map, g.box, seen, result, [&](const Vec3& pa, const Vec3& pb) {
        const Vec3 lo = pa.cwiseMin(pb).array() - reach;
        const Vec3 hi = pa.cwiseMax(pb).array() + reach;
        for (const auto& cell : g.cells) {
          const ChangedCell& c = cell.second;
          if ((lo.array() > c.box.max.array()).any() || (hi.array() < c.box.min.array()).any()) continue;
          for (const Vec3& q : c.centres) {
            if (distancePointSegment(q, pa, pb) <= reach) return true;
          }
        }
        return false;
      });
    }
    return result;
  }

  /// Throws real::Error naming the first correction with an unknown node index or a
  /// non-finite pose (what updateNodePoses checks before it changes anything).
  void validateCorrections(const std::vector<NodePoseCorrection>& corrections) const {
    for (const NodePoseCorrection& c : corrections) {
      requireNode(c.index, "NodePoseCorrection.index");
      detail::requireFinite(c.p_W, "NodePoseCorrection.p_W of node " + std::to_string(c.index));
      detail::requireFinite(c.yaw, "NodePoseCorrection.yaw of node " + std::to_string(c.index));
    }
  }

  /// Moves nodes to the poses the host's estimator corrected, then re-checks every edge of a
  /// node moved by at least options().correction_tolerance (length <= r_max and clear), removes
  /// the invalid ones and joins those nodes to nodes that came within reach. A correction with
  /// the node's own pose re-checks it whatever the tolerance (a repair after the map changed).
  /// All corrections are validated before anything changes.
  GraphUpdateResult updateNodePoses(const MapView& map,
                                    const std::vector<NodePoseCorrection>& corrections) {
    validateCorrections(corrections);
    since_node_.clear();  // observed in the frame before the correction
    std::vector<std::size_t> moved;
    GraphUpdateResult result;
    for (const NodePoseCorrection& c : corrections) {
      PoseNode& n = nodes_[c.index];
      const double distance = (c.p_W - n.p_W).norm();
      hash_.move(c.index, n.p_W, c.p_W);
      n.p_W = c.p_W;
      n.yaw = wrapAngle(c.yaw);
      if (distance > 0.0 && distance < options_.correction_tolerance) {
        ++result.nodes_within_tolerance;
        continue;
      }
      moved.push_back(c.index);
    }
    std::sort(moved.begin(), moved.end());
    moved.erase(std::unique(moved.begin(), moved.end()), moved.end());

    std::unordered_set<std::uint64_t> seen;
    for (std::size_t a : moved) {
      const std::vector<PoseEdge> old = adjacency_[a];
      for (const PoseEdge& e : old) {
        if (!seen.insert(edgeKey(a, e.to)).second) continue;
        ++result.edges_checked;
        const double length = (nodes_[a].p_W - nodes_[e.to].p_W).norm();
        if (length > options_.r_max ||
            !map.isCapsuleFree(nodes_[a].p_W, nodes_[e.to].p_W, options_.vehicle_radius)) {
          removeEdge(a, e.to);
          ++result.edges_removed;
        } else {
          setLength(a, e.to, length);
        }
      }
    }
    for (std::size_t a : moved) {
      for (std::size_t b : nodesWithin(nodes_[a].p_W, options_.r_max)) {
        if (b == a || !seen.insert(edgeKey(a, b)).second || hasEdge(a, b)) continue;
        ++result.edges_checked;
        if (tryConnect(map, a, b)) ++result.edges_added;
      }
    }
    return result;
  }

 private:
  void requireNode(std::size_t k, const std::string& what) const {
    if (k >= nodes_.size()) {
      throw Error(what + " must be < " + std::to_string(nodes_.size()) + " (the node count), got " +
                  std::to_string(k));
    }
  }
  static std::uint64_t edgeKey(std::size_t a, std::size_t b) {
    if (a > b) std::swap(a, b);
    return (static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint64_t>(b);
  }
  bool tryConnect(const MapView& map, std::size_t a, std::size_t b) {
    if (a == b) return false;
    const double length = (nodes_[a].p_W - nodes_[b].p_W).norm();
    if (length > options_.r_max) return false;
    if (!map.isCapsuleFree(nodes_[a].p_W, nodes_[b].p_W, options_.vehicle_radius)) return false;
    adjacency_[a].push_back(PoseEdge{b, length});
    adjacency_[b].push_back(PoseEdge{a, length});
    ++edge_count_;
    return true;
  }
  void removeEdge(std::size_t a, std::size_t b) {
    const auto drop = [](std::vector<PoseEdge>& list, std::size_t to) {
      list.erase(std::remove_if(list.begin(), list.end(),
                                [to](const PoseEdge& e) { return e.to == to; }),
                 list.end());
    };
    drop(adjacency_[a], b);
    drop(adjacency_[b], a);
    --edge_count_;
  }
  void setLength(std::size_t a, std::size_t b, double length) {
    for (PoseEdge& e : adjacency_[a]) if (e.to == b) e.length = length;
    for (PoseEdge& e : adjacency_[b]) if (e.to == a) e.length = length;
  }
  /// Changed voxels of one r_max hash cell, and per cell of four voxels their centres.
  struct ChangedCell {
    Aabb box;
    std::vector<Vec3> centres;
  };
  struct ChangedGroup {
    Aabb box;
    std::unordered_map<std::int64_t, ChangedCell> cells;
  };
  static double distancePointSegment(const Vec3& q, const Vec3& a, const Vec3& b) {
    const Vec3 ab = b - a;
    const double n2 = ab.squaredNorm();
    const double t = n2 > 0.0 ? std::clamp((q - a).dot(ab) / n2, 0.0, 1.0) : 0.0;
    return (a + t * ab - q).norm();
  }
  /// Re-checks the edges whose capsule's bounding box overlaps `box`: both end points of such an
  /// edge lie within r_max + vehicle_radius of the box, so the hash look-up finds them. With
  /// `may_block`, only the edges it says something changed near (the others are left unseen).
  void revalidateBox(const MapView& map, const Aabb& box, std::unordered_set<std::uint64_t>& seen,
                     GraphUpdateResult& result) {
    revalidateBox(map, box, seen, result, [](const Vec3&, const Vec3&) { return true; });
  }
  template <typename MayBlock>
  void revalidateBox(const MapView& map, const Aabb& box, std::unordered_set<std::uint64_t>& seen,
                     GraphUpdateResult& result, MayBlock&& may_block) {
    const double r = options_.vehicle_radius;
    const double reach = options_.r_max + r;
    std::vector<std::size_t> near;
    hash_.forEachInBox(box.min.array() - reach, box.max.array() + reach,
                       [&](std::size_t k) { near.push_back(k); });
    std::vector<PoseEdge> old;
    for (std::size_t a : near) {
      old = adjacency_[a];
      for (const PoseEdge& e : old) {
        const Vec3& pa = nodes_[a].p_W;
        const Vec3& pb = nodes_[e.to].p_W;
        const Vec3 lo = pa.cwiseMin(pb).array() - r;
        const Vec3 hi = pa.cwiseMax(pb).array() + r;
        if ((lo.array() > box.max.array()).any() || (hi.array() < box.min.array()).any()) continue;
        const std::uint64_t key = edgeKey(a, e.to);
        if (seen.count(key) != 0 || !may_block(pa, pb)) continue;
        seen.insert(key);
        ++result.edges_checked;
        if (!map.isCapsuleFree(pa, pb, r)) {
          removeEdge(a, e.to);
          ++result.edges_removed;
        }
      }
    }
  }

  PoseGraphOptions options_;
  std::vector<PoseNode> nodes_;
  std::vector<std::vector<PoseEdge>> adjacency_;
  std::size_t edge_count_ = 0;
  detail::SpatialHash hash_;
  double travelled_ = 0.0;           ///< [m] path length since the last node
  std::optional<Vec3> last_observed_;
  /// States observed since the last node (the newest kMaxSinceNode), for observe()'s corner rule.
  static constexpr std::size_t kMaxSinceNode = 64;
  std::vector<FlatState> since_node_;
};

}  // namespace real
