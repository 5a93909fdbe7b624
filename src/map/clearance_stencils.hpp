#pragma once

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstddef>
#include <vector>

#include "real/map/detail/voxel_grid.hpp"

namespace real::detail {

/// The voxels that a ball of radius `reach` centred anywhere in voxel 0 can touch: offset o is
/// kept when the gap between cube 0 and cube o, sqrt(sum_i (max(0, |o_i| - 1) * res)^2), is at
/// most `reach`. A superset of the touched set for every centre in the voxel, so a query that
/// checks each non-free member exactly (distance <= r) is exact.
struct Stencil {
  double reach = 0.0;
  int extent = 0;                        ///< max |o_i|
  std::vector<VoxelIndex> offsets;
  std::vector<std::ptrdiff_t> linear;    ///< linear offsets in the map's grid
};

/// A small cache of stencils keyed by reach (planners use a handful of radii).
class ClearanceStencils {
 public:
  ClearanceStencils(const VoxelGrid& grid, double resolution) : grid_(grid), res_(resolution) {}

  const Stencil& get(double reach) {
    for (const Stencil& s : cache_) {
      if (s.reach == reach) return s;
    }
    if (cache_.size() >= kMaxEntries) cache_.clear();
    cache_.push_back(build(reach));
    return cache_.back();
  }

 private:
  static constexpr std::size_t kMaxEntries = 32;

  Stencil build(double reach) const {
    Stencil s;
    s.reach = reach;
    s.extent = static_cast<int>(std::ceil(reach / res_ - 1e-9)) + 1;
    // A small slack keeps the superset property under rounding of the centre's voxel.
    const double reach2 = (reach + 1e-9) * (reach + 1e-9);
    const auto gap = [&](int o) { return std::max(0, std::abs(o) - 1) * res_; };
    for (int z = -s.extent; z <= s.extent; ++z) {
      for (int y = -s.extent; y <= s.extent; ++y) {
        for (int x = -s.extent; x <= s.extent; ++x) {
          const double gx = gap(x), gy = gap(y), gz = gap(z);
          if (gx * gx + gy * gy + gz * gz > reach2) continue;
          s.offsets.emplace_back(x, y, z);
          s.linear.push_back(x + y * grid_.strideY() + z * grid_.strideZ());
        }
      }
    }
    return s;
  }

  VoxelGrid grid_;
  double res_;
  std::vector<Stencil> cache_;
};

}  // namespace real::detail
