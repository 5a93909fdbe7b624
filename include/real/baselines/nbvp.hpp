#pragma once

#include <cstdint>
#include <optional>
#include <random>
#include <vector>

#include "real/baselines/baseline_vehicle.hpp"
#include "real/core/types.hpp"
#include "real/map/map_view.hpp"

namespace real {

/// Options of the receding-horizon next-best-view planner (Bircher et al., ICRA 2016;
/// docs/baselines.md). Defaults are the paper's and its published configuration's, except
/// where noted.
struct NbvpOptions {
  BaselineVehicle vehicle;  ///< the same vehicle, sensor and map as REAL
  double lambda = 0.5;      ///< [1/m] degressive coefficient: gain x exp(-lambda cost)
  /// [m] longest tree edge; unset = the vehicle's trajectory_length (l_traj), REAL's step
  /// length (the published configuration's 1 m was tuned for 0.2 m/s flight).
  std::optional<double> extension_range;
  int initial_nodes = 30;   ///< N_T: the tree grows to at least this many nodes
  /// N_TOL: the tree grows on until a positive gain is found or it holds this many nodes; at
  /// this size without gain, exploration is solved.
  int max_nodes = 200;
  double zero_gain = 0.0;   ///< [m^3] g_zero: a branch gain above this counts as gain
  /// [m] range of the gain's view frustum; unset = the sensor's max_range.
  std::optional<double> gain_range;
  /// The tree stops growing after attempts_per_node x max_nodes samples (a vehicle boxed in by
  /// unknown space cannot grow any edge; the published planner would sample forever).
  int attempts_per_node = 30;
  std::uint64_t seed = 1;   ///< the sampler's seed: same seed, same tree

  double extensionRange() const { return extension_range.value_or(vehicle.trajectory_length); }
  double gainRange() const { return gain_range.value_or(vehicle.max_range); }

  /// Throws real::Error naming the first invalid field ("NbvpOptions.lambda must be >= 0, got -1").
  void validate() const;
};

/// One node of the tree: a configuration xi = (p, yaw).
struct NbvNode {
  Vec3 p_W = Vec3::Zero();  ///< [m]
  double yaw = 0.0;         ///< [rad]
  int parent = -1;          ///< index, -1 for the root
  double cost = 0.0;        ///< [m] path length from the root
  double visible = 0.0;     ///< [m^3] Visible(M, xi): unmapped volume seen from xi
  double gain = 0.0;        ///< [m^3] Gain(n) = Gain(parent) + Visible(M, xi) exp(-lambda cost)
};

/// Expected outcomes of one tree.
enum class NbvStatus {
  Found,      ///< best() has a gain above zero_gain: fly the first edge of its branch
  NoGain,     ///< max_nodes reached without gain: exploration is solved (the paper's end)
  Stuck,      ///< the tree could not grow (no clear edge from the root) and holds no gain
};

/// The value's name, e.g. "found" (static storage).
inline const char* toString(NbvStatus value) {
  switch (value) {
    case NbvStatus::Found: return "found";
    case NbvStatus::NoGain: return "no-gain";
    case NbvStatus::Stuck: return "stuck";
  }
  return "unknown";
}

struct NbvTree {
  NbvStatus status = NbvStatus::Stuck;
  std::vector<NbvNode> nodes;  ///< nodes[0] is the root
  int best = 0;                ///< node of the largest gain
  std::size_t samples = 0;     ///< sampling attempts made

  /// Node indices from the root's child to best (empty when best is the root).
  std::vector<int> bestBranch() const;
};

/// Visible(M, xi): the volume of Unknown voxels of V whose centre lies in the camera's view
/// frustum at (p_W, yaw) (cameraPoseFromBody), within `range` of p_W, and is not hidden behind
/// an Occupied voxel (the segment from p_W to the centre is sampled every half voxel; unknown
/// voxels do not hide, as in the published planner).
double visibleUnmappedVolume(const MapView& map, const PinholeCamera& camera, const Vec3& p_W, double yaw,
                             double range);

/// The planner's random source: std::mt19937_64, whose sequence the C++ standard fixes, mapped
/// to [0, 1) by its top 53 bits, so a seed gives the same tree on every platform.
class NbvSampler {
 public:
  explicit NbvSampler(std::uint64_t seed) : engine_(seed) {}
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

 private:
  std::mt19937_64 engine_;
};

/// Grows the receding-horizon RRT of NBVP from `root` (its p and yaw): samples uniform in V
/// (the published planner's sphere around the root, clipped to V, covers all of V), each
/// extended from the nearest node by at most extensionRange() and kept when the straight edge
/// is clear in known free space (capsule of the vehicle's sample clearance; unknown is never
/// free), with a uniform random yaw. `previous_branch` (the rest of the last best branch) is
/// re-inserted first as a chain from the root, as far as its edges stay clear. The tree grows
/// until it holds initial_nodes and a gain above zero_gain, or max_nodes.
NbvTree growNbvTree(const MapView& map, const FlatState& root, const std::vector<NbvNode>& previous_branch,
                    NbvSampler& sampler, const NbvpOptions& options);

}  // namespace real
