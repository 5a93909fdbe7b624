#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "real/core/types.hpp"
#include "real/map/depth_image.hpp"
#include "real/map/detail/voxel_grid.hpp"
#include "real/map/map_view.hpp"

namespace octomap {
class OcTree;
}

namespace real {

namespace detail {
class ClearanceStencils;
class EndVoxelTable;
}

/// How a frame's rays are integrated (section III.B).
enum class InsertionMode {
  /// Default. The frame is downsampled to the voxel grid first: its returns are grouped by end
  /// voxel and ONE ray is traced per distinct end voxel, to the mean of the returns in it
  /// (truncated rays alike, grouped by the voxel their r_max end lies in). OctoMap's
  /// discretised insertion does the same to the voxel centre, which measured worse. A frame
  /// updates exactly Exact mode's voxels as hit; its free voxels are a thin rim short of the union
  /// of all rays, at the edges of ray fans (frustum sides, silhouettes): on the benchmark loop
  /// and random rooms 1-5 % of the reference's known voxels stay unknown, <= 0.06 % become
  /// known that the full cloud leaves unknown, and no voxel the full cloud finds occupied is
  /// free (tests/map/test_insertion_modes.cpp, docs/performance.md). A 640 x 480 frame costs
  /// about a tenth of Exact.
  Downsampled,
  /// Every ray traced with OctoMap's own DDA arithmetic: the map equals plain
  /// octomap::OcTree::insertPointCloud of the full float cloud voxel for voxel, in state and
  /// log-odds.
  Exact,
};

/// The value's name, e.g. "downsampled" (static storage).
inline const char* toString(InsertionMode value) {
  switch (value) {
    case InsertionMode::Downsampled: return "downsampled";
    case InsertionMode::Exact: return "exact";
  }
  return "unknown";
}

/// Options of the occupancy map (section III.B). Probabilities are OctoMap's defaults.
struct OccupancyMapOptions {
  double resolution = 0.3;  ///< [m] voxel edge, the paper's rho_oct (Table I)
  /// [m] the exploration volume V in the world frame W. No default: it is the problem's.
  Aabb bounds;
  double max_range = 6.0;  ///< [m] r_max: returns farther away become free rays of this length
  /// Clear free space along the rays of depth pixels that have no return (NaN, 0, inf), up to
  /// r_max. Off by default: a missing return is as often a dark, shiny or transparent surface
  /// close to the camera (glass, black plastic, a wet floor) as it is open space, and clearing
  /// along it would mark a real obstacle free. With it off such pixels leave the map unknown,
  /// which the planners treat as not free (safe).
  bool clear_no_return = false;
  InsertionMode insertion = InsertionMode::Downsampled;  ///< see InsertionMode
  double prob_hit = 0.7;               ///< [-] P(occupied | return in the voxel)
  double prob_miss = 0.4;              ///< [-] P(occupied | ray passes through the voxel)
  double clamp_min = 0.1192;           ///< [-] lower clamping probability
  double clamp_max = 0.971;            ///< [-] upper clamping probability
  double occupancy_threshold = 0.5;    ///< [-] a voxel at or above this is Occupied
  std::size_t max_voxels = 60000000;   ///< [voxels] cap on |V| (the dense mirror costs 9 B each)
  std::size_t max_points = 4000000;    ///< [points] largest frame accepted by one insertion

  /// Throws real::Error naming the first invalid field and its value.
  void validate() const;
};

/// What one integrated frame did. Voxels are listed once each and all lie inside V.
struct InsertResult {
  std::size_t points = 0;      ///< points (or pixels) offered
  std::size_t hits = 0;        ///< returns within r_max: their end voxel is updated as occupied
  std::size_t truncated = 0;   ///< returns beyond r_max, integrated as free rays of length r_max
  std::size_t no_return = 0;   ///< depth pixels without a return (cleared only if clear_no_return)
  std::size_t non_finite = 0;  ///< points with a NaN or infinite coordinate, skipped
  std::size_t occupied_updates = 0;  ///< distinct voxels updated as hit
  std::size_t free_updates = 0;      ///< distinct voxels updated as miss
  std::size_t rays = 0;  ///< rays traced: every point in Exact mode, one per end voxel in Downsampled
  std::vector<VoxelIndex> touched;   ///< every voxel this frame updated (hit or miss)
  std::vector<std::uint8_t> touched_hit;  ///< 1 where touched[i] was updated as hit, else 0
  std::vector<VoxelIndex> changed;   ///< the touched voxels whose Occupancy changed
};

/// World points p_W = T_WC * (camera.ray(u, v) * depth) of the pixels of `image` that have a
/// return, row-major. OccupancyMap::insertDepthImage integrates exactly these points.
std::vector<Vec3> backProjectDepth(const DepthImage& image, const PinholeCamera& camera,
                                   const Eigen::Isometry3d& T_WC);

/// The production map: an octomap::OcTree restricted to the exploration volume V, mirrored by
/// a dense grid over V that answers occupancy() in O(1) and clearance queries with precomputed
/// stencils. Conventions are MapView's: a voxel is in V iff its centre is; outside V is Unknown
/// and never written.
///
/// Integration (III.B) updates each voxel at most once per frame, an end voxel as hit, every
/// other voxel a ray passes through as miss ("occupied wins", as in OctoMap). Rays are traversed
/// with OctoMap's own 3-D DDA arithmetic; which rays is options.insertion's choice: one per end
/// voxel (Downsampled, the default) or every ray (Exact, which then equals plain
/// octomap::OcTree::insertPointCloud of the same float cloud voxel for voxel, in state *and*
/// log-odds, inside V). Free voxels are deduplicated on the dense grid of V. The octree itself is
/// brought up to date lazily, when octree() or save() is called (same log-odds, setNodeValue).
///
/// Not thread-safe, const members included (lazy octree, stencil cache).
class OccupancyMap final : public MapView {
 public:
  explicit OccupancyMap(const OccupancyMapOptions& options);
  ~OccupancyMap() override;
  OccupancyMap(const OccupancyMap&) = delete;
  OccupancyMap& operator=(const OccupancyMap&) = delete;
  OccupancyMap(OccupancyMap&&) noexcept;
  OccupancyMap& operator=(OccupancyMap&&) noexcept;

  double resolution() const override { return options_.resolution; }
  const Aabb& bounds() const override { return options_.bounds; }
  Occupancy occupancy(const VoxelIndex& v) const override {
    return grid_.contains(v) ? static_cast<Occupancy>(state_[grid_.linear(v)]) : Occupancy::Unknown;
  }
  /// Exact (the same touched set as MapView's brute force), reading the dense state bytes:
  /// spheres by separable per-axis gaps, capsules by sphere stencils swept along the axis.
  bool isSphereFree(const Vec3& c_W, double radius) const override;
  bool isCapsuleFree(const Vec3& a_W, const Vec3& b_W, double radius) const override;

  /// Integrates one depth frame taken by `camera` at pose T_WC (optical frame C in W). The
  /// effective r_max is min(options.max_range, camera.max_range). Throws real::Error, map
  /// unchanged, on a non-finite or non-rigid T_WC, an invalid camera or a size mismatch.
  InsertResult insertDepthImage(const DepthImage& image, const PinholeCamera& camera,
                                const Eigen::Isometry3d& T_WC);
  /// Integrates a point cloud given in W, measured from sensor origin o_W (LiDAR, stereo).
  /// Non-finite points are skipped and counted. Throws real::Error, map unchanged, on a
  /// non-finite origin or more than options.max_points points.
  InsertResult insertPointCloud(const std::vector<Vec3>& points_W, const Vec3& o_W);

  /// Start-up only: declares the Unknown voxels touched by the ball (c_W, radius) Free, as FUEL
  /// does for the take-off volume the vehicle sits in before its first frame. Known voxels are
  /// left alone (an Occupied voxel stays Occupied). The voxels set are returned as `touched` and
  /// `changed` (feed them to Frontier::update) and counted in `free_updates`.
  InsertResult setFreeSphere(const Vec3& c_W, double radius);

  /// Replaces every voxel's log-odds (indexed by grid(), NaN = Unknown), as
  /// AnchoredSubmaps::fuse computes them after a pose correction. Returns the voxels whose
  /// Occupancy changed as `changed` (feed them to Frontier::update). Throws real::Error, map
  /// unchanged, when the size differs from grid().size() or a value is infinite.
  InsertResult replaceLogOdds(const std::vector<float>& log_odds);
  /// Replaces the log-odds of some voxels only (linear indices of grid(), each at most once;
  /// NaN = Unknown), as AnchoredSubmaps::refuse computes them; the rest of the map is kept.
  /// Returns the voxels whose Occupancy changed as `changed`. Throws real::Error, map
  /// unchanged, when the sizes differ, an index is outside the grid or a value is infinite.
  InsertResult replaceLogOdds(const std::vector<std::uint32_t>& voxels, const std::vector<float>& log_odds);

  /// Writes the map as an OctoMap binary .bt file (max-likelihood states, what octovis shows).
  /// Throws real::Error naming `path` when it cannot be written.
  void save(const std::string& path) const;
  /// Replaces the map's contents by the voxels of V found in a .bt file. Throws real::Error
  /// naming `path` when it cannot be read or its resolution differs; the map is then unchanged.
  void load(const std::string& path);

  /// The underlying octree (brought up to date first).
  const octomap::OcTree& octree() const;
  /// [-] log-odds of one voxel of V, NaN when Unknown (the octree's value once synchronised).
  float logOdds(const VoxelIndex& v) const;
  const OccupancyMapOptions& options() const { return options_; }
  /// Number of known (Free or Occupied) voxels inside V.
  std::size_t knownCount() const { return known_count_; }
  /// The dense mirror: Occupancy of every voxel of V as a byte, indexed by grid() (read-only,
  /// for scans that must not pay a virtual call per voxel, such as the frontier's).
  const std::vector<std::uint8_t>& denseStates() const { return state_; }
  const detail::VoxelGrid& grid() const { return grid_; }

 private:
  InsertResult integrate(const std::vector<Vec3>& points, std::size_t free_only_tail,
                         const Vec3& o_W, double r_max, InsertResult result);
  InsertResult downsampleDepth(const DepthImage& image, const PinholeCamera& camera,
                               const Eigen::Isometry3d& T_WC, double r_max);
  InsertResult downsampleCloud(const std::vector<Vec3>& points_W, const Vec3& o_W, double r_max);
  void addEndPoint(const float* origin, double r_max, const float* p, InsertResult& result, bool is_return);
  InsertResult traceEndVoxels(const Vec3& o_W, InsertResult result);
  std::uint32_t beginFrame();
  void traverse(const float* origin, const float* end, std::uint32_t mark_free);
  void applyUpdate(std::uint32_t index, bool hit, InsertResult& result);
  void markDirty(std::uint32_t index) const;
  void syncOctree() const;

  OccupancyMapOptions options_;
  detail::VoxelGrid grid_;
  std::vector<float> log_odds_;          ///< NaN = Unknown
  std::vector<std::uint8_t> state_;      ///< Occupancy as a byte, for fast scans
  std::vector<std::uint32_t> mark_;      ///< per-frame marks: 2 * frame (free), + 1 (hit)
  std::uint32_t frame_ = 0;
  std::size_t known_count_ = 0;
  float hit_log_ = 0, miss_log_ = 0, clamp_min_log_ = 0, clamp_max_log_ = 0, occ_log_ = 0;
  double res_factor_ = 0;                    ///< 1 / resolution, as OctoMap computes keys
  std::vector<std::uint32_t> frame_voxels_;  ///< scratch: linear indices marked this frame
  std::vector<Vec3> scratch_points_;         ///< scratch: back-projected depth pixels
  mutable std::vector<std::uint32_t> dirty_;  ///< voxels whose log-odds the octree lacks
  mutable std::vector<std::uint8_t> dirty_flag_;
  mutable std::unique_ptr<octomap::OcTree> tree_;
  std::unique_ptr<detail::ClearanceStencils> stencils_;
  std::unique_ptr<detail::EndVoxelTable> end_voxels_;  ///< scratch: Downsampled's end voxels
};

}  // namespace real
