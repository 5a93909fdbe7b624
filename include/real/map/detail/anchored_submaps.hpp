#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <unordered_map>
#include <vector>

#include <Eigen/Geometry>

#include "real/core/types.hpp"
#include "real/map/map_reanchoring.hpp"
#include "real/map/occupancy_map.hpp"

namespace real::detail {

/// The map's updates, grouped by anchor: each frame's log-odds updates (hit or miss, per voxel,
/// section III.B) are recorded in a submap tied to an anchor pose T_WA (the Explorer's map
/// anchor: the body pose where a stretch of frames began) as the anchor stood when the frame
/// was integrated. When an estimator
/// later moves anchors (a loop closure), fuse() rebuilds the whole map's log-odds with every
/// submap carried rigidly by its anchor's motion T_WA_now * T_WA_then^-1, so walls seen before
/// and after the correction land in the same voxels again.
///
/// Each submap holds its voxels' log-odds accumulated with OccupancyMap's own rule (start at 0,
/// add the hit or miss log-odds, clamp); fuse() adds the submaps in recording order with the
/// same clamping. With no anchor moved, a voxel updated from a single submap gets exactly its
/// incremental value; one updated from several can differ by the clamping order (the label
/// rarely does). Moved submaps are resampled by nearest neighbour from the target grid (no
/// holes), and every occupied source voxel is also carried forward to its target, so a wall
/// never loses a voxel to the resampling.
///
/// Frames recorded with no anchor (before the first node) are fixed in W.
class AnchoredSubmaps {
 public:
  /// The current pose of an anchor, by id.
  using AnchorPose = std::function<Eigen::Isometry3d(std::size_t anchor)>;

  /// Records for `map` (its grid and log-odds constants); the map must outlive this object.
  explicit AnchoredSubmaps(const OccupancyMap& map);

  /// Adds one frame's updates (the InsertResult `map` returned for it) to the submap of
  /// `anchor`, whose pose is T_WA now. A new submap starts when the anchor changes or after
  /// close(). Throws real::Error, nothing recorded, when `inserted` lacks its hit flags.
  void record(const InsertResult& inserted, std::optional<std::size_t> anchor,
              const Eigen::Isometry3d& T_WA);
  /// Ends the open submap: the next record() starts a new one. Call it when anchors move, so
  /// one submap never mixes frames from before and after a correction.
  void close();

  /// [m] the largest distance any recorded voxel centre would move under the anchors' current
  /// poses, from where the last fuse() put it (where it was recorded, before any fuse); 0 when
  /// no anchor moved since.
  double maxShift(const AnchorPose& anchor_pose) const;

  /// The map's log-odds (indexed by OccupancyMap::grid(), NaN = Unknown) rebuilt from every
  /// submap moved by its anchor from where it was recorded (not from the last fuse: resampling
  /// never accumulates). Closes the open submap first. Every submap is then placed at its
  /// anchor's pose (what refuse() starts from).
  std::vector<float> fuse(const AnchorPose& anchor_pose);

  /// What refuse() rewrote: the log-odds of `voxels` (linear indices of OccupancyMap::grid(),
  /// ascending; NaN = Unknown), or, when `full`, of the whole grid in `values`.
  struct Refused {
    bool full = false;
    std::vector<std::uint32_t> voxels;
    std::vector<float> values;
    std::size_t moved = 0;  ///< submaps placed anew (moved, or never fused before)
  };
  /// The incremental fuse(): only the submaps that need it are placed anew, at their anchor's
  /// pose now: those recorded since the last fuse, and those whose anchor now moves one of
  /// their voxels by at least `min_shift` [m] from where they were last placed. Every other
  /// submap stays where it was placed (its anchor's smaller motion is kept, not lost: it is
  /// applied once it reaches `min_shift`, as MapReanchorOptions::min_shift says of a whole
  /// correction). Returned: every voxel that a submap placed anew covered before or covers now,
  /// with the value fuse() would give it from all submaps where they are placed (the same
  /// additions in the same order, bit for bit: fuseAsPlaced()). The first call, before any fuse,
  /// fuses the whole map (`full`), since the map until then holds its frames in time order.
  /// Its cost grows with the moved submaps' footprint, not with the map (BM_MapReanchorFuseMine).
  Refused refuse(const AnchorPose& anchor_pose, double min_shift);
  /// The whole map's log-odds from every submap where the last fuse() / refuse() placed it, from
  /// scratch (what refuse() keeps equal to the map; for tests). Does not place anything.
  std::vector<float> fuseAsPlaced() const;

  std::size_t submaps() const { return closed_.size() + (open_.has_value() ? 1 : 0); }
  /// [B] memory held by the recorded submaps.
  std::size_t memoryBytes() const;

 private:
  /// Inclusive voxel bounds in the grid.
  struct Box {
    VoxelIndex lo, hi;
    bool intersects(const Box& o) const {
      return (lo.array() <= o.hi.array()).all() && (o.lo.array() <= hi.array()).all();
    }
  };
  /// Where fuseInto writes a submap moved by D: a copy shifted by whole voxels (`shift`; the
  /// identity is a shift by 0) or a resampling, and the grid voxels it can write (`box`; none
  /// when it lands outside V).
  struct Placement {
    std::optional<VoxelIndex> shift;
    std::optional<Box> box;
  };
  struct Submap {
    std::optional<std::size_t> anchor;
    Eigen::Isometry3d T_WA_then = Eigen::Isometry3d::Identity();
    Eigen::Isometry3d T_WA_fused = Eigen::Isometry3d::Identity();  ///< anchor where it is placed
    VoxelIndex lo = VoxelIndex::Zero();    ///< lowest voxel of the box
    VoxelIndex dims = VoxelIndex::Zero();  ///< box size in voxels
    std::vector<float> log_odds;           ///< box values, NaN = not updated by this submap
    bool placed = false;                   ///< fused at T_WA_fused by the last fuse() / refuse()
    Placement at;                          ///< where it is placed (valid when placed)
  };
  struct OpenSubmap {
    std::optional<std::size_t> anchor;
    Eigen::Isometry3d T_WA_then = Eigen::Isometry3d::Identity();
    std::unordered_map<std::uint32_t, float> log_odds;  ///< by the map's linear index
  };

  /// Where s is placed: T_WA_fused T_WA_then^-1 (identity for a submap with no anchor).
  Eigen::Isometry3d placedMotion(const Submap& s) const;
  /// [m] how far s's anchor now moves one of its voxels from where s is placed (0: no anchor).
  double pendingShift(const Submap& s, const AnchorPose& anchor_pose) const;
  Placement placement(const Submap& s, const Eigen::Isometry3d& D) const;
  /// Adds s moved by D (placed `at` = placement(s, D)) into `out`; with `clip`, only the voxels
  /// of `clip` whose `mask` byte is set.
  void fuseInto(const Submap& s, const Eigen::Isometry3d& D, const Placement& at, std::vector<float>& out,
                std::vector<float>& scratch, const Box* clip = nullptr,
                const std::vector<std::uint8_t>* mask = nullptr) const;
  /// The whole-voxel shift k that fuseInto's resampling of `s` under D amounts to, when it is
  /// one (tlo, thi: the moved box's bounds [m]); nullopt otherwise.
  std::optional<VoxelIndex> voxelShift(const Submap& s, const Eigen::Isometry3d& D, const Vec3& tlo,
                                       const Vec3& thi) const;
  float add(float value, float update) const;

  const OccupancyMap* map_;
  float hit_log_ = 0, miss_log_ = 0, clamp_min_log_ = 0, clamp_max_log_ = 0, occ_log_ = 0;
  std::vector<Submap> closed_;
  std::optional<OpenSubmap> open_;
  bool fused_once_ = false;
  // refuse()'s scratch, one entry per grid voxel, allocated at its first incremental call and
  // reset at the voxels it used: the values being rebuilt and which voxels are being rebuilt.
  std::vector<float> work_;
  std::vector<std::uint8_t> mask_;
};

}  // namespace real::detail
