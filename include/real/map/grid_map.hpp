#pragma once

#include <vector>

#include "real/map/map_view.hpp"

namespace real {

/// A dense in-memory voxel grid over V. Every voxel starts Unknown. Small and exact: the
/// reference backend for unit tests and for hand-built planner scenarios. Its clearance queries
/// are MapView's brute-force ones.
class GridMap final : public MapView {
 public:
  /// Throws real::Error when `bounds` is empty or `resolution` is not > 0.
  GridMap(const Aabb& bounds, double resolution) : bounds_(bounds), resolution_(resolution) {
    bounds.validate("GridMap bounds");
    detail::requirePositive(resolution, "GridMap resolution");
    lo_ = minVoxel();
    dims_ = (maxVoxel() - lo_).array() + 1;
    detail::require((dims_.array() > 0).all(), "GridMap bounds hold no voxel centre");
    cells_.assign(static_cast<std::size_t>(dims_.prod()), Occupancy::Unknown);
  }

  double resolution() const override { return resolution_; }
  const Aabb& bounds() const override { return bounds_; }
  Occupancy occupancy(const VoxelIndex& v) const override {
    const VoxelIndex l = v - lo_;
    if ((l.array() < 0).any() || (l.array() >= dims_.array()).any()) return Occupancy::Unknown;
    return cells_[linear(l)];
  }

  /// Sets one voxel; voxels outside V are ignored (nothing outside V is ever written).
  void set(const VoxelIndex& v, Occupancy state) {
    const VoxelIndex l = v - lo_;
    if ((l.array() < 0).any() || (l.array() >= dims_.array()).any()) return;
    cells_[linear(l)] = state;
  }
  /// Sets every voxel whose centre lies in `box` (clipped to V).
  void setBox(const Aabb& box, Occupancy state) {
    const VoxelIndex a = ((box.min / resolution_).array() - 0.5).ceil().cast<int>().matrix();
    const VoxelIndex b = ((box.max / resolution_).array() - 0.5).floor().cast<int>().matrix();
    for (int x = a.x(); x <= b.x(); ++x)
      for (int y = a.y(); y <= b.y(); ++y)
        for (int z = a.z(); z <= b.z(); ++z) set(VoxelIndex(x, y, z), state);
  }
  /// Sets every voxel of V.
  void fill(Occupancy state) { std::fill(cells_.begin(), cells_.end(), state); }

  /// Number of voxels per axis and the lowest voxel index of the grid.
  const VoxelIndex& dims() const { return dims_; }
  const VoxelIndex& lowestVoxel() const { return lo_; }

 private:
  std::size_t linear(const VoxelIndex& l) const {
    return (static_cast<std::size_t>(l.z()) * dims_.y() + l.y()) * dims_.x() + l.x();
  }

  Aabb bounds_;
  double resolution_;
  VoxelIndex lo_;
  VoxelIndex dims_;
  std::vector<Occupancy> cells_;
};

}  // namespace real
