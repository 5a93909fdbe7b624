#pragma once
// Private to the local planner: the sphere clearance queries of one plan() call.

#include <cstdint>
#include <vector>

#include "real/map/map_view.hpp"

namespace real::detail {

/// Answers MapView's "is the closed ball of radius R around c free?" by the definition in
/// map_view.hpp (every voxel whose closed cube is within R of c is known Free inside V), for
/// many centres inside one region. Each voxel's state is read from the map at most once and kept
/// as two bits (read, blocked) in rows along x, so the few thousand overlapping spheres of a
/// bank cost one MapView::occupancy call per distinct voxel, and a sphere costs one mask test
/// per row of voxels it touches instead of one test per voxel. With
/// `use_map_queries` it forwards to MapView::isSphereFree instead (the reference).
class SphereChecker {
 public:
  /// The local array covers the balls of radius `max_radius` centred in `region_W`; a ball
  /// reaching beyond it is answered by MapView::isSphereFree instead.
  SphereChecker(const MapView& map, double max_radius, const Aabb& region_W, bool use_map_queries)
      : map_(map), forward_(use_map_queries) {
    if (forward_) return;
    res_ = map.resolution();
    lo_ = map.voxelOf(region_W.min.array() - max_radius);
    hi_ = map.voxelOf(region_W.max.array() + max_radius);
    dims_ = (hi_ - lo_).array() + 1;
    words_ = (dims_.x() + 63) / 64;
    const std::size_t n = static_cast<std::size_t>(words_) * dims_.y() * dims_.z();
    read_.assign(n, 0);
    blocked_.assign(n, 0);
    // A ball touches at most floor(2R / res) + 2 voxels per axis.
    const std::size_t span = static_cast<std::size_t>(2.0 * max_radius / res_) + 3;
    for (auto& d2 : axis_d2_) d2.assign(span, 0.0);
  }

  int checks() const { return checks_; }

  bool isFree(const Vec3& c_W, double radius) {
    ++checks_;
    if (forward_) return map_.isSphereFree(c_W, radius);
    // Voxels whose index range can touch the ball (as MapView::allTouchedFree / voxelOf).
    const VoxelIndex a = ((c_W.array() - radius) / res_).floor().cast<int>().matrix();
    const VoxelIndex b = ((c_W.array() + radius) / res_).floor().cast<int>().matrix();
    if ((a.array() < lo_.array()).any() || (b.array() > hi_.array()).any() ||
        static_cast<std::size_t>((b - a).maxCoeff()) >= axis_d2_[0].size()) {
      return map_.isSphereFree(c_W, radius);
    }
    // Squared distance from c to each voxel's slab, per axis and index: a voxel is touched when
    // the three add up to <= R^2 (its closed cube is within R of c).
    for (int axis = 0; axis < 3; ++axis) {
      double* d2 = axis_d2_[axis].data();
      for (int k = a(axis); k <= b(axis); ++k) {
        const double lo = k * res_, hi = lo + res_;
        const double d = std::max({lo - c_W(axis), 0.0, c_W(axis) - hi});
        d2[k - a(axis)] = d * d;
      }
    }
    const double r2 = radius * radius;
    const double* dx2 = axis_d2_[0].data();
    for (int z = a.z(); z <= b.z(); ++z) {
      const double dz2 = axis_d2_[2][static_cast<std::size_t>(z - a.z())];
      if (dz2 > r2) continue;
      for (int y = a.y(); y <= b.y(); ++y) {
        const double dyz2 = dz2 + axis_d2_[1][static_cast<std::size_t>(y - a.y())];
        if (dyz2 > r2) continue;
        // The touched voxels of this row are contiguous: the slab distance grows away from c.
        int xa = a.x(), xb = b.x();
        while (dyz2 + dx2[xa - a.x()] > r2) ++xa;
        while (dyz2 + dx2[xb - a.x()] > r2) --xb;
        if (!rowFree(y, z, xa, xb)) return false;
      }
    }
    return true;
  }

 private:
  /// Are voxels xa..xb of row (y, z) all Free? Reads the unread ones from the map first.
  bool rowFree(int y, int z, int xa, int xb) {
    const std::size_t row =
        (static_cast<std::size_t>(z - lo_.z()) * dims_.y() + (y - lo_.y())) * words_;
    const int l0 = xa - lo_.x(), l1 = xb - lo_.x();
    for (int w = l0 >> 6; w <= l1 >> 6; ++w) {
      const int from = std::max(l0, w * 64) - w * 64, to = std::min(l1, w * 64 + 63) - w * 64;
      const std::uint64_t mask = (~std::uint64_t{0} >> (63 - (to - from))) << from;
      std::uint64_t& read = read_[row + static_cast<std::size_t>(w)];
      std::uint64_t& blocked = blocked_[row + static_cast<std::size_t>(w)];
      if (blocked & mask) return false;
      for (std::uint64_t unread = mask & ~read; unread != 0; unread &= unread - 1) {
        const int bit = ctz(unread);
        const VoxelIndex v(lo_.x() + w * 64 + bit, y, z);
        if (map_.occupancy(v) != Occupancy::Free) blocked |= std::uint64_t{1} << bit;
      }
      read |= mask;
      if (blocked & mask) return false;
    }
    return true;
  }

  /// Index of the lowest set bit of x != 0.
  static int ctz(std::uint64_t x) {
#if defined(__GNUC__) || defined(__clang__)
    return __builtin_ctzll(x);
#else
    int n = 0;
    for (; !(x & 1u); x >>= 1) ++n;
    return n;
#endif
  }

  const MapView& map_;
  bool forward_;
  double res_ = 0.0;
  VoxelIndex lo_ = VoxelIndex::Zero(), hi_ = VoxelIndex::Zero();
  VoxelIndex dims_ = VoxelIndex::Zero();
  int words_ = 0;
  std::vector<std::uint64_t> read_, blocked_;  ///< one bit per voxel, rows along x
  std::vector<double> axis_d2_[3];
  int checks_ = 0;
};

}  // namespace real::detail
