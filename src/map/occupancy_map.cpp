#include "real/map/occupancy_map.hpp"

#include <cmath>
#include <limits>

#include <octomap/OcTree.h>

#include "clearance_stencils.hpp"
#include "depth_points.hpp"
#include "end_voxel_table.hpp"
#include "key_range.hpp"

namespace real {

namespace {

constexpr float kUnknown = std::numeric_limits<float>::quiet_NaN();
using detail::kMaxKeyMagnitude;

void requireProbability(double p, const std::string& what) {
  if (!(p > 0.0 && p < 1.0)) {
    throw Error("OccupancyMapOptions." + what + " must be in (0, 1), got " + detail::toString(p));
  }
}

}  // namespace

void OccupancyMapOptions::validate() const {
  detail::requirePositive(resolution, "OccupancyMapOptions.resolution");
  bounds.validate("OccupancyMapOptions.bounds");
  detail::requirePositive(max_range, "OccupancyMapOptions.max_range");
  requireProbability(prob_hit, "prob_hit");
  requireProbability(prob_miss, "prob_miss");
  requireProbability(clamp_min, "clamp_min");
  requireProbability(clamp_max, "clamp_max");
  requireProbability(occupancy_threshold, "occupancy_threshold");
  detail::require(prob_hit > 0.5, "OccupancyMapOptions.prob_hit must be > 0.5, got " +
                                      detail::toString(prob_hit));
  detail::require(prob_miss < 0.5, "OccupancyMapOptions.prob_miss must be < 0.5, got " +
                                       detail::toString(prob_miss));
  detail::require(clamp_min < occupancy_threshold && occupancy_threshold < clamp_max,
                  "OccupancyMapOptions needs clamp_min < occupancy_threshold < clamp_max, got " +
                      detail::toString(clamp_min) + ", " + detail::toString(occupancy_threshold) +
                      ", " + detail::toString(clamp_max));
  const double reach = std::max(bounds.min.cwiseAbs().maxCoeff(), bounds.max.cwiseAbs().maxCoeff()) +
                       max_range;
  detail::require(reach / resolution < kMaxKeyMagnitude,
                  "OccupancyMapOptions.bounds plus max_range reach " + detail::toString(reach) +
                      " m, beyond OctoMap's key range at resolution " + detail::toString(resolution));
  detail::require(max_voxels > 0 && max_voxels < std::numeric_limits<std::uint32_t>::max(),
                  "OccupancyMapOptions.max_voxels must be in 1..2^32-2, got " +
                      std::to_string(max_voxels));
  detail::require(insertion == InsertionMode::Downsampled || insertion == InsertionMode::Exact,
                  "OccupancyMapOptions.insertion must be Downsampled or Exact, got " +
                      std::to_string(static_cast<int>(insertion)));
  detail::require(max_points > 0, "OccupancyMapOptions.max_points must be >= 1, got 0");
}

std::vector<Vec3> backProjectDepth(const DepthImage& image, const PinholeCamera& camera,
                                   const Eigen::Isometry3d& T_WC) {
  std::vector<Vec3> points;
  points.reserve(image.depth.size());
  const Eigen::Matrix3d R = T_WC.linear();
  for (int v = 0; v < image.height; ++v) {
    for (int u = 0; u < image.width; ++u) {
      const float d = image.at(u, v);
      const Vec3 ray = camera.ray(u, v);
      if (DepthImage::isReturn(d)) points.push_back(detail::pixelPoint(R, T_WC.translation(), ray.x(), ray.y(), d));
    }
  }
  return points;
}

OccupancyMap::OccupancyMap(const OccupancyMapOptions& options) : options_(options) {
  options_.validate();
  grid_ = detail::VoxelGrid(*this);
  detail::require(grid_.size() <= options_.max_voxels,
                  "OccupancyMapOptions.bounds hold " + std::to_string(grid_.size()) +
                      " voxels, more than max_voxels = " + std::to_string(options_.max_voxels));
  log_odds_.assign(grid_.size(), kUnknown);
  state_.assign(grid_.size(), static_cast<std::uint8_t>(Occupancy::Unknown));
  mark_.assign(grid_.size(), 0);
  dirty_flag_.assign(grid_.size(), 0);
  tree_ = std::make_unique<octomap::OcTree>(options_.resolution);
  tree_->setProbHit(options_.prob_hit);
  tree_->setProbMiss(options_.prob_miss);
  tree_->setClampingThresMin(options_.clamp_min);
  tree_->setClampingThresMax(options_.clamp_max);
  tree_->setOccupancyThres(options_.occupancy_threshold);
  // The float log-odds OctoMap itself uses, so the mirror's arithmetic is bit-identical.
  hit_log_ = tree_->getProbHitLog();
  miss_log_ = tree_->getProbMissLog();
  clamp_min_log_ = tree_->getClampingThresMinLog();
  clamp_max_log_ = tree_->getClampingThresMaxLog();
  occ_log_ = tree_->getOccupancyThresLog();
  res_factor_ = 1.0 / options_.resolution;
  stencils_ = std::make_unique<detail::ClearanceStencils>(grid_, options_.resolution);
  end_voxels_ = std::make_unique<detail::EndVoxelTable>();
}

OccupancyMap::~OccupancyMap() = default;
OccupancyMap::OccupancyMap(OccupancyMap&&) noexcept = default;
OccupancyMap& OccupancyMap::operator=(OccupancyMap&&) noexcept = default;

float OccupancyMap::logOdds(const VoxelIndex& v) const {
  return grid_.contains(v) ? log_odds_[grid_.linear(v)] : kUnknown;
}

InsertResult OccupancyMap::insertPointCloud(const std::vector<Vec3>& points_W, const Vec3& o_W) {
  detail::requireFinite(o_W, "OccupancyMap::insertPointCloud o_W");
  // Every end within r_max of the origin, and every truncated end, then has a key.
  detail::requireInKeyRange(o_W, options_.max_range, options_.resolution, "OccupancyMap::insertPointCloud o_W");
  detail::require(points_W.size() <= options_.max_points,
                  "OccupancyMap::insertPointCloud got " + std::to_string(points_W.size()) +
                      " points, more than OccupancyMapOptions.max_points = " +
                      std::to_string(options_.max_points));
  if (options_.insertion == InsertionMode::Downsampled)
    return downsampleCloud(points_W, o_W, options_.max_range);
  return integrate(points_W, 0, o_W, options_.max_range, InsertResult{});
}

InsertResult OccupancyMap::insertDepthImage(const DepthImage& image, const PinholeCamera& camera,
                                            const Eigen::Isometry3d& T_WC) {
  camera.validate();
  detail::requireFinite(T_WC.matrix(), "OccupancyMap::insertDepthImage T_WC");
  const Eigen::Matrix3d R = T_WC.linear();
  detail::require((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() < 1e-6 &&
                      R.determinant() > 0.0,
                  "OccupancyMap::insertDepthImage T_WC rotation is not a rotation matrix, got " +
                      detail::toString(Eigen::Map<const Eigen::Matrix<double, 9, 1>>(R.data())));
  detail::require(image.width == camera.width && image.height == camera.height &&
                      image.depth.size() == static_cast<std::size_t>(image.width) * image.height,
                  "OccupancyMap::insertDepthImage image is " + std::to_string(image.width) + " x " +
                      std::to_string(image.height) + " with " + std::to_string(image.depth.size()) +
                      " depths, camera is " + std::to_string(camera.width) + " x " +
                      std::to_string(camera.height));
  const double r_max = std::min(options_.max_range, camera.max_range);
  detail::requireInKeyRange(T_WC.translation(), r_max, options_.resolution, "OccupancyMap::insertDepthImage T_WC origin");
  if (options_.insertion == InsertionMode::Downsampled) return downsampleDepth(image, camera, T_WC, r_max);
  InsertResult result;
  scratch_points_.clear();
  scratch_points_.reserve(image.depth.size());
  // Returns first, then (optionally) the no-return pixels as rays far beyond r_max, which the
  // integration truncates to free rays of length r_max.
  for (int v = 0; v < image.height; ++v) {
    for (int u = 0; u < image.width; ++u) {
      const float d = image.at(u, v);
      const Vec3 ray = camera.ray(u, v);
      if (DepthImage::isReturn(d)) scratch_points_.push_back(detail::pixelPoint(R, T_WC.translation(), ray.x(), ray.y(), d));
    }
  }
  const std::size_t returns = scratch_points_.size();
  result.no_return = image.depth.size() - returns;
  result.points = result.no_return;  // integrate() adds the returns: every pixel, as Downsampled counts
  if (options_.clear_no_return) {
    for (int v = 0; v < image.height; ++v) {
      for (int u = 0; u < image.width; ++u) {
        if (DepthImage::isReturn(image.at(u, v))) continue;
        const Vec3 ray_C = camera.ray(u, v).normalized() * (2.0 * r_max);
        scratch_points_.push_back(T_WC * ray_C);
      }
    }
  }
  return integrate(scratch_points_, scratch_points_.size() - returns, T_WC.translation(), r_max,
                   std::move(result));
}

// One frame: mark the end voxels of returns within r_max (hit), traverse every ray with
// OctoMap's DDA marking free voxels that are not hit (OctoMap: "prefer occupied cells over free
// ones"), then update each marked voxel of V once. Mirrors OccupancyOcTreeBase::computeUpdate.
InsertResult OccupancyMap::integrate(const std::vector<Vec3>& points, std::size_t free_only_tail,
                                     const Vec3& o_W, double r_max, InsertResult result) {
  result.points += points.size() - free_only_tail;
  const std::uint32_t mark_free = beginFrame();
  const std::uint32_t mark_hit = mark_free + 1u;

  const float origin[3] = {float(o_W.x()), float(o_W.y()), float(o_W.z())};
  const std::size_t n_returns = points.size() - free_only_tail;
  const auto keyOf = [this](float c) { return static_cast<int>(std::floor(res_factor_ * double(c))); };

  // Pass 1: classify rays (OctoMap compares the float distance with r_max) and mark hits.
  struct Ray { float end[3]; };
  std::vector<Ray> rays;
  rays.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Vec3& p = points[i];
    if (!p.allFinite()) {
      ++result.non_finite;
      continue;
    }
    Ray ray;
    detail::toFloatPoint(p, o_W, r_max, ray.end);
    const float d[3] = {ray.end[0] - origin[0], ray.end[1] - origin[1], ray.end[2] - origin[2]};
    const double dist = std::sqrt(double(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]));
    if (i < n_returns && dist <= r_max) {
      ++result.hits;
      const VoxelIndex k(keyOf(ray.end[0]), keyOf(ray.end[1]), keyOf(ray.end[2]));
      if (grid_.contains(k)) {
        const std::uint32_t idx = static_cast<std::uint32_t>(grid_.linear(k));
        if (mark_[idx] != mark_hit) {
          mark_[idx] = mark_hit;
          frame_voxels_.push_back(idx);
        }
      }
    } else {
      if (i < n_returns) ++result.truncated;
      // OctoMap: direction = (p - origin).normalized(); new_end = origin + direction * r_max.
      const float len = float(dist);
      const float r = float(r_max);
      for (int a = 0; a < 3; ++a) ray.end[a] = origin[a] + (d[a] / len) * r;
    }
    rays.push_back(ray);
  }
  result.rays = rays.size();
  // Pass 2: free space.
  for (const Ray& ray : rays) traverse(origin, ray.end, mark_free);
  // Pass 3: one update per voxel.
  result.touched.reserve(frame_voxels_.size());
  result.touched_hit.reserve(frame_voxels_.size());
  for (const std::uint32_t idx : frame_voxels_) applyUpdate(idx, mark_[idx] == mark_hit, result);
  return result;
}

std::uint32_t OccupancyMap::beginFrame() {
  if (frame_ >= (std::numeric_limits<std::uint32_t>::max() >> 1) - 1) {
    std::fill(mark_.begin(), mark_.end(), 0u);
    frame_ = 0;
  }
  ++frame_;
  frame_voxels_.clear();
  frame_voxels_.reserve(grid_.size() < 200000 ? grid_.size() : 200000);
  return 2u * frame_;
}

// OctoMap's computeRayKeys (Amanatides & Woo) with its float/double arithmetic, so that the
// voxels visited are exactly those plain insertPointCloud visits: the origin voxel, then every
// voxel entered before the end voxel whose exit distance does not exceed the ray length.
// Keys are compared packed in one integer and the grid index is stepped incrementally.
void OccupancyMap::traverse(const float* origin, const float* end, std::uint32_t mark_free) {
  int key[3], key_end[3];
  for (int a = 0; a < 3; ++a) {
    key[a] = static_cast<int>(std::floor(res_factor_ * double(origin[a])));
    key_end[a] = static_cast<int>(std::floor(res_factor_ * double(end[a])));
  }
  if (key[0] == key_end[0] && key[1] == key_end[1] && key[2] == key_end[2]) return;

  // Packed key: 21 bits per axis, offset so that every key of the tree is non-negative.
  const auto pack = [](const int* k) {
    return std::uint64_t(k[0] + (1 << 20)) | (std::uint64_t(k[1] + (1 << 20)) << 21) |
           (std::uint64_t(k[2] + (1 << 20)) << 42);
  };
  std::uint64_t packed = pack(key);
  const std::uint64_t packed_end = pack(key_end);

  const VoxelIndex& lo = grid_.lowest();
  const VoxelIndex& dims = grid_.dims();
  const std::int64_t stride[3] = {1, grid_.strideY(), grid_.strideZ()};
  int local[3] = {key[0] - lo.x(), key[1] - lo.y(), key[2] - lo.z()};
  unsigned inside = 0;  // bit a set when axis a is inside the grid
  for (int a = 0; a < 3; ++a) inside |= (unsigned(local[a]) < unsigned(dims[a]) ? 1u : 0u) << a;
  std::int64_t idx = std::int64_t(local[0]) + local[1] * stride[1] + local[2] * stride[2];
  std::uint32_t* mark = mark_.data();
  const auto visit = [&]() {
    if (inside != 7u) return;
    std::uint32_t& m = mark[idx];
    if (m == mark_free || m == mark_free + 1u) return;
    m = mark_free;
    frame_voxels_.push_back(static_cast<std::uint32_t>(idx));
  };
  visit();

  float dir[3] = {end[0] - origin[0], end[1] - origin[1], end[2] - origin[2]};
  const float length = float(std::sqrt(double(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2])));
  for (float& c : dir) c /= length;
  // An end a denormal away from the origin (a depth of 5e-38) lies in the next voxel while the
  // float length is 0: there is no voxel between the two, and the direction (0 / 0, x / 0)
  // would send the walk off for ever (found by fuzz_integrate).
  if (!(std::isfinite(dir[0]) && std::isfinite(dir[1]) && std::isfinite(dir[2]))) return;
  const double res = options_.resolution;
  int step[3];
  double t_max[3], t_delta[3];
  std::int64_t idx_step[3];
  std::uint64_t packed_step[3];
  bool negative[3];
  for (int a = 0; a < 3; ++a) {
    step[a] = dir[a] > 0.0f ? 1 : (dir[a] < 0.0f ? -1 : 0);
    negative[a] = step[a] < 0;
    idx_step[a] = step[a] * stride[a];
    packed_step[a] = std::uint64_t(1) << (21 * a);
    if (step[a] != 0) {
      double border = (double(key[a]) + 0.5) * res;
      border += float(step[a] * res * 0.5);
      t_max[a] = (border - double(origin[a])) / double(dir[a]);
      t_delta[a] = res / double(std::fabs(dir[a]));
    } else {
      t_max[a] = std::numeric_limits<double>::max();
      t_delta[a] = std::numeric_limits<double>::max();
    }
  }
  const double len = double(length);
  // OctoMap's choice of axis, ties included.
  const auto argmin = [&]() {
    if (t_max[0] < t_max[1]) return t_max[0] < t_max[2] ? 0 : 2;
    return t_max[1] < t_max[2] ? 1 : 2;
  };
  int dim = argmin();
  for (;;) {
    local[dim] += step[dim];
    idx += idx_step[dim];
    packed = negative[dim] ? packed - packed_step[dim] : packed + packed_step[dim];
    t_max[dim] += t_delta[dim];
    if (packed == packed_end) return;
    inside = (inside & ~(1u << dim)) | ((unsigned(local[dim]) < unsigned(dims[dim]) ? 1u : 0u) << dim);
    dim = argmin();
    // t_max[dim] is min(t_max): the exit distance of the voxel just entered.
    if (t_max[dim] > len) return;
    visit();
  }
}

// OctoMap's updateNode: early abort when already clamped in the update's direction, otherwise
// add the float log-odds and clamp. A voxel seen for the first time starts at log-odds 0.
void OccupancyMap::applyUpdate(std::uint32_t idx, bool hit, InsertResult& result) {
  const float update = hit ? hit_log_ : miss_log_;
  float value = log_odds_[idx];
  const std::uint8_t before = state_[idx];
  result.touched.push_back(grid_.voxel(idx));
  result.touched_hit.push_back(hit ? 1 : 0);
  if (hit) ++result.occupied_updates; else ++result.free_updates;
  if (std::isnan(value)) {
    value = 0.0f;
    ++known_count_;
  } else if ((update >= 0 && value >= clamp_max_log_) || (update <= 0 && value <= clamp_min_log_)) {
    return;
  }
  value += update;
  if (value < clamp_min_log_) value = clamp_min_log_;
  else if (value > clamp_max_log_) value = clamp_max_log_;
  log_odds_[idx] = value;
  markDirty(idx);
  const std::uint8_t after =
      static_cast<std::uint8_t>(value >= occ_log_ ? Occupancy::Occupied : Occupancy::Free);
  state_[idx] = after;
  if (after != before) result.changed.push_back(result.touched.back());
}

void OccupancyMap::markDirty(std::uint32_t idx) const {
  if (dirty_flag_[idx]) return;
  dirty_flag_[idx] = 1;
  dirty_.push_back(idx);
}

}  // namespace real
