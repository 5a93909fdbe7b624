#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

#include "real/core/types.hpp"

namespace real {
namespace detail {

/// Points (by index) in cubic cells of a fixed edge length, keyed by their integer cell
/// coordinates. With the cell edge equal to the largest query radius a ball query visits at
/// most 27 cells, and moving a point is O(points in its cell): the pose graph's neighbour
/// search (PoseGraph), whose nodes move when the estimator corrects them.
class SpatialHash {
 public:
  explicit SpatialHash(double cell) : cell_(cell) {}

  std::int64_t keyOf(const Vec3& p) const { return keyOfCell(cellOf(p)); }

  void insert(std::size_t id, const Vec3& p) { cells_[keyOf(p)].push_back(id); }

  void move(std::size_t id, const Vec3& from, const Vec3& to) {
    const std::int64_t a = keyOf(from), b = keyOf(to);
    if (a == b) return;
    auto it = cells_.find(a);
    if (it != cells_.end()) {
      auto& ids = it->second;
      ids.erase(std::remove(ids.begin(), ids.end(), id), ids.end());
      if (ids.empty()) cells_.erase(it);
    }
    cells_[b].push_back(id);
  }

  /// Calls f(id) for every point stored in a cell that overlaps the box [lo, hi]: a superset
  /// of the points inside the box, which the caller filters.
  template <typename F>
  void forEachInBox(const Vec3& lo, const Vec3& hi, F&& f) const {
    const Eigen::Vector3i a = cellOf(lo), b = cellOf(hi);
    for (int x = a.x(); x <= b.x(); ++x)
      for (int y = a.y(); y <= b.y(); ++y)
        for (int z = a.z(); z <= b.z(); ++z) {
          const auto it = cells_.find(keyOfCell(Eigen::Vector3i(x, y, z)));
          if (it == cells_.end()) continue;
          for (std::size_t id : it->second) f(id);
        }
  }

 private:
  Eigen::Vector3i cellOf(const Vec3& p) const {
    // Clamped so that absurdly far points share the border cells instead of overflowing int.
    return (p / cell_).array().floor().max(-1048576.0).min(1048575.0).cast<int>().matrix();
  }
  /// 21 bits per axis: cells from -2^20 to 2^20 - 1, i.e. +-6,000 km at 6 m cells.
  static std::int64_t keyOfCell(const Eigen::Vector3i& c) {
    constexpr std::int64_t kOffset = std::int64_t{1} << 20;
    constexpr std::int64_t kMask = (std::int64_t{1} << 21) - 1;
    return (((c.x() + kOffset) & kMask) << 42) | (((c.y() + kOffset) & kMask) << 21) |
           ((c.z() + kOffset) & kMask);
  }

  double cell_;
  std::unordered_map<std::int64_t, std::vector<std::size_t>> cells_;
};

}  // namespace detail
}  // namespace real
