#pragma once

#include <cstddef>
#include <cstdint>

#include "real/core/error.hpp"
#include "real/map/map_view.hpp"

namespace real::detail {

/// Dense indexing of the voxels of V (those whose centre lies in the exploration volume), shared
/// by the occupancy map's mirror grids, the frontier and the clusters. Linear index is x-fastest.
class VoxelGrid {
 public:
  VoxelGrid() = default;
  /// The grid of every voxel of `map`'s V.
  explicit VoxelGrid(const MapView& map) : lo_(map.minVoxel()) {
    dims_ = (map.maxVoxel() - lo_).array() + 1;
    require((dims_.array() > 0).all(), "VoxelGrid: bounds hold no voxel centre");
    size_ = static_cast<std::size_t>(dims_.x()) * static_cast<std::size_t>(dims_.y()) *
            static_cast<std::size_t>(dims_.z());
  }

  const VoxelIndex& lowest() const { return lo_; }
  const VoxelIndex& dims() const { return dims_; }
  std::size_t size() const { return size_; }
  std::ptrdiff_t strideY() const { return dims_.x(); }
  std::ptrdiff_t strideZ() const { return static_cast<std::ptrdiff_t>(dims_.x()) * dims_.y(); }

  bool contains(const VoxelIndex& v) const {
    const VoxelIndex l = v - lo_;
    return (l.array() >= 0).all() && (l.array() < dims_.array()).all();
  }
  /// Linear index of a voxel known to be inside (check contains() first).
  std::size_t linear(const VoxelIndex& v) const {
    const VoxelIndex l = v - lo_;
    return (static_cast<std::size_t>(l.z()) * static_cast<std::size_t>(dims_.y()) +
            static_cast<std::size_t>(l.y())) * static_cast<std::size_t>(dims_.x()) +
           static_cast<std::size_t>(l.x());
  }
  VoxelIndex voxel(std::size_t linear_index) const {
    const std::size_t nx = static_cast<std::size_t>(dims_.x());
    const std::size_t ny = static_cast<std::size_t>(dims_.y());
    const int x = static_cast<int>(linear_index % nx);
    const int y = static_cast<int>((linear_index / nx) % ny);
    const int z = static_cast<int>(linear_index / (nx * ny));
    return VoxelIndex(x, y, z) + lo_;
  }

 private:
  VoxelIndex lo_ = VoxelIndex::Zero();
  VoxelIndex dims_ = VoxelIndex::Zero();
  std::size_t size_ = 0;
};

/// The six face neighbours (distance = one resolution, eq. 1).
inline const VoxelIndex* faceNeighbourOffsets() {
  static const VoxelIndex kOffsets[6] = {VoxelIndex(1, 0, 0),  VoxelIndex(-1, 0, 0),
                                         VoxelIndex(0, 1, 0),  VoxelIndex(0, -1, 0),
                                         VoxelIndex(0, 0, 1),  VoxelIndex(0, 0, -1)};
  return kOffsets;
}

}  // namespace real::detail
