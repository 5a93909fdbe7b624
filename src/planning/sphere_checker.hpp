#pragma once
// Private to the local planner: the sphere clearance queries of one plan() call.

#include <algorithm>
#include <cmath>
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
  /// The local array covers the balls of radius `max_radius` centred in `region_W` and in V
  /// (map.bounds()); a ball reaching beyond it is answered by MapView::isSphereFree instead.
  /// Clipping to V keeps the array within the map whatever the region (a bank placed at a very
  /// fast state spans kilometres), and a region of more than kMaxCells voxels is not held at
  /// all: every ball is then answered by the map. Either way the answers are the same.
  SphereChecker(const MapView& map, double max_radius, const Aabb& region_W, bool use_map_queries)
      : map_(map), forward_(use_map_queries) {
    if (forward_) return;
    res_ = map.resolution();
    inv_res_ = 1.0 / res_;
    const Vec3 min_W = region_W.min.cwiseMax(map.bounds().min), max_W = region_W.max.cwiseMin(map.bounds().max);
    if (!(min_W.array() <= max_W.array()).all()) {
      forward_ = true;  // no centre inside V: the map answers at once (outside V is Unknown)
      return;
    }
    lo_ = map.voxelOf(min_W.array() - max_radius);
    hi_ = map.voxelOf(max_W.array() + max_radius);
    dims_ = (hi_ - lo_).array() + 1;
    if (dims_.cast<double>().prod() > static_cast<double>(kMaxCells)) {
      forward_ = true;
      return;
    }
    words_ = (dims_.x() + 63) / 64;
    const std::size_t n = static_cast<std::size_t>(words_) * dims_.y() * dims_.z();
    read_.assign(n, 0);
    blocked_.assign(n, 0);
    free_ball_.assign(static_cast<std::size_t>(dims_.prod()), -1);
    // A ball touches at most floor(2R / res) + 2 voxels per axis.
    const std::size_t span = static_cast<std::size_t>(2.0 * max_radius / res_) + 3;
    for (auto& d2 : axis_d2_) d2.assign(span, 0.0);
  }

  int checks() const { return checks_; }

  /// Remembers that the ball (c_W, radius) was found free, for covered().
  void rememberFreeBall(const Vec3& c_W, double radius) {
    if (forward_) return;
    const std::size_t cell = cellOf(c_W);
    if (cell == kOutside) return;
    free_ball_[cell] = static_cast<int>(balls_.size());
    balls_.push_back(FreeBall{c_W, radius});
  }

  /// Is the ball (c_W, radius) inside a remembered free ball whose centre lies in the same voxel
  /// (|c - c'| + radius <= radius')? Then every voxel within radius of c is within radius' of
  /// c', so it is Free: the ball is free without a test.
  bool covered(const Vec3& c_W, double radius) const {
    if (forward_) return false;
    const std::size_t cell = cellOf(c_W);
    if (cell == kOutside || free_ball_[cell] < 0) return false;
    const FreeBall& f = balls_[static_cast<std::size_t>(free_ball_[cell])];
    const double margin = f.radius - radius;
    return margin >= 0.0 && (c_W - f.c_W).squaredNorm() <= margin * margin;
  }

  bool isFree(const Vec3& c_W, double radius) {
    ++checks_;
    if (forward_) return map_.isSphereFree(c_W, radius);
    // Voxels whose index range can touch the ball (as MapView::allTouchedFree / voxelOf).
    VoxelIndex a, b;
    for (int axis = 0; axis < 3; ++axis) {
      a(axis) = floorToInt((c_W(axis) - radius) / res_);
      b(axis) = floorToInt((c_W(axis) + radius) / res_);
    }
    if ((a.array() < lo_.array()).any() || (b.array() > hi_.array()).any() ||
        static_cast<std::size_t>((b - a).maxCoeff()) >= axis_d2_[0].size()) {
      return map_.isSphereFree(c_W, radius);
    }
    // Squared distance from c to each voxel's slab along y and z, per index: a voxel is touched
    // when dx^2 + dy^2 + dz^2 <= R^2 (its closed cube is within R of c).
    for (int axis = 1; axis < 3; ++axis) {
      double* d2 = axis_d2_[axis].data();
      for (int k = a(axis); k <= b(axis); ++k) {
        const double lo = k * res_, hi = lo + res_;
        const double d = std::max({lo - c_W(axis), 0.0, c_W(axis) - hi});
        d2[k - a(axis)] = d * d;
      }
    }
    const double r2 = radius * radius;
    for (int z = a.z(); z <= b.z(); ++z) {
      const double dz2 = axis_d2_[2][static_cast<std::size_t>(z - a.z())];
      if (dz2 > r2) continue;
      const std::size_t plane = static_cast<std::size_t>(z - lo_.z()) * dims_.y();
      for (int y = a.y(); y <= b.y(); ++y) {
        const double dyz2 = dz2 + axis_d2_[1][static_cast<std::size_t>(y - a.y())];
        if (dyz2 > r2) continue;
        // The touched voxels of this row are those whose x-slab meets [c.x - h, c.x + h] with
        // h = sqrt(R^2 - dyz2): indices floor((c.x - h) / res) - [integer] .. floor((c.x + h) /
        // res). The +-1e-9 (in voxels) keeps every cube that touches at exactly R despite
        // rounding, erring only towards "not free"; [a, b] clips to the ball's index range.
        const double h = std::sqrt(r2 - dyz2);
        const int xa = std::max(a.x(), floorToInt((c_W.x() - h) * inv_res_ - 1e-9));
        const int xb = std::min(b.x(), floorToInt((c_W.x() + h) * inv_res_ + 1e-9));
        const std::size_t row = (plane + static_cast<std::size_t>(y - lo_.y())) * words_;
        if (!rowFree(row, y, z, xa - lo_.x(), xb - lo_.x())) return false;
      }
    }
    return true;
  }

 private:
  /// Are the voxels at local x l0..l1 of row (y, z), starting at word `row`, all Free? Reads
  /// the unread ones from the map first.
  bool rowFree(std::size_t row, int y, int z, int l0, int l1) {
    for (int w = l0 >> 6; w <= l1 >> 6; ++w) {
      const int from = std::max(l0 - w * 64, 0), to = std::min(l1 - w * 64, 63);
      const std::uint64_t mask = (~std::uint64_t{0} >> (63 - (to - from))) << from;
      const std::size_t word = row + static_cast<std::size_t>(w);
      if (blocked_[word] & mask) return false;
      std::uint64_t unread = mask & ~read_[word];
      if (unread == 0) continue;
      for (; unread != 0; unread &= unread - 1) {
        const VoxelIndex v(lo_.x() + w * 64 + ctz(unread), y, z);
        if (map_.occupancy(v) != Occupancy::Free) blocked_[word] |= std::uint64_t{1} << ctz(unread);
      }
      read_[word] |= mask;
      if (blocked_[word] & mask) return false;
    }
    return true;
  }

  /// [-] Largest local array (voxels): 2^24, 64 MiB of free_ball_ and 4 MiB of bits. A bank's
  /// region at Table I's values holds about 3e4 voxels; 2^24 still holds one at 0.05 m voxels.
  static constexpr double kMaxCells = 16777216.0;
  static constexpr std::size_t kOutside = ~std::size_t{0};
  struct FreeBall {
    Vec3 c_W;
    double radius;
  };

  /// Linear index of the voxel holding c in the local array, or kOutside.
  std::size_t cellOf(const Vec3& c_W) const {
    VoxelIndex v;
    for (int axis = 0; axis < 3; ++axis) v(axis) = floorToInt(c_W(axis) * inv_res_) - lo_(axis);
    if ((v.array() < 0).any() || (v.array() >= dims_.array()).any()) return kOutside;
    return (static_cast<std::size_t>(v.z()) * dims_.y() + v.y()) * dims_.x() + v.x();
  }

  /// floor(x) for |x| < 2^31 without a libm call (std::floor is one on baseline x86-64).
  static int floorToInt(double x) {
    const int i = static_cast<int>(x);  // truncates towards zero
    return i - (static_cast<double>(i) > x ? 1 : 0);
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
  double res_ = 0.0, inv_res_ = 0.0;
  VoxelIndex lo_ = VoxelIndex::Zero(), hi_ = VoxelIndex::Zero();
  VoxelIndex dims_ = VoxelIndex::Zero();
  int words_ = 0;
  std::vector<std::uint64_t> read_, blocked_;  ///< one bit per voxel, rows along x
  std::vector<int> free_ball_;                 ///< per voxel: a remembered free ball, or -1
  std::vector<FreeBall> balls_;
  std::vector<double> axis_d2_[3];
  int checks_ = 0;
};

}  // namespace real::detail
