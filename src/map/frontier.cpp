#include "real/map/frontier.hpp"

#include "real/map/detail/pinhole_projection.hpp"
#include "real/map/occupancy_map.hpp"

namespace real {

namespace {
constexpr std::uint8_t kFree = static_cast<std::uint8_t>(Occupancy::Free);
constexpr std::uint8_t kUnknown = static_cast<std::uint8_t>(Occupancy::Unknown);
constexpr std::uint8_t kOccupied = static_cast<std::uint8_t>(Occupancy::Occupied);
}  // namespace

bool isFrontierCell(const MapView& map, const VoxelIndex& v) {
  if (!map.inBounds(v) || map.occupancy(v) != Occupancy::Free) return false;
  const VoxelIndex* offsets = detail::faceNeighbourOffsets();
  for (int k = 0; k < 6; ++k) {
    const VoxelIndex n = v + offsets[k];
    if (map.inBounds(n) && map.occupancy(n) == Occupancy::Unknown) return true;
  }
  return false;
}

std::vector<VoxelIndex> bruteForceFrontier(const MapView& map) {
  std::vector<VoxelIndex> out;
  const VoxelIndex lo = map.minVoxel(), hi = map.maxVoxel();
  for (int z = lo.z(); z <= hi.z(); ++z)
    for (int y = lo.y(); y <= hi.y(); ++y)
      for (int x = lo.x(); x <= hi.x(); ++x)
        if (isFrontierCell(map, VoxelIndex(x, y, z))) out.emplace_back(x, y, z);
  return out;
}

Frontier::Frontier(const MapView& map) : map_(&map), grid_(map) {
  if (const auto* occ = dynamic_cast<const OccupancyMap*>(&map)) dense_ = occ->denseStates().data();
  slot_.assign(grid_.size(), -1);
  dormant_.assign(grid_.size(), 0);
  prior_.assign(grid_.size(), kUnknown);
  rebuild();
}

// Eq. (1) on one voxel of V, reading the dense bytes when the map is an OccupancyMap. Inside the
// grid a face neighbour is in V exactly when it is inside the grid.
bool Frontier::evaluate(std::size_t i) const {
  const VoxelIndex v = grid_.voxel(i);
  if (dense_ == nullptr) {
    if (map_->occupancy(v) != Occupancy::Free) return false;
    const VoxelIndex* offsets = detail::faceNeighbourOffsets();
    for (int k = 0; k < 6; ++k) {
      const VoxelIndex n = v + offsets[k];
      if (grid_.contains(n) && map_->occupancy(n) == Occupancy::Unknown) return true;
    }
    return false;
  }
  if (dense_[i] != kFree) return false;
  const VoxelIndex l = v - grid_.lowest();
  const VoxelIndex& d = grid_.dims();
  const std::ptrdiff_t sy = grid_.strideY(), sz = grid_.strideZ();
  const std::ptrdiff_t ii = static_cast<std::ptrdiff_t>(i);
  return (l.x() > 0 && dense_[ii - 1] == kUnknown) || (l.x() + 1 < d.x() && dense_[ii + 1] == kUnknown) ||
         (l.y() > 0 && dense_[ii - sy] == kUnknown) || (l.y() + 1 < d.y() && dense_[ii + sy] == kUnknown) ||
         (l.z() > 0 && dense_[ii - sz] == kUnknown) || (l.z() + 1 < d.z() && dense_[ii + sz] == kUnknown);
}

std::uint8_t Frontier::state(std::size_t i) const {
  if (dense_ != nullptr) return dense_[i];
  return static_cast<std::uint8_t>(map_->occupancy(grid_.voxel(i)));
}

// A cell that entered F_map is discovered when it was Unknown before the update and no face
// neighbour was Occupied before it: free space that appears next to a voxel the map held
// occupied was reached through or along a known wall, which is what a drifted or corrected
// ray does in space already flown. prior_ holds every cell's state before this update.
bool Frontier::wasUndiscovered(const VoxelIndex& v, std::size_t i) const {
  if (prior_[i] != kUnknown) return false;
  const VoxelIndex* offsets = detail::faceNeighbourOffsets();
  for (int k = 0; k < 6; ++k) {
    const VoxelIndex n = v + offsets[k];
    if (grid_.contains(n) && prior_[grid_.linear(n)] == kOccupied) return false;
  }
  return true;
}

void Frontier::examine(const VoxelIndex& v, FrontierUpdate& out) {
  if (!grid_.contains(v)) return;
  const std::size_t i = grid_.linear(v);
  ++out.examined;
  // Examined means the cell or a face neighbour changed: a dormant cell wakes up.
  if (dormant_[i] != 0) {
    dormant_[i] = 0;
    --dormant_count_;
  }
  const bool now = evaluate(i);
  std::int32_t& s = slot_[i];
  if (now && s < 0) {
    s = static_cast<std::int32_t>(cells_.size());
    cells_.push_back(v);
    out.F_new.push_back(v);
    if (wasUndiscovered(v, i)) out.discovered.push_back(v);
  } else if (!now && s >= 0) {
    take(i);
    out.removed.push_back(v);
  }
}

// Swap-remove of cell i from cells_: the last cell takes the freed slot.
void Frontier::take(std::size_t i) {
  std::int32_t& s = slot_[i];
  const VoxelIndex last = cells_.back();
  cells_[static_cast<std::size_t>(s)] = last;
  slot_[grid_.linear(last)] = s;
  cells_.pop_back();
  s = -1;
}

FrontierUpdate Frontier::setDormant(const std::vector<VoxelIndex>& cells) {
  FrontierUpdate out;
  for (const VoxelIndex& v : cells) {
    if (!contains(v)) continue;
    const std::size_t i = grid_.linear(v);
    take(i);
    dormant_[i] = 1;
    ++dormant_count_;
    out.removed.push_back(v);
  }
  return out;
}

FrontierUpdate Frontier::update(const std::vector<VoxelIndex>& changed) {
  FrontierUpdate out;
  const VoxelIndex* offsets = detail::faceNeighbourOffsets();
  // A cell's eq.-(1) value depends only on itself and its face neighbours, so the changed
  // voxels and their neighbours are all that can flip. Re-examining a cell twice is harmless.
  for (const VoxelIndex& v : changed) {
    examine(v, out);
    for (int k = 0; k < 6; ++k) examine(v + offsets[k], out);
  }
  // Only the changed voxels changed state; the next update compares with this one.
  for (const VoxelIndex& v : changed) {
    if (grid_.contains(v)) prior_[grid_.linear(v)] = state(grid_.linear(v));
  }
  return out;
}

FrontierUpdate Frontier::rebuild() {
  FrontierUpdate out;
  for (const VoxelIndex& v : cells_) out.removed.push_back(v);
  std::fill(slot_.begin(), slot_.end(), -1);
  std::fill(dormant_.begin(), dormant_.end(), std::uint8_t{0});
  dormant_count_ = 0;
  cells_.clear();
  for (std::size_t i = 0; i < grid_.size(); ++i) {
    ++out.examined;
    prior_[i] = state(i);
    if (!evaluate(i)) continue;
    slot_[i] = static_cast<std::int32_t>(cells_.size());
    cells_.push_back(grid_.voxel(i));
    out.F_new.push_back(cells_.back());
  }
  out.discovered = out.F_new;
  return out;
}

FrustumFrontier Frontier::inFrustum(const PinholeCamera& camera, const Eigen::Isometry3d& T_WC,
                                    double range, bool count_all) const {
  detail::requireFinite(T_WC.matrix(), "Frontier::inFrustum T_WC");
  detail::requirePositive(range, "Frontier::inFrustum range");
  camera.validate();
  const Eigen::Isometry3d T_CW = T_WC.inverse();
  const Eigen::Matrix3d R_CW = T_CW.linear();
  const Vec3 t_CW = T_CW.translation();
  const double range2 = range * range;
  FrustumFrontier out;
  for (const VoxelIndex& v : cells_) {
    const Vec3 p_C = R_CW * map_->centerOf(v) + t_CW;
    if (p_C.squaredNorm() > range2 || !detail::pixelOf(camera, p_C)) continue;
    out.any = true;
    ++out.count;
    if (!count_all) break;
  }
  return out;
}

}  // namespace real
