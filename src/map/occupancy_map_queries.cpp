// OccupancyMap: clearance queries, the take-off ball, the lazily synchronised octree and .bt I/O.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <limits>

#include <octomap/OcTree.h>

#include "clearance_stencils.hpp"
#include "key_range.hpp"
#include "real/map/occupancy_map.hpp"

namespace real {

namespace {

constexpr std::uint8_t kFree = static_cast<std::uint8_t>(Occupancy::Free);

/// The label of a log-odds value as the dense mirror stores it (NaN = Unknown).
std::uint8_t labelOf(float value, float occupied_log_odds) {
  if (std::isnan(value)) return static_cast<std::uint8_t>(Occupancy::Unknown);
  return static_cast<std::uint8_t>(value >= occupied_log_odds ? Occupancy::Occupied : Occupancy::Free);
}

/// Exact distance from segment [a, b] to the cube of voxel v, with a cheap reject first: the
/// distance to the cube is at least the distance to its centre minus half its diagonal.
bool segmentTouches(const Vec3& a, const Vec3& b, const Vec3& cmin, double res, double radius) {
  const Vec3 centre = cmin.array() + 0.5 * res;
  const Vec3 ab = b - a;
  const double t = std::clamp((centre - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  const double to_centre = (a + t * ab - centre).norm();
  if (to_centre - 0.8660254037844387 * res > radius) return false;
  return detail::distanceSegmentBox(a, b, cmin, cmin.array() + res) <= radius;
}

/// True when no voxel of stencil `st` around voxel cv is both non-free and touched. Inside the
/// grid the dense bytes are read by linear offset; near or beyond V's border, voxel by voxel.
template <typename Touches>
bool stencilClear(const OccupancyMap& map, const detail::Stencil& st, const VoxelIndex& cv,
                  Touches touches) {
  const detail::VoxelGrid& grid = map.grid();
  const std::uint8_t* state = map.denseStates().data();
  const VoxelIndex ext = VoxelIndex::Constant(st.extent);
  const bool inside = grid.contains(cv - ext) && grid.contains(cv + ext);
  const std::size_t base = inside ? grid.linear(cv) : 0;
  for (std::size_t k = 0; k < st.offsets.size(); ++k) {
    if (inside && state[base + st.linear[k]] == kFree) continue;
    const VoxelIndex v = cv + st.offsets[k];
    if (!inside && map.occupancy(v) == Occupancy::Free) continue;
    if (touches(v)) return false;
  }
  return true;
}

}  // namespace

// Sphere: the voxels of the bounding box whose squared distance to c (a sum of per-axis squared
// gaps, precomputed per axis) is <= r^2 are exactly MapView's touched set (detail::ballTouchesVoxel,
// also setFreeSphere's rule); their state bytes are read straight from the dense mirror.
bool OccupancyMap::isSphereFree(const Vec3& c_W, double radius) const {
  detail::requireFinite(c_W, "OccupancyMap::isSphereFree c_W");
  detail::requireNonNegative(radius, "OccupancyMap::isSphereFree radius");
  const double res = options_.resolution;
  VoxelIndex a, b;
  detail::ballVoxelRange(c_W, radius, res, a, b);
  const VoxelIndex n = (b - a).array() + 1;
  if ((n.array() > 64).any()) {  // huge radius: the stencil path bounds the work
    return stencilClear(*this, stencils_->get(radius), voxelOf(c_W), [&](const VoxelIndex& v) {
      return detail::ballTouchesVoxel(c_W, radius, v, res);
    });
  }
  // The same terms, summed in the same order, as detail::ballTouchesVoxel (setFreeSphere's rule).
  double gap2[3][64];
  for (int axis = 0; axis < 3; ++axis) {
    for (int k = 0; k < n[axis]; ++k) gap2[axis][k] = detail::squaredAxisGap(c_W[axis], (a[axis] + k) * res, res);
  }
  const double r2 = radius * radius;
  const bool inside = grid_.contains(a) && grid_.contains(b);
  const std::uint8_t* state = state_.data();
  for (int z = 0; z < n.z(); ++z) {
    for (int y = 0; y < n.y(); ++y) {
      const double gyz = gap2[1][y] + gap2[2][z];
      if (gyz > r2) continue;
      for (int x = 0; x < n.x(); ++x) {
        if (gyz + gap2[0][x] > r2) continue;
        const VoxelIndex v = a + VoxelIndex(x, y, z);
        const bool free = inside ? state[grid_.linear(v)] == kFree : occupancy(v) == Occupancy::Free;
        if (!free) return false;
      }
    }
  }
  return true;
}

// Capsule: samples every <= res along the axis; every point of the segment is within step / 2
// of a sample, so the stencils of reach r + step / 2 around the samples cover the touched set.
bool OccupancyMap::isCapsuleFree(const Vec3& a_W, const Vec3& b_W, double radius) const {
  detail::requireFinite(a_W, "OccupancyMap::isCapsuleFree a_W");
  detail::requireFinite(b_W, "OccupancyMap::isCapsuleFree b_W");
  detail::requireNonNegative(radius, "OccupancyMap::isCapsuleFree radius");
  const double length = (b_W - a_W).norm();
  if (length == 0.0) return isSphereFree(a_W, radius);
  const double res = options_.resolution;
  const int n = std::max(1, static_cast<int>(std::ceil(length / res)));
  const double step = length / n;
  const detail::Stencil& st = stencils_->get(radius + 0.5 * step);
  const auto touches = [&](const VoxelIndex& v) {
    return segmentTouches(a_W, b_W, Vec3(v.cast<double>() * res), res, radius);
  };
  for (int i = 0; i <= n; ++i) {
    const Vec3 s_W = a_W + (b_W - a_W) * (double(i) / n);
    if (!stencilClear(*this, st, voxelOf(s_W), touches)) return false;
  }
  return true;
}

InsertResult OccupancyMap::setFreeSphere(const Vec3& c_W, double radius) {
  detail::requireFinite(c_W, "OccupancyMap::setFreeSphere c_W");
  detail::requireNonNegative(radius, "OccupancyMap::setFreeSphere radius");
  detail::requireInKeyRange(c_W, radius, options_.resolution, "OccupancyMap::setFreeSphere c_W");
  InsertResult result;
  const double res = options_.resolution;
  VoxelIndex lo, hi;
  detail::ballVoxelRange(c_W, radius, res, lo, hi);
  lo = lo.cwiseMax(minVoxel());  // only voxels of V are set: a ball far larger than V costs V
  hi = hi.cwiseMin(maxVoxel());
  for (int z = lo.z(); z <= hi.z(); ++z) {
    for (int y = lo.y(); y <= hi.y(); ++y) {
      for (int x = lo.x(); x <= hi.x(); ++x) {
        const VoxelIndex v(x, y, z);
        if (!grid_.contains(v)) continue;
        if (!detail::ballTouchesVoxel(c_W, radius, v, res)) continue;
        const std::uint32_t idx = static_cast<std::uint32_t>(grid_.linear(v));
        if (!std::isnan(log_odds_[idx])) continue;
        log_odds_[idx] = clamp_min_log_;
        state_[idx] = kFree;
        ++known_count_;
        markDirty(idx);
        result.touched.push_back(v);
        result.touched_hit.push_back(0);
        result.changed.push_back(v);
        ++result.free_updates;
      }
    }
  }
  return result;
}

void OccupancyMap::syncOctree() const {
  for (const std::uint32_t idx : dirty_) {
    const VoxelIndex v = grid_.voxel(idx);
    const octomap::OcTreeKey key(static_cast<octomap::key_type>(v.x() + 32768),
                                 static_cast<octomap::key_type>(v.y() + 32768),
                                 static_cast<octomap::key_type>(v.z() + 32768));
    // A voxel made Unknown again (a re-fused map) leaves the octree.
    if (std::isnan(log_odds_[idx])) {
      tree_->deleteNode(key);
    } else {
      tree_->setNodeValue(key, log_odds_[idx], false);
    }
    dirty_flag_[idx] = 0;
  }
  dirty_.clear();
}

const octomap::OcTree& OccupancyMap::octree() const {
  syncOctree();
  return *tree_;
}

void OccupancyMap::save(const std::string& path) const {
  syncOctree();
  std::ofstream out(path, std::ios_base::out | std::ios_base::binary);
  detail::require(out.is_open(), "OccupancyMap::save cannot open '" + path + "' for writing");
  // OctoMap writes the header's "res" line with the stream's precision, 6 digits by default:
  // a resolution such as 0.1 + 0.5 / 255 m came back as 0.101961 and load() refused the file
  // (found by fuzz_integrate). 17 digits give the double back exactly.
  out.precision(17);
  detail::require(tree_->writeBinaryConst(out) && out.good(),
                  "OccupancyMap::save failed writing '" + path + "'");
}

void OccupancyMap::load(const std::string& path) {
  std::ifstream in(path, std::ios_base::in | std::ios_base::binary);
  detail::require(in.is_open(), "OccupancyMap::load cannot open '" + path + "'");
  // Parse the header ourselves (OctoMap's readBinary reports on stdout / stderr, and the
  // library never prints), then let OctoMap read the data block.
  std::string line;
  std::getline(in, line);
  detail::require(line.rfind("# Octomap OcTree binary file", 0) == 0,
                  "OccupancyMap::load '" + path + "' is not an OctoMap binary (.bt) file");
  std::string id;
  double file_res = 0.0;
  std::size_t size = 0;
  bool data = false;
  while (!data && std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    std::string token;
    fields >> token;
    if (token == "id") fields >> id;
    else if (token == "size") fields >> size;
    else if (token == "res") fields >> file_res;
    else if (token == "data") data = true;
  }
  detail::require(data && id == "OcTree",
                  "OccupancyMap::load '" + path + "' has no OcTree data block (id '" + id + "')");
  detail::require(std::abs(file_res - options_.resolution) < 1e-9,
                  "OccupancyMap::load '" + path + "' has resolution " + detail::toString(file_res) +
                      " m, the map has " + detail::toString(options_.resolution) + " m");
  octomap::OcTree file_tree(options_.resolution);
  file_tree.setClampingThresMin(options_.clamp_min);
  file_tree.setClampingThresMax(options_.clamp_max);
  if (size > 0) {
    file_tree.readBinaryData(in);
    detail::require(!in.fail() && file_tree.size() == size,
                    "OccupancyMap::load could not read the data of '" + path + "'");
  }

  std::vector<float> log_odds(grid_.size(), std::numeric_limits<float>::quiet_NaN());
  for (auto it = file_tree.begin_leafs(), end = file_tree.end_leafs(); it != end; ++it) {
    const octomap::OcTreeKey k = it.getIndexKey();
    const int n = 1 << (file_tree.getTreeDepth() - it.getDepth());
    const VoxelIndex first(static_cast<int>(k[0]) - 32768, static_cast<int>(k[1]) - 32768,
                           static_cast<int>(k[2]) - 32768);
    const float value = it->getLogOdds();
    const VoxelIndex a = first.cwiseMax(grid_.lowest());
    const VoxelIndex b = (first.array() + (n - 1)).matrix().cwiseMin(grid_.lowest() + grid_.dims() - VoxelIndex::Ones());
    for (int z = a.z(); z <= b.z(); ++z) {
      for (int y = a.y(); y <= b.y(); ++y) {
        for (int x = a.x(); x <= b.x(); ++x) log_odds[grid_.linear(VoxelIndex(x, y, z))] = value;
      }
    }
  }
  replaceLogOdds(log_odds);
}

InsertResult OccupancyMap::replaceLogOdds(const std::vector<float>& log_odds) {
  detail::require(log_odds.size() == grid_.size(),
                  "OccupancyMap::replaceLogOdds needs " + std::to_string(grid_.size()) +
                      " values (one per voxel of V), got " + std::to_string(log_odds.size()));
  for (const float value : log_odds) {
    detail::require(!std::isinf(value), "OccupancyMap::replaceLogOdds got an infinite log-odds");
  }
  auto tree = std::make_unique<octomap::OcTree>(options_.resolution);
  tree->setProbHit(options_.prob_hit);
  tree->setProbMiss(options_.prob_miss);
  tree->setClampingThresMin(options_.clamp_min);
  tree->setClampingThresMax(options_.clamp_max);
  tree->setOccupancyThres(options_.occupancy_threshold);

  // Written in place rather than moved: Frontier keeps a pointer to the state bytes. The new
  // octree starts empty, so every known voxel is dirty.
  InsertResult result;
  std::size_t known = 0;
  dirty_.clear();
  for (std::uint32_t idx = 0; idx < log_odds.size(); ++idx) {
    const float value = log_odds[idx];
    const std::uint8_t state = labelOf(value, occ_log_);
    if (state != state_[idx]) result.changed.push_back(grid_.voxel(idx));
    log_odds_[idx] = value;
    state_[idx] = state;
    dirty_flag_[idx] = std::isnan(value) ? 0 : 1;
    if (!std::isnan(value)) {
      dirty_.push_back(idx);
      ++known;
    }
  }
  known_count_ = known;
  tree_ = std::move(tree);
  return result;
}

InsertResult OccupancyMap::replaceLogOdds(const std::vector<std::uint32_t>& voxels, const std::vector<float>& log_odds) {
  detail::require(voxels.size() == log_odds.size(), "OccupancyMap::replaceLogOdds needs one value per voxel, got " +
                                                        std::to_string(log_odds.size()) + " for " +
                                                        std::to_string(voxels.size()));
  for (std::size_t i = 0; i < voxels.size(); ++i) {
    detail::require(voxels[i] < grid_.size(), "OccupancyMap::replaceLogOdds got voxel index " +
                                                  std::to_string(voxels[i]) + " outside the grid of " +
                                                  std::to_string(grid_.size()));
    detail::require(!std::isinf(log_odds[i]), "OccupancyMap::replaceLogOdds got an infinite log-odds");
  }
  InsertResult result;
  for (std::size_t i = 0; i < voxels.size(); ++i) {
    const std::uint32_t idx = voxels[i];
    const float value = log_odds[i];
    const std::uint8_t state = labelOf(value, occ_log_);
    const bool was_known = !std::isnan(log_odds_[idx]);
    if (state != state_[idx]) result.changed.push_back(grid_.voxel(idx));
    if (was_known != !std::isnan(value)) {
      if (was_known) {
        --known_count_;
      } else {
        ++known_count_;
      }
    }
    // Bitwise: a NaN never equals itself, and an unchanged value need not reach the octree.
    if (!(value == log_odds_[idx]) && !(std::isnan(value) && !was_known)) markDirty(idx);
    log_odds_[idx] = value;
    state_[idx] = state;
  }
  return result;
}

}  // namespace real
