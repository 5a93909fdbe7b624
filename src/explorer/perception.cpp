#include "perception.hpp"

#include <chrono>
#include <cmath>

namespace real::detail {

namespace {

double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

double yawOf(const Eigen::Isometry3d& T) { return std::atan2(T.linear()(1, 0), T.linear()(0, 0)); }

}  // namespace

void PerceptionUpdate::add(const PerceptionUpdate& later) {
  F_new_W.insert(F_new_W.end(), later.F_new_W.begin(), later.F_new_W.end());
  changed.insert(changed.end(), later.changed.begin(), later.changed.end());
  discovered += later.discovered;
  reentered += later.reentered;
  put_to_sleep += later.put_to_sleep;
  if (later.put_to_sleep > 0) sleep_near_W = later.sleep_near_W;
  map_ms += later.map_ms;
  frontier_ms += later.frontier_ms;
}

Perception::Perception(const ExplorerOptions& options)
    : camera_(options.camera),
      reanchor_options_(options.reanchor),
      new_frontier_unknown_only_(options.new_frontier_unknown_only),
      map_(options.map),
      frontier_(map_),
      submaps_(map_),
      clusters_(frontier_, options.clusters),
      dormant_(frontier_, options.dormant_frontier) {}

void Perception::record(const InsertResult& inserted, const Eigen::Isometry3d& T_WB, double time) {
  if (!reanchor_options_.enabled) return;
  const bool fresh =
      anchors_.empty() ||
      (anchors_.back().T_WB.translation() - T_WB.translation()).norm() >= reanchor_options_.anchor_spacing ||
      std::abs(wrapAngle(yawOf(T_WB) - yawOf(anchors_.back().T_WB))) >= reanchor_options_.anchor_yaw;
  if (fresh) anchors_.push_back(MapAnchor{time, T_WB});
  submaps_.record(inserted, anchors_.size() - 1, anchors_.back().T_WB);
}

PerceptionUpdate Perception::updateFrontier(const std::vector<VoxelIndex>& changed) {
  const auto t0 = std::chrono::steady_clock::now();
  PerceptionUpdate out;
  const FrontierUpdate update = frontier_.update(changed);
  const std::vector<VoxelIndex>& f_new = new_frontier_unknown_only_ ? update.discovered : update.F_new;
  out.F_new_W.reserve(f_new.size());
  for (const VoxelIndex& v : f_new) out.F_new_W.push_back(map_.centerOf(v));
  out.discovered = update.discovered.size();
  out.reentered = update.F_new.size() - update.discovered.size();
  clusters_.update(update);
  out.changed = changed;
  out.frontier_ms = msSince(t0);
  return out;
}

PerceptionUpdate Perception::integrate(const DepthImage& image, const Eigen::Isometry3d& T_WC,
                                       const Eigen::Isometry3d& T_WB, double time) {
  const auto t0 = std::chrono::steady_clock::now();
  const InsertResult inserted = map_.insertDepthImage(image, camera_, T_WC);
  record(inserted, T_WB, time);
  const double map_ms = msSince(t0);
  PerceptionUpdate out = updateFrontier(inserted.changed);
  out.map_ms = map_ms;
  // Frontier cells this frame shows to be unresolvable sleep until their neighbourhood changes
  // (DormantFrontier); they leave F_map and their clusters.
  const auto t1 = std::chrono::steady_clock::now();
  const std::vector<VoxelIndex> asleep = dormant_.observe(image, camera_, T_WC, inserted);
  if (!asleep.empty()) {
    clusters_.update(frontier_.setDormant(asleep));
    out.put_to_sleep = asleep.size();
    out.sleep_near_W = map_.centerOf(asleep.front());
  }
  out.frontier_ms += msSince(t1);
  return out;
}

PerceptionUpdate Perception::integrate(const std::vector<Vec3>& points_W, const Vec3& o_W, double time) {
  const auto t0 = std::chrono::steady_clock::now();
  const InsertResult inserted = map_.insertPointCloud(points_W, o_W);
  record(inserted, Eigen::Isometry3d(Eigen::Translation3d(o_W)), time);
  const double map_ms = msSince(t0);
  PerceptionUpdate out = updateFrontier(inserted.changed);
  out.map_ms = map_ms;
  return out;
}

PerceptionUpdate Perception::declareFree(const Vec3& c_W, double radius, const Eigen::Isometry3d& T_WB, double time) {
  const InsertResult declared = map_.setFreeSphere(c_W, radius);
  record(declared, T_WB, time);
  return updateFrontier(declared.changed);
}

std::vector<Eigen::Isometry3d> Perception::movedAnchors(const PastPoseCorrection& past) const {
  std::vector<Eigen::Isometry3d> moved;
  if (!reanchor_options_.enabled || !past) return moved;
  moved.reserve(anchors_.size());
  for (const MapAnchor& a : anchors_) {
    moved.push_back(past(a.time, a.T_WB));
    const Eigen::Isometry3d& T = moved.back();
    require(T.matrix().allFinite(),
            "Explorer.correctPoses past-pose correction returned a non-finite pose for time " + toString(a.time));
    require((T.linear().transpose() * T.linear() - Eigen::Matrix3d::Identity()).norm() < 1e-6,
            "Explorer.correctPoses past-pose correction returned a non-rigid pose for time " + toString(a.time));
  }
  return moved;
}

ReanchorResult Perception::reanchor(const std::vector<Eigen::Isometry3d>& moved) {
  ReanchorResult out;
  if (moved.empty() || moved.size() != anchors_.size()) return out;
  for (std::size_t k = 0; k < anchors_.size(); ++k) anchors_[k].T_WB = moved[k];
  submaps_.close();
  const auto anchor_pose = [this](std::size_t k) { return anchors_[k].T_WB; };
  out.shift = submaps_.maxShift(anchor_pose);
  if (out.shift < reanchor_options_.min_shift) return out;
  const auto t0 = std::chrono::steady_clock::now();
  // Only the submaps whose anchors moved by submap_min_shift are placed anew (AnchoredSubmaps::refuse).
  const detail::AnchoredSubmaps::Refused fused = submaps_.refuse(anchor_pose, reanchor_options_.submap_min_shift);
  const InsertResult replaced =
      fused.full ? map_.replaceLogOdds(fused.values) : map_.replaceLogOdds(fused.voxels, fused.values);
  out.submaps_moved = fused.moved;
  const double map_ms = msSince(t0);
  out.update = updateFrontier(replaced.changed);
  dormant_.forget(replaced.changed);
  out.update.map_ms = map_ms;
  out.rebuilt = true;
  return out;
}

}  // namespace real::detail
