#pragma once
// Private to the local planner: the sphere clearance queries of one plan() call.

#include <cstdint>
#include <vector>

#include "real/map/map_view.hpp"

namespace real::detail {

/// Answers MapView's "is the closed ball of radius R around c free?" by the definition in
/// map_view.hpp (every voxel whose closed cube is within R of c is known Free inside V), for
/// many centres inside one region. Each voxel's state is read from the map at most once and kept
/// in a dense local array, so the few thousand overlapping spheres of a bank cost one
/// MapView::occupancy call per distinct voxel instead of one per voxel per sphere. With
/// `use_map_queries` it forwards to MapView::isSphereFree instead (the reference).
class SphereChecker {
 public:
  /// `region_W` must contain every centre that will be asked about.
  SphereChecker(const MapView& map, double radius, const Aabb& region_W, bool use_map_queries)
      : map_(map), radius_(radius), forward_(use_map_queries) {
    if (forward_) return;
    res_ = map.resolution();
    lo_ = map.voxelOf(region_W.min.array() - radius);
    const VoxelIndex hi = map.voxelOf(region_W.max.array() + radius);
    dims_ = (hi - lo_).array() + 1;
    states_.assign(static_cast<std::size_t>(dims_.prod()), kUnread);
  }

  int checks() const { return checks_; }

  bool isFree(const Vec3& c_W) {
    ++checks_;
    if (forward_) return map_.isSphereFree(c_W, radius_);
    const VoxelIndex a = map_.voxelOf(c_W.array() - radius_);
    const VoxelIndex b = map_.voxelOf(c_W.array() + radius_);
    // Squared distance from c to the voxel's slab on each axis, per index along that axis.
    for (int axis = 0; axis < 3; ++axis) {
      auto& d2 = axis_d2_[axis];
      d2.clear();
      for (int k = a(axis); k <= b(axis); ++k) {
        const double lo = k * res_, hi = lo + res_;
        const double d = std::max({lo - c_W(axis), 0.0, c_W(axis) - hi});
        d2.push_back(d * d);
      }
    }
    const double r2 = radius_ * radius_;
    for (int z = a.z(); z <= b.z(); ++z) {
      const double dz2 = axis_d2_[2][static_cast<std::size_t>(z - a.z())];
      if (dz2 > r2) continue;
      for (int y = a.y(); y <= b.y(); ++y) {
        const double dyz2 = dz2 + axis_d2_[1][static_cast<std::size_t>(y - a.y())];
        if (dyz2 > r2) continue;
        const std::size_t row =
            (static_cast<std::size_t>(z - lo_.z()) * dims_.y() + (y - lo_.y())) * dims_.x();
        for (int x = a.x(); x <= b.x(); ++x) {
          if (dyz2 + axis_d2_[0][static_cast<std::size_t>(x - a.x())] > r2) continue;
          std::uint8_t& s = states_[row + static_cast<std::size_t>(x - lo_.x())];
          if (s == kUnread) s = map_.occupancy(VoxelIndex(x, y, z)) == Occupancy::Free ? kFree : kBlocked;
          if (s == kBlocked) return false;
        }
      }
    }
    return true;
  }

 private:
  static constexpr std::uint8_t kUnread = 0, kFree = 1, kBlocked = 2;

  const MapView& map_;
  double radius_;
  bool forward_;
  double res_ = 0.0;
  VoxelIndex lo_ = VoxelIndex::Zero();
  VoxelIndex dims_ = VoxelIndex::Zero();
  std::vector<std::uint8_t> states_;
  std::vector<double> axis_d2_[3];
  int checks_ = 0;
};

}  // namespace real::detail
