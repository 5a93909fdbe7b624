#pragma once
// Voxel sets for comparing lists of cells regardless of order (frontier tests).
#include <set>
#include <tuple>
#include <vector>

#include <real/map/map_view.hpp>

namespace real_test {

using VoxelKey = std::tuple<int, int, int>;

inline std::set<VoxelKey> asSet(const std::vector<real::VoxelIndex>& cells) {
  std::set<VoxelKey> s;
  for (const real::VoxelIndex& v : cells) s.insert({v.x(), v.y(), v.z()});
  return s;
}

}  // namespace real_test
