// OccupancyMap, InsertionMode::Downsampled (section III.B): the frame is reduced to its distinct
// end voxels before any ray is cast, and one ray is traced per end voxel.
#include <cmath>
#include <vector>

#include "depth_points.hpp"
#include "end_voxel_table.hpp"
#include "key_range.hpp"
#include "real/map/occupancy_map.hpp"

namespace real {

namespace {

/// floor(t) as an int for |t| < 2^31 without a libm call (the OctoMap key of t = c / res).
inline int floorToInt(double t) {
  const int k = static_cast<int>(t);
  return k - (t < double(k) ? 1 : 0);
}

}  // namespace

// Every point is classified and keyed with the float arithmetic of OccupancyMap::integrate
// (OctoMap's on a float cloud), so the hit voxels are exactly Exact mode's: the point rounded to
// float, its float distance to the float origin against r_max, a truncated end at
// origin + (d / |d|) r_max in float.
void OccupancyMap::addEndPoint(const float* origin, double r_max, const float* p, InsertResult& result,
                               bool is_return) {
  const float d[3] = {p[0] - origin[0], p[1] - origin[1], p[2] - origin[2]};
  const double d2 = double(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  const double f = res_factor_, r2 = r_max * r_max;
  // sqrt(d2) <= r_max decided without the sqrt away from the boundary (relative margin 1e-12,
  // far above the rounding of r2 and of a correctly rounded sqrt).
  const bool within = d2 < r2 * (1.0 - 1e-12) || (d2 <= r2 * (1.0 + 1e-12) && std::sqrt(d2) <= r_max);
  if (is_return && within) {
    ++result.hits;
    end_voxels_->add(detail::EndVoxelTable::pack(floorToInt(f * double(p[0])), floorToInt(f * double(p[1])),
                                                 floorToInt(f * double(p[2]))),
                     p[0], p[1], p[2]);
    return;
  }
  if (is_return) ++result.truncated;
  const float len = float(std::sqrt(d2)), r = float(r_max);
  float e[3];
  for (int a = 0; a < 3; ++a) e[a] = origin[a] + (d[a] / len) * r;
  end_voxels_->add(detail::EndVoxelTable::kTruncatedBit |
                       detail::EndVoxelTable::pack(floorToInt(f * double(e[0])), floorToInt(f * double(e[1])),
                                                   floorToInt(f * double(e[2]))),
                   e[0], e[1], e[2]);
}

// Depth frames: the world point of pixel (u, v) is T_WC (a_u d, b_v d, d) with
// a_u = (u + 0.5 - cx) / fx, b_v = (v + 0.5 - cy) / fy, rounded as backProjectDepth rounds it.
InsertResult OccupancyMap::downsampleDepth(const DepthImage& image, const PinholeCamera& camera,
                                           const Eigen::Isometry3d& T_WC, double r_max) {
  InsertResult result;
  result.points = image.depth.size();
  end_voxels_->clear();
  const Eigen::Matrix3d R = T_WC.linear();
  const Vec3 o = T_WC.translation();
  const float origin[3] = {float(o.x()), float(o.y()), float(o.z())};
  std::vector<double> a_u(static_cast<std::size_t>(image.width));
  std::vector<Vec3> column(static_cast<std::size_t>(image.width));
  for (int u = 0; u < image.width; ++u) {
    a_u[u] = camera.ray(u, 0).x();
    column[u] = detail::pixelColumnTerm(R, a_u[u]);
  }
  const bool clear = options_.clear_no_return;
  const double f = res_factor_, r2 = r_max * r_max;
  // Returns within r_max run into the current end voxel (key `run_key`, lower key corner
  // run_lo) while floor(f p) stays the same: that is lo <= f p < lo + 1 on each axis, decided by
  // compares; the run's sum goes to the table when the voxel changes.
  double run_lo[3] = {0, 0, 0}, run_sum[3] = {0, 0, 0};
  std::uint32_t run_n = 0;
  std::uint64_t run_key = 0;
  const auto flush = [&]() {
    if (run_n > 0) end_voxels_->add(run_key, run_sum, run_n);
    run_n = 0;
  };
  for (int v = 0; v < image.height; ++v) {
    const double b = camera.ray(0, v).y();
    const Vec3 row_term = detail::pixelRowTerm(R, b);
    const float* row = image.depth.data() + static_cast<std::size_t>(v) * image.width;
    for (int u = 0; u < image.width; ++u) {
      const float depth = row[u];
      const bool is_return = DepthImage::isReturn(depth);
      if (!is_return) {
        ++result.no_return;
        if (!clear) continue;
      }
      // No return: a ray of length 2 r_max along the pixel, truncated to r_max.
      const double d = is_return ? double(depth) : 2.0 * r_max / std::sqrt(a_u[u] * a_u[u] + b * b + 1.0);
      const Vec3 p_W = detail::pixelPoint(column[u], row_term, o, d);
      float p[3];
      detail::toFloatPoint(p_W, o, r_max, p);
      const float dd[3] = {p[0] - origin[0], p[1] - origin[1], p[2] - origin[2]};
      const double d2 = double(dd[0] * dd[0] + dd[1] * dd[1] + dd[2] * dd[2]);
      if (!is_return || d2 > r2 * (1.0 - 1e-12)) {  // truncated, or near r_max: the full rule
        flush();
        addEndPoint(origin, r_max, p, result, is_return);
        continue;
      }
      ++result.hits;
      const double t[3] = {f * double(p[0]), f * double(p[1]), f * double(p[2])};
      if (run_n == 0 || !(t[0] >= run_lo[0] && t[0] < run_lo[0] + 1.0 && t[1] >= run_lo[1] &&
                          t[1] < run_lo[1] + 1.0 && t[2] >= run_lo[2] && t[2] < run_lo[2] + 1.0)) {
        flush();
        const int k[3] = {floorToInt(t[0]), floorToInt(t[1]), floorToInt(t[2])};
        for (int a = 0; a < 3; ++a) {
          run_lo[a] = k[a];
          run_sum[a] = 0.0;
        }
        run_key = detail::EndVoxelTable::pack(k[0], k[1], k[2]);
      }
      for (int a = 0; a < 3; ++a) run_sum[a] += p[a];
      ++run_n;
    }
  }
  flush();
  return traceEndVoxels(o, std::move(result));
}

InsertResult OccupancyMap::downsampleCloud(const std::vector<Vec3>& points_W, const Vec3& o_W,
                                           double r_max) {
  InsertResult result;
  result.points = points_W.size();
  end_voxels_->clear();
  const float origin[3] = {float(o_W.x()), float(o_W.y()), float(o_W.z())};
  for (const Vec3& p : points_W) {
    if (!p.allFinite()) {
      ++result.non_finite;
      continue;
    }
    float pf[3];
    detail::toFloatPoint(p, o_W, r_max, pf);
    addEndPoint(origin, r_max, pf, result, true);
  }
  return traceEndVoxels(o_W, std::move(result));
}

// The end voxels of returns are marked hit first (occupied wins over free within a frame, as in
// OctoMap), then one ray per distinct end voxel is traversed to the mean of its points, kept a
// hair inside the voxel so that the traversal ends exactly there; the end voxel itself is not
// traversed (OctoMap's computeRayKeys excludes it too). The mean, not the voxel centre: on the
// benchmark loop and random rooms the centre frees up to 7 % more voxels than plain OctoMap
// (mean: <= 0.06 %) and once turned a voxel the full cloud keeps occupied free; see
// docs/performance.md.
InsertResult OccupancyMap::traceEndVoxels(const Vec3& o_W, InsertResult result) {
  const detail::EndVoxelTable& table = *end_voxels_;
  const std::uint32_t mark_free = beginFrame();
  const std::uint32_t mark_hit = mark_free + 1u;
  int key[3];
  for (std::size_t i = 0; i < table.size(); ++i) {
    const detail::EndVoxelTable::Entry& e = table.entry(i);
    if (e.key & detail::EndVoxelTable::kTruncatedBit) continue;
    detail::EndVoxelTable::unpack(e.key, key);
    const VoxelIndex k(key[0], key[1], key[2]);
    if (!grid_.contains(k)) continue;
    const std::uint32_t idx = static_cast<std::uint32_t>(grid_.linear(k));
    if (mark_[idx] == mark_hit) continue;
    mark_[idx] = mark_hit;
    frame_voxels_.push_back(idx);
  }
  const float origin[3] = {float(o_W.x()), float(o_W.y()), float(o_W.z())};
  const double res = options_.resolution, margin = 1e-2 * res;  // >= 5 float ulps out to OctoMap's key range
  for (std::size_t i = 0; i < table.size(); ++i) {
    const detail::EndVoxelTable::Entry& e = table.entry(i);
    detail::EndVoxelTable::unpack(e.key & ~detail::EndVoxelTable::kTruncatedBit, key);
    float end[3];
    for (int a = 0; a < 3; ++a) {
      const double lo = key[a] * res + margin, hi = (key[a] + 1) * res - margin;
      const double mean = e.sum[a] / double(e.count);
      end[a] = float(mean < lo ? lo : (mean > hi ? hi : mean));
    }
    traverse(origin, end, mark_free);
  }
  result.rays = table.size();
  result.touched.reserve(frame_voxels_.size());
  result.touched_hit.reserve(frame_voxels_.size());
  for (const std::uint32_t idx : frame_voxels_) applyUpdate(idx, mark_[idx] == mark_hit, result);
  return result;
}

}  // namespace real
