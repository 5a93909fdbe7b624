#include "real/map/detail/dormant_frontier.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "real/map/detail/pinhole_projection.hpp"

namespace real {

void DormantFrontierOptions::validate() const {
  detail::require(blocked_views >= 1 && blocked_views <= 255,
                  "DormantFrontierOptions.blocked_views must be in [1, 255], got " + std::to_string(blocked_views));
  detail::requirePositive(max_distance, "DormantFrontierOptions.max_distance");
}

detail::DormantFrontier::DormantFrontier(const Frontier& frontier, const DormantFrontierOptions& options)
    : frontier_(&frontier), options_(options), grid_(frontier.map()) {
  options_.validate();
  views_.assign(grid_.size(), 0);
  stamp_.assign(grid_.size(), 0);
}

void detail::DormantFrontier::countIfBlocked(const VoxelIndex& u, const DepthImage& image, const PinholeCamera& camera,
                                     const Eigen::Isometry3d& T_WC, const Eigen::Isometry3d& T_CW, std::uint32_t mark) {
  const MapView& map = frontier_->map();
  if (!grid_.contains(u) || map.occupancy(u) != Occupancy::Unknown) return;
  const std::size_t i = grid_.linear(u);
  if (stamp_[i] == mark) return;  // once per frame
  stamp_[i] = mark;
  const Vec3 u_C = T_CW * map.centerOf(u);
  if (u_C.norm() > options_.max_distance) return;
  const std::optional<Eigen::Vector2d> px = detail::pixelOf(camera, u_C);
  if (!px) return;
  const int pu = static_cast<int>(px->x()), pv = static_cast<int>(px->y());
  const float d = image.at(pu, pv);
  if (!DepthImage::isReturn(d) || d >= u_C.z()) return;  // no surface, or one beyond u
  const VoxelIndex hit = map.voxelOf(T_WC * (camera.ray(pu, pv) * static_cast<double>(d)));
  if ((hit - u).cwiseAbs().sum() != 1) return;  // the surface is not directly in front of u
  if (views_[i] < 255) ++views_[i];
}

bool detail::DormantFrontier::onlyUnobservableUnknown(const VoxelIndex& f) const {
  const MapView& map = frontier_->map();
  const VoxelIndex* offsets = detail::faceNeighbourOffsets();
  bool any = false;
  for (int k = 0; k < 6; ++k) {
    const VoxelIndex u = f + offsets[k];
    if (!map.inBounds(u) || map.occupancy(u) != Occupancy::Unknown) continue;
    if (!isUnobservable(u)) return false;
    any = true;
  }
  return any;
}

void detail::DormantFrontier::forget(const std::vector<VoxelIndex>& changed) {
  for (const VoxelIndex& v : changed) {
    if (grid_.contains(v)) views_[grid_.linear(v)] = 0;
  }
}

std::vector<VoxelIndex> detail::DormantFrontier::observe(const DepthImage& image, const PinholeCamera& camera,
                                                 const Eigen::Isometry3d& T_WC, const InsertResult& inserted) {
  detail::requireFinite(T_WC.matrix(), "DormantFrontier::observe T_WC");
  camera.validate();
  detail::require(image.width == camera.width && image.height == camera.height &&
                      image.depth.size() == static_cast<std::size_t>(image.width) * image.height,
                  "DormantFrontier::observe image is " + std::to_string(image.width) + " x " +
                      std::to_string(image.height) + ", camera is " + std::to_string(camera.width) + " x " +
                      std::to_string(camera.height));
  detail::require(inserted.touched_hit.size() == inserted.touched.size(),
                  "DormantFrontier::observe inserted.touched_hit must match inserted.touched");
  forget(inserted.changed);
  std::vector<VoxelIndex> out;
  if (!options_.enabled) return out;
  if (++frame_ == 0) {  // the stamps wrapped: clear them once
    std::fill(stamp_.begin(), stamp_.end(), 0u);
    frame_ = 1;
  }
  const MapView& map = frontier_->map();
  const Eigen::Isometry3d T_CW = T_WC.inverse();
  const Vec3 o_W = T_WC.translation();
  // A voxel is at most one voxel nearer than its neighbour u can be.
  const double reach = options_.max_distance + map.resolution();
  const VoxelIndex* offsets = detail::faceNeighbourOffsets();
  const auto near = [&](const VoxelIndex& v) { return (map.centerOf(v) - o_W).norm() <= reach; };
  // Unknown voxels behind this frame's surfaces, and next to the frontier.
  for (std::size_t t = 0; t < inserted.touched.size(); ++t) {
    if (inserted.touched_hit[t] == 0 || !near(inserted.touched[t])) continue;
    for (int k = 0; k < 6; ++k) countIfBlocked(inserted.touched[t] + offsets[k], image, camera, T_WC, T_CW, frame_);
  }
  for (const VoxelIndex& f : frontier_->cells()) {
    if (!near(f)) continue;
    for (int k = 0; k < 6; ++k) countIfBlocked(f + offsets[k], image, camera, T_WC, T_CW, frame_);
  }
  for (const VoxelIndex& f : frontier_->cells()) {
    if (onlyUnobservableUnknown(f)) out.push_back(f);
  }
  return out;
}

}  // namespace real
