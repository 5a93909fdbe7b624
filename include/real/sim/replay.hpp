#pragma once

#include <cstdint>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "real/core/types.hpp"
#include "real/map/map_view.hpp"

namespace real::sim {

class Agent;

/// Options of the replay recording behind real-explore's replay.html (docs/usage.md, "The
/// replay page"). The recording only reads the agent's state, so a run with it is the same run
/// as without it.
struct ReplayOptions {
  double rate = 1.0;           ///< [Hz] frames per simulated second
  double plan_spacing = 0.2;   ///< [s] time between the samples of the flown trajectory's rest
  int max_plan_points = 200;   ///< [-] at most this many samples of it (spaced wider when longer)
  /// Throws real::Error naming the field and its value.
  void validate() const;
};

/// A loop closure as the two true poses it joins.
struct ReplayLoopLink {
  double t = 0.0;                ///< [s] when the loop closed
  Vec3 current_W = Vec3::Zero();  ///< [m] true position of the keyframe that closed it
  Vec3 earlier_W = Vec3::Zero();  ///< [m] true position of the revisited keyframe
};

/// What the planner held at one frame, as changes from the frame before (the first frame's
/// changes are from nothing). Voxel sets are linear indices into ReplayRecording's grid
/// (x fastest, as detail::VoxelGrid numbers them), every list sorted ascending.
struct ReplayFrame {
  double t = 0.0;    ///< [s] simulated time
  std::string mode;  ///< the agent's mode at t ("local", "global", "loop-closing", ...)
  std::vector<std::uint32_t> occupied_added, occupied_removed;
  /// Frontier cells that left F_map, and cells that entered it or changed cluster, with the
  /// cluster they now belong to (a run-wide number, 0 for a cell in no cluster).
  std::vector<std::uint32_t> frontier_removed;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> frontier_set;
  /// Pose-graph nodes [planner frame]: the first `nodes_kept` are the previous frame's
  /// unchanged, `nodes_new` follow them (a loop correction that moved every node rewrites all).
  std::size_t nodes_kept = 0;
  std::vector<Vec3> nodes_new;
  /// Pose-graph edges as keys a * 2^20 + b (a < b node indices).
  std::vector<std::uint64_t> edges_added, edges_removed;
  /// The rest of the flown trajectory from t (the chosen local step, or the refined global
  /// path), sampled, and the graph path of the current global / loop-closing flight (empty
  /// in local exploration).
  std::vector<Vec3> plan_W;
  std::vector<Vec3> graph_path_W;
};

/// The whole replay of a run: the grid its voxel indices refer to, the frames, and the loop
/// links. Paths, coverage and pose error come from the RunRecord itself.
struct ReplayRecording {
  double resolution = 0.0;              ///< [m]
  VoxelIndex grid_lo = VoxelIndex::Zero();   ///< lowest voxel index inside V
  VoxelIndex grid_dims = VoxelIndex::Zero(); ///< voxels per axis
  std::vector<ReplayFrame> frames;
  std::vector<ReplayLoopLink> loops;

  /// Edge key of the pose-graph edge (a, b), a < b < 2^20.
  static std::uint64_t edgeKey(int a, int b) {
    return (static_cast<std::uint64_t>(a) << 20) | static_cast<std::uint64_t>(b);
  }
};

/// The occupied voxels, frontier cells with their clusters, pose graph and plan as the replay
/// needs them at one instant (filled by Agent::replayState; what an agent does not have stays
/// empty).
struct ReplayAgentState {
  /// F_map cells with the id of their cluster (0: in none). The ids are the agent's own.
  std::vector<std::pair<VoxelIndex, std::uint64_t>> frontier;
};

/// Turns the agent's state at each frame time into the changes of a ReplayFrame. Keeps the
/// previous frame's sets; one record() costs a scan of the map's voxels of V and of the
/// frontier, graph and plan.
class ReplayRecorder {
 public:
  /// Voxel indices refer to `map`'s grid of V (which must stay the same through the run).
  ReplayRecorder(const MapView& map, const ReplayOptions& options);

  /// Records the frame at time t: `agent`'s map, frontier, pose graph and trajectory, its mode,
  /// and the graph path of the flight it is on (empty when none).
  void record(double t, const std::string& mode, const Agent& agent, const std::vector<Vec3>& graph_path_W);
  void addLoop(const ReplayLoopLink& link) { recording_.loops.push_back(link); }
  /// [s] when the next frame is due.
  double nextTime() const { return next_t_; }

  const ReplayRecording& recording() const { return recording_; }
  ReplayRecording take() { return std::move(recording_); }

 private:
  void recordOccupied(const MapView& map, ReplayFrame& frame);
  void recordFrontier(const ReplayAgentState& state, const MapView& map, ReplayFrame& frame);
  void recordGraph(const Agent& agent, ReplayFrame& frame);
  void recordPlan(double t, const Agent& agent, ReplayFrame& frame);

  ReplayOptions options_;
  ReplayRecording recording_;
  double next_t_ = 0.0;
  std::vector<std::uint8_t> states_;    ///< per voxel of V: its Occupancy at the previous frame
  std::vector<std::uint8_t> scratch_states_;  ///< a map's states, for maps without a dense mirror
  std::vector<std::pair<std::uint32_t, std::uint32_t>> frontier_;  ///< sorted (cell, cluster)
  std::unordered_map<std::uint64_t, std::uint32_t> cluster_numbers_;  ///< agent id -> run-wide number
  std::vector<Vec3> nodes_;
  std::vector<std::uint64_t> edges_;    ///< sorted
  std::vector<Vec3> scratch_nodes_;
  std::vector<std::pair<int, int>> scratch_edges_;
};

}  // namespace real::sim
