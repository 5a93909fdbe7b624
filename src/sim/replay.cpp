#include "real/sim/replay.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "real/core/error.hpp"
#include "real/map/detail/voxel_grid.hpp"
#include "real/map/occupancy_map.hpp"
#include "real/sim/agent.hpp"

namespace real::sim {

void ReplayOptions::validate() const {
  real::detail::requirePositive(rate, "ReplayOptions.rate");
  real::detail::requirePositive(plan_spacing, "ReplayOptions.plan_spacing");
  real::detail::require(max_plan_points >= 2,
                        "ReplayOptions.max_plan_points must be >= 2, got " + std::to_string(max_plan_points));
}

ReplayRecorder::ReplayRecorder(const MapView& map, const ReplayOptions& options) : options_(options) {
  options_.validate();
  const real::detail::VoxelGrid grid(map);
  recording_.resolution = map.resolution();
  recording_.grid_lo = grid.lowest();
  recording_.grid_dims = grid.dims();
  states_.assign(grid.size(), static_cast<std::uint8_t>(Occupancy::Unknown));
}

void ReplayRecorder::record(double t, const std::string& mode, const Agent& agent,
                            const std::vector<Vec3>& graph_path_W) {
  ReplayFrame frame;
  frame.t = t;
  frame.mode = mode;
  const MapView& map = agent.map();
  recordOccupied(map, frame);
  ReplayAgentState state;
  agent.replayState(state);
  recordFrontier(state, map, frame);
  recordGraph(agent, frame);
  recordPlan(t, agent, frame);
  frame.graph_path_W = graph_path_W;
  recording_.frames.push_back(std::move(frame));
  // The next frame is due one period after this one, on the grid of periods from t = 0.
  const double period = 1.0 / options_.rate;
  while (next_t_ <= t + 1e-9) next_t_ += period;
}

void ReplayRecorder::recordOccupied(const MapView& map, ReplayFrame& frame) {
  const std::uint8_t* now = nullptr;
  if (const auto* octo = dynamic_cast<const OccupancyMap*>(&map); octo && octo->denseStates().size() == states_.size()) {
    now = octo->denseStates().data();  // the same states as occupancy(), in the same linear order
  } else {
    const real::detail::VoxelGrid grid(map);
    real::detail::require(grid.size() == states_.size(), "ReplayRecorder: the agent's map changed its bounds");
    scratch_states_.resize(states_.size());
    for (std::size_t i = 0; i < states_.size(); ++i) scratch_states_[i] = static_cast<std::uint8_t>(map.occupancy(grid.voxel(i)));
    now = scratch_states_.data();
  }
  // Few voxels change between frames: compare in blocks, and look inside a block only when it
  // differs (a block of unknown voxels turned free holds no occupied change, but is looked at).
  const auto occupied = static_cast<std::uint8_t>(Occupancy::Occupied);
  constexpr std::size_t kBlock = 64;
  for (std::size_t b = 0; b < states_.size(); b += kBlock) {
    const std::size_t n = std::min(kBlock, states_.size() - b);
    if (std::memcmp(states_.data() + b, now + b, n) == 0) continue;
    for (std::size_t i = b; i < b + n; ++i) {
      const bool was = states_[i] == occupied, is = now[i] == occupied;
      if (was != is) (is ? frame.occupied_added : frame.occupied_removed).push_back(static_cast<std::uint32_t>(i));
    }
    std::memcpy(states_.data() + b, now + b, n);
  }
}

void ReplayRecorder::recordFrontier(const ReplayAgentState& state, const MapView& map, ReplayFrame& frame) {
  const real::detail::VoxelGrid grid(map);
  std::vector<std::pair<std::uint32_t, std::uint32_t>> now;
  now.reserve(state.frontier.size());
  for (const auto& [cell, id] : state.frontier) {
    if (!grid.contains(cell)) continue;
    std::uint32_t number = 0;
    if (id != 0) {
      const auto it = cluster_numbers_.find(id);
      number = it != cluster_numbers_.end() ? it->second
                                            : cluster_numbers_.emplace(id, static_cast<std::uint32_t>(cluster_numbers_.size() + 1)).first->second;
    }
    now.emplace_back(static_cast<std::uint32_t>(grid.linear(cell)), number);
  }
  std::sort(now.begin(), now.end());
  // Merge the two sorted lists: cells only in the old are removed, new or re-clustered ones set.
  std::size_t i = 0, j = 0;
  while (i < frontier_.size() || j < now.size()) {
    if (j == now.size() || (i < frontier_.size() && frontier_[i].first < now[j].first)) {
      frame.frontier_removed.push_back(frontier_[i++].first);
    } else if (i == frontier_.size() || now[j].first < frontier_[i].first) {
      frame.frontier_set.push_back(now[j++]);
    } else {
      if (frontier_[i].second != now[j].second) frame.frontier_set.push_back(now[j]);
      ++i;
      ++j;
    }
  }
  frontier_ = std::move(now);
}

void ReplayRecorder::recordGraph(const Agent& agent, ReplayFrame& frame) {
  agent.graph(scratch_nodes_, scratch_edges_);
  std::size_t kept = 0;
  while (kept < nodes_.size() && kept < scratch_nodes_.size() && nodes_[kept] == scratch_nodes_[kept]) ++kept;
  frame.nodes_kept = kept;
  frame.nodes_new.assign(scratch_nodes_.begin() + static_cast<std::ptrdiff_t>(kept), scratch_nodes_.end());
  nodes_ = scratch_nodes_;

  std::vector<std::uint64_t> now;
  now.reserve(scratch_edges_.size());
  for (const auto& [a, b] : scratch_edges_) {
    real::detail::require(a >= 0 && b >= 0 && std::max(a, b) < (1 << 20),
                          "ReplayRecorder: pose-graph edge (" + std::to_string(a) + ", " + std::to_string(b) +
                              ") has a node index outside [0, 2^20)");
    now.push_back(ReplayRecording::edgeKey(std::min(a, b), std::max(a, b)));
  }
  std::sort(now.begin(), now.end());
  now.erase(std::unique(now.begin(), now.end()), now.end());
  std::set_difference(now.begin(), now.end(), edges_.begin(), edges_.end(), std::back_inserter(frame.edges_added));
  std::set_difference(edges_.begin(), edges_.end(), now.begin(), now.end(), std::back_inserter(frame.edges_removed));
  edges_ = std::move(now);
}

void ReplayRecorder::recordPlan(double t, const Agent& agent, ReplayFrame& frame) {
  const Trajectory& trajectory = agent.trajectory();
  if (trajectory.empty() || trajectory.endTime() <= t) return;
  const double from = std::max(t, trajectory.startTime());
  const double span = trajectory.endTime() - from;
  const int steps = std::max(1, std::min(options_.max_plan_points - 1,
                                         static_cast<int>(std::ceil(span / options_.plan_spacing))));
  for (int k = 0; k <= steps; ++k) frame.plan_W.push_back(trajectory.sample(from + span * k / steps).p_W);
}

}  // namespace real::sim
