#pragma once
// Voxel sets for comparing lists of cells regardless of order, and the voxels of a label (map tests).
#include <set>
#include <tuple>
#include <vector>

#include <real/map/map_view.hpp>

namespace real_test {

using VoxelKey = std::tuple<int, int, int>;

/// The voxels of the map's volume V that the map holds in `label`, in z, y, x order.
inline std::vector<real::VoxelIndex> labelledVoxels(const real::MapView& map, real::Occupancy label) {
  std::vector<real::VoxelIndex> out;
  const real::VoxelIndex lo = map.minVoxel(), hi = map.maxVoxel();
  for (int z = lo.z(); z <= hi.z(); ++z)
    for (int y = lo.y(); y <= hi.y(); ++y)
      for (int x = lo.x(); x <= hi.x(); ++x)
        if (map.occupancy(real::VoxelIndex(x, y, z)) == label) out.emplace_back(x, y, z);
  return out;
}

inline std::set<VoxelKey> asSet(const std::vector<real::VoxelIndex>& cells) {
  std::set<VoxelKey> s;
  for (const real::VoxelIndex& v : cells) s.insert({v.x(), v.y(), v.z()});
  return s;
}

}  // namespace real_test
