#include "real/planning/detail/graph_bridge.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

#include "real/core/error.hpp"
#include "real/planning/astar.hpp"

namespace real::detail {

void GraphBridgeOptions::validate() const {
  detail::requirePositive(join_distance, "GraphBridgeOptions.join_distance");
  detail::requirePositive(view_distance, "GraphBridgeOptions.view_distance");
  detail::requireNonNegative(sight_radius, "GraphBridgeOptions.sight_radius");
}

namespace {

/// Component label of every node (connected components of the undirected graph).
std::vector<int> componentsOf(const PoseGraph& graph) {
  std::vector<int> label(graph.size(), -1);
  int next = 0;
  for (std::size_t k = 0; k < graph.size(); ++k) {
    if (label[k] >= 0) continue;
    std::vector<std::size_t> stack{k};
    label[k] = next;
    while (!stack.empty()) {
      const std::size_t a = stack.back();
      stack.pop_back();
      for (const PoseEdge& e : graph.edges(a)) {
        if (label[e.to] < 0) {
          label[e.to] = next;
          stack.push_back(e.to);
        }
      }
    }
    ++next;
  }
  return label;
}

/// The six face steps of a voxel.
constexpr int kFaceSteps[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};

/// The bridges' search space, flooded breadth-first: the 6-connected voxels of V whose ball of
/// `radius` is free (unknown is never free). Voxels are kept in the order reached, each with the
/// one it was reached from.
class FreeBallFlood {
 public:
  static constexpr std::uint32_t kSeed = 0xffffffffu;  ///< parent of a seed

  FreeBallFlood(const MapView& map, double radius)
      : map_(map), radius_(radius), lo_(map.minVoxel()), dims_(map.maxVoxel() - lo_ + VoxelIndex::Ones()) {
    if ((dims_.array() > 0).all()) state_.assign(static_cast<std::size_t>(dims_.prod()), kUntested);
  }

  bool inside(const VoxelIndex& v) const {
    return !state_.empty() && ((v - lo_).array() >= 0).all() && ((v - lo_).array() < dims_.array()).all();
  }
  /// Queues p_W's voxel whatever its ball (the vehicle or a node is there); false when outside
  /// V or already reached.
  bool seed(const Vec3& p_W) {
    const VoxelIndex v = map_.voxelOf(p_W);
    if (!inside(v) || state_[linear(v)] != kUntested) return false;
    push(v, kSeed);
    return true;
  }
  /// Pops voxels in the order reached, from `next`, and stops at the first non-seed one for
  /// which stop(i) holds, returning its index; -1 when the flood is exhausted. Each popped voxel
  /// queues its untested face neighbours whose ball is free.
  template <typename Stop>
  std::int64_t run(const Stop& stop) {
    for (; next_ < order_.size(); ++next_) {
      const std::uint32_t i = static_cast<std::uint32_t>(next_);
      ++popped_;
      if (parent_[i] != kSeed && stop(i)) {
        ++next_;
        return i;
      }
      for (const auto& d : kFaceSteps) {
        const VoxelIndex n = order_[i] + VoxelIndex(d[0], d[1], d[2]);
        if (!inside(n) || state_[linear(n)] != kUntested) continue;
        state_[linear(n)] = kBlocked;
        if (map_.isSphereFree(map_.centerOf(n), radius_)) push(n, i);
      }
    }
    return -1;
  }
  bool reached(const VoxelIndex& v) const { return inside(v) && state_[linear(v)] == kReached; }
  const VoxelIndex& voxel(std::uint32_t i) const { return order_[i]; }
  std::uint32_t parent(std::uint32_t i) const { return parent_[i]; }
  std::size_t popped() const { return popped_; }

 private:
  enum : char { kUntested = 0, kBlocked = 1, kReached = 2 };
  std::size_t linear(const VoxelIndex& v) const {
    const VoxelIndex l = v - lo_;
    return (static_cast<std::size_t>(l.z()) * dims_.y() + l.y()) * dims_.x() + l.x();
  }
  void push(const VoxelIndex& v, std::uint32_t from) {
    state_[linear(v)] = kReached;
    order_.push_back(v);
    parent_.push_back(from);
  }

  const MapView& map_;
  double radius_;
  VoxelIndex lo_, dims_;
  std::vector<char> state_;  ///< by linear voxel index
  std::vector<VoxelIndex> order_;
  std::vector<std::uint32_t> parent_;
  std::size_t next_ = 0, popped_ = 0;
};

/// Breadth-first search over the bridges' search space (balls of vehicle_radius +
/// resolution / 2), from start_W and `seed_nodes`, to the first voxel (not a seed) whose centre
/// satisfies `stop`; then nodes along the way, each joined to the one before by a clear edge of
/// at most node_spacing. Nothing is added when no voxel stops it.
template <typename Stop>
GraphBridgeResult searchAndBridge(const MapView& map, PoseGraph& graph, const Vec3& start_W,
                                  const std::vector<std::size_t>& seed_nodes, double time, const Stop& stop) {
  GraphBridgeResult out;
  const double edge_radius = graph.options().vehicle_radius;
  FreeBallFlood flood(map, edge_radius + 0.5 * map.resolution());
  std::vector<Vec3> seed_position;  // where the way begins, for seeds (by reached order)
  if (flood.seed(start_W)) seed_position.push_back(start_W);
  for (std::size_t k : seed_nodes) {
    if (flood.seed(graph.node(k).p_W)) seed_position.push_back(graph.node(k).p_W);
  }
  const std::int64_t goal = flood.run([&](std::uint32_t i) { return stop(map.centerOf(flood.voxel(i))); });
  out.voxels_searched = flood.popped();
  if (goal < 0) return out;

  // The way back to its seed, start side first.
  std::vector<std::uint32_t> chain;
  for (std::uint32_t i = static_cast<std::uint32_t>(goal);; i = flood.parent(i)) {
    chain.push_back(i);
    if (flood.parent(i) == FreeBallFlood::kSeed) break;
  }
  std::reverse(chain.begin(), chain.end());
  out.way_W.push_back(seed_position[chain.front()]);  // seeds are the first voxels reached
  for (std::size_t k = 1; k < chain.size(); ++k) out.way_W.push_back(map.centerOf(flood.voxel(chain[k])));

  // Nodes along it, each joined to the one before by a clear edge of at most node_spacing.
  const std::vector<Vec3>& w = out.way_W;
  const double spacing = graph.options().node_spacing;
  Vec3 last = w.front();
  for (std::size_t k = 1; k < w.size(); ++k) {
    const bool end = k + 1 == w.size();
    if (!end && (w[k + 1] - last).norm() <= spacing && map.isCapsuleFree(last, w[k + 1], edge_radius)) continue;
    const Vec3 d = (end ? w[k] - w[k - 1] : w[k + 1] - w[k]);
    const double yaw = std::atan2(d.y(), d.x());
    out.added.push_back(graph.addNode(map, w[k], yaw, time));
    last = w[k];
  }
  out.status = GraphBridgeStatus::Bridged;
  return out;
}

/// The nodes of the component the position start_W reaches (through its links), and each
/// node's component label.
std::vector<std::size_t> startComponent(const MapView& map, const PoseGraph& graph, const Vec3& start_W,
                                        const std::vector<int>& label, std::vector<char>& start_component) {
  start_component.assign(graph.size(), 0);
  for (const PoseEdge& link : graph.connectPosition(map, start_W)) start_component[label[link.to]] = 1;
  std::vector<std::size_t> nodes;
  for (std::size_t k = 0; k < graph.size(); ++k) {
    if (start_component[label[k]]) nodes.push_back(k);
  }
  return nodes;
}

}  // namespace

GraphBridgeResult bridgeGraph(const MapView& map, PoseGraph& graph, const Vec3& start_W,
                              const std::vector<std::size_t>& target_nodes, double time,
                              const GraphBridgeOptions& options) {
  options.validate();
  detail::requireFinite(start_W, "bridgeGraph start_W");
  detail::requireFinite(time, "bridgeGraph time");
  for (std::size_t t : target_nodes) {
    detail::require(t < graph.size(), "bridgeGraph target node must be < " + std::to_string(graph.size()) +
                                          " (the node count), got " + std::to_string(t));
  }
  const std::vector<int> label = componentsOf(graph);
  std::vector<char> start_component, target_component(graph.size(), 0);  // by label
  const std::vector<std::size_t> seed_nodes = startComponent(map, graph, start_W, label, start_component);
  for (std::size_t t : target_nodes) {
    if (!start_component[label[t]]) target_component[label[t]] = 1;
  }
  if (std::none_of(target_component.begin(), target_component.end(), [](char c) { return c != 0; })) {
    GraphBridgeResult out;
    out.status = GraphBridgeStatus::AlreadyConnected;
    return out;
  }
  const double edge_radius = graph.options().vehicle_radius;
  const auto joins = [&](const Vec3& c_W) {
    for (std::size_t k : graph.nodesWithin(c_W, options.join_distance)) {
      if (target_component[label[k]] && map.isCapsuleFree(c_W, graph.node(k).p_W, edge_radius)) return true;
    }
    return false;
  };
  return searchAndBridge(map, graph, start_W, seed_nodes, time, joins);
}

bool isEnclosed(const MapView& map, const Vec3& p_W, double radius, std::size_t pocket_voxels) {
  detail::requireFinite(p_W, "isEnclosed p_W");
  detail::requireNonNegative(radius, "isEnclosed radius");
  detail::require(pocket_voxels >= 1, "isEnclosed pocket_voxels must be >= 1, got 0");
  const double r = radius + 0.5 * map.resolution();
  const VoxelIndex lo = map.minVoxel(), hi = map.maxVoxel();
  const auto inside = [&](const VoxelIndex& v) { return (v.array() >= lo.array()).all() && (v.array() <= hi.array()).all(); };
  // A flood of at most pocket_voxels + 1 voxels: a small set and linear look-ups suffice.
  std::vector<VoxelIndex> seen{map.voxelOf(p_W)};
  std::size_t reached = 0;  // voxels of the pocket (those with a free ball), p_W's own not counted
  for (std::size_t next = 0; next < seen.size(); ++next) {
    for (const auto& d : kFaceSteps) {
      const VoxelIndex n = seen[next] + VoxelIndex(d[0], d[1], d[2]);
      if (!inside(n) || std::find(seen.begin(), seen.end(), n) != seen.end()) continue;
      if (!map.isSphereFree(map.centerOf(n), r)) continue;
      seen.push_back(n);
      if (++reached >= pocket_voxels) return false;
    }
  }
  return true;
}

std::size_t reachableNodes(const MapView& map, const PoseGraph& graph, const Vec3& p_W) {
  detail::requireFinite(p_W, "reachableNodes p_W");
  FreeBallFlood flood(map, graph.options().vehicle_radius + 0.5 * map.resolution());
  if (!flood.seed(p_W)) return 0;
  flood.run([](std::uint32_t) { return false; });
  std::size_t reached = 0;
  for (std::size_t k = 0; k < graph.size(); ++k) {
    const VoxelIndex v = map.voxelOf(graph.node(k).p_W);
    bool hit = false;
    for (int dz = -1; dz <= 1 && !hit; ++dz) {
      for (int dy = -1; dy <= 1 && !hit; ++dy) {
        for (int dx = -1; dx <= 1 && !hit; ++dx) hit = flood.reached(v + VoxelIndex(dx, dy, dz));
      }
    }
    if (hit) ++reached;
  }
  return reached;
}

GraphBridgeResult bridgeToView(const MapView& map, PoseGraph& graph, const Vec3& start_W,
                               const std::vector<Vec3>& cells_W, double time, const GraphBridgeOptions& options) {
  options.validate();
  detail::requireFinite(start_W, "bridgeToView start_W");
  detail::requireFinite(time, "bridgeToView time");
  for (std::size_t i = 0; i < cells_W.size(); ++i) detail::requireFinite(cells_W[i], "bridgeToView cells_W[" + std::to_string(i) + "]");
  GraphBridgeResult out;
  if (cells_W.empty()) {
    out.status = GraphBridgeStatus::AlreadyConnected;
    return out;
  }
  const std::vector<int> label = componentsOf(graph);
  std::vector<char> start_component;
  const std::vector<std::size_t> seed_nodes = startComponent(map, graph, start_W, label, start_component);
  const double d2 = options.view_distance * options.view_distance;
  const auto sees = [&](const Vec3& c_W) {
    for (const Vec3& q : cells_W) {
      if ((q - c_W).squaredNorm() <= d2 && map.isCapsuleFree(c_W, q, options.sight_radius)) return true;
    }
    return false;
  };
  return searchAndBridge(map, graph, start_W, seed_nodes, time, sees);
}

GraphRepairResult repairGraph(const MapView& map, PoseGraph& graph, const Vec3& start_W,
                              const std::vector<std::size_t>& target_nodes, double radius, double time,
                              const GraphBridgeOptions& options) {
  options.validate();
  requireFinite(start_W, "repairGraph start_W");
  require(std::isfinite(radius) && radius >= 0.0, "repairGraph radius must be finite and >= 0, got " + std::to_string(radius));
  for (std::size_t k : target_nodes) graph.node(k);  // throws for an unknown index
  GraphRepairResult r;
  std::vector<NodePoseCorrection> same;
  for (std::size_t k : graph.nodesWithin(start_W, radius)) {
    same.push_back(NodePoseCorrection{k, graph.node(k).p_W, graph.node(k).yaw});
  }
  r.edges_added = graph.updateNodePoses(map, same).edges_added;
  const auto reachesATarget = [&] {
    const ShortestPathTree tree = shortestPathTree(graph, start_W, graph.connectPosition(map, start_W), target_nodes);
    return std::any_of(target_nodes.begin(), target_nodes.end(), [&](std::size_t k) { return tree.reachable(k); });
  };
  r.joined = r.edges_added > 0 && reachesATarget();
  if (!r.joined) {
    r.bridge_tried = true;
    r.bridge = bridgeGraph(map, graph, start_W, target_nodes, time, options);
    r.joined = r.bridge.status != GraphBridgeStatus::NotConnected && reachesATarget();
  }
  return r;
}

}  // namespace real::detail
