#include "real/map/detail/anchored_submaps.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "real/core/error.hpp"

namespace real {

namespace {

constexpr float kNone = std::numeric_limits<float>::quiet_NaN();

// OctoMap's log-odds of a probability, in float as OcTree stores it.
float logOdds(double p) { return static_cast<float>(std::log(p / (1.0 - p))); }

/// Row-major index of `local` (0 <= local < dims) in a box of `dims` voxels.
std::size_t boxSlot(const VoxelIndex& local, const VoxelIndex& dims) {
  return (static_cast<std::size_t>(local.z()) * dims.y() + local.y()) * dims.x() + local.x();
}

/// Corner c (0..7; bit 0 x, bit 1 y, bit 2 z: 1 takes hi) of the box [lo, hi].
Vec3 boxCorner(const Vec3& lo, const Vec3& hi, int c) {
  return Vec3((c & 1) ? hi.x() : lo.x(), (c & 2) ? hi.y() : lo.y(), (c & 4) ? hi.z() : lo.z());
}

bool isIdentity(const Eigen::Isometry3d& D) {
  return D.translation().norm() < 1e-12 && (D.linear() - Eigen::Matrix3d::Identity()).norm() < 1e-12;
}

}  // namespace

void MapReanchorOptions::validate() const {
  detail::requireFinite(min_shift, "MapReanchorOptions.min_shift");
  detail::requireNonNegative(min_shift, "MapReanchorOptions.min_shift");
  detail::requireFinite(submap_min_shift, "MapReanchorOptions.submap_min_shift");
  detail::requireNonNegative(submap_min_shift, "MapReanchorOptions.submap_min_shift");
  detail::requirePositive(anchor_spacing, "MapReanchorOptions.anchor_spacing");
  detail::requirePositive(anchor_yaw, "MapReanchorOptions.anchor_yaw");
}

detail::AnchoredSubmaps::AnchoredSubmaps(const OccupancyMap& map) : map_(&map) {
  const OccupancyMapOptions& o = map.options();
  hit_log_ = logOdds(o.prob_hit);
  miss_log_ = logOdds(o.prob_miss);
  clamp_min_log_ = logOdds(o.clamp_min);
  clamp_max_log_ = logOdds(o.clamp_max);
  occ_log_ = logOdds(o.occupancy_threshold);
}

// OccupancyMap::applyUpdate's rule on a value that may be unset (NaN: starts at 0).
float detail::AnchoredSubmaps::add(float value, float update) const {
  if (std::isnan(value)) value = 0.0f;
  value += update;
  return std::clamp(value, clamp_min_log_, clamp_max_log_);
}

void detail::AnchoredSubmaps::record(const InsertResult& inserted, std::optional<std::size_t> anchor,
                             const Eigen::Isometry3d& T_WA) {
  detail::require(inserted.touched_hit.size() == inserted.touched.size(),
                  "AnchoredSubmaps::record needs one hit flag per touched voxel, got " +
                      std::to_string(inserted.touched_hit.size()) + " for " +
                      std::to_string(inserted.touched.size()));
  if (open_ && open_->anchor != anchor) close();
  if (!open_) open_ = OpenSubmap{anchor, T_WA, {}};
  const detail::VoxelGrid& grid = map_->grid();
  for (std::size_t i = 0; i < inserted.touched.size(); ++i) {
    const auto idx = static_cast<std::uint32_t>(grid.linear(inserted.touched[i]));
    auto [it, fresh] = open_->log_odds.try_emplace(idx, kNone);
    (void)fresh;
    it->second = add(it->second, inserted.touched_hit[i] ? hit_log_ : miss_log_);
  }
}

void detail::AnchoredSubmaps::close() {
  if (!open_) return;
  if (open_->log_odds.empty()) {
    open_.reset();
    return;
  }
  const detail::VoxelGrid& grid = map_->grid();
  VoxelIndex lo = VoxelIndex::Constant(std::numeric_limits<int>::max());
  VoxelIndex hi = VoxelIndex::Constant(std::numeric_limits<int>::min());
  for (const auto& [idx, value] : open_->log_odds) {
    const VoxelIndex v = grid.voxel(idx);
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  Submap s;
  s.anchor = open_->anchor;
  s.T_WA_then = open_->T_WA_then;
  s.T_WA_fused = open_->T_WA_then;
  s.lo = lo;
  s.dims = (hi - lo).array() + 1;
  s.log_odds.assign(static_cast<std::size_t>(s.dims.prod()), kNone);
  for (const auto& [idx, value] : open_->log_odds) {
    const VoxelIndex l = grid.voxel(idx) - lo;
    s.log_odds[boxSlot(l, s.dims)] = value;
  }
  closed_.push_back(std::move(s));
  open_.reset();
}

double detail::AnchoredSubmaps::pendingShift(const Submap& s, const AnchorPose& anchor_pose) const {
  if (!s.anchor) return 0.0;
  const Eigen::Isometry3d D = anchor_pose(*s.anchor) * s.T_WA_fused.inverse();
  const Vec3 lo_W = map_->centerOf(s.lo);
  const Vec3 hi_W = map_->centerOf(s.lo + s.dims - VoxelIndex::Ones());
  // A rigid motion moves a box's points farthest at one of its corners.
  double shift = 0.0;
  for (int c = 0; c < 8; ++c) {
    const Vec3 p = boxCorner(lo_W, hi_W, c);
    shift = std::max(shift, (D * p - p).norm());
  }
  return shift;
}

double detail::AnchoredSubmaps::maxShift(const AnchorPose& anchor_pose) const {
  double shift = 0.0;
  for (const Submap& s : closed_) shift = std::max(shift, pendingShift(s, anchor_pose));
  if (open_ && open_->anchor) {
    const Eigen::Isometry3d D = anchor_pose(*open_->anchor) * open_->T_WA_then.inverse();
    const detail::VoxelGrid& grid = map_->grid();
    for (const auto& [idx, value] : open_->log_odds) {
      const Vec3 p = map_->centerOf(grid.voxel(idx));
      shift = std::max(shift, (D * p - p).norm());
    }
  }
  return shift;
}

namespace {

/// The bounds [m] of the box [lo, hi] (metres) moved by D.
void movedBounds(const Eigen::Isometry3d& D, const Vec3& lo_W, const Vec3& hi_W, Vec3& tlo, Vec3& thi) {
  tlo = Vec3::Constant(std::numeric_limits<double>::infinity());
  thi = -tlo;
  for (int c = 0; c < 8; ++c) {
    const Vec3 q = D * boxCorner(lo_W, hi_W, c);
    tlo = tlo.cwiseMin(q);
    thi = thi.cwiseMax(q);
  }
}

}  // namespace

Eigen::Isometry3d detail::AnchoredSubmaps::placedMotion(const Submap& s) const {
  if (!s.anchor) return Eigen::Isometry3d::Identity();
  return s.T_WA_fused * s.T_WA_then.inverse();
}

detail::AnchoredSubmaps::Placement detail::AnchoredSubmaps::placement(const Submap& s,
                                                                      const Eigen::Isometry3d& D) const {
  const detail::VoxelGrid& grid = map_->grid();
  const VoxelIndex g_lo = grid.lowest();
  const VoxelIndex g_hi = grid.lowest() + grid.dims() - VoxelIndex::Ones();
  const auto clipped = [&](const VoxelIndex& lo, const VoxelIndex& hi) -> std::optional<Box> {
    const Box b{lo.cwiseMax(g_lo), hi.cwiseMin(g_hi)};
    if ((b.hi.array() < b.lo.array()).any()) return std::nullopt;
    return b;
  };
  const VoxelIndex last = s.lo + s.dims - VoxelIndex::Ones();
  if (isIdentity(D)) return Placement{VoxelIndex::Zero(), clipped(s.lo, last)};
  // The moved box's bounding box in the target grid.
  const double res = map_->resolution();
  Vec3 tlo, thi;
  movedBounds(D, s.lo.cast<double>() * res, (s.lo + s.dims).cast<double>() * res, tlo, thi);
  if (const auto k = voxelShift(s, D, tlo, thi)) return Placement{*k, clipped(s.lo + *k, last + *k)};
  // Clipped to the grid in metres before any voxel index is taken: a correction may move the
  // box arbitrarily far, and the index of a point 1e12 m away does not fit an int (found by
  // fuzz_explorer). A box moved off the grid contributes nothing.
  const Vec3 grid_lo_W = grid.lowest().cast<double>() * res;
  const Vec3 grid_hi_W = (grid.lowest() + grid.dims()).cast<double>() * res;
  if (!((thi.array() >= grid_lo_W.array()).all() && (tlo.array() <= grid_hi_W.array()).all())) return {};
  return Placement{std::nullopt, clipped(map_->voxelOf(tlo.cwiseMax(grid_lo_W)), map_->voxelOf(thi.cwiseMin(grid_hi_W)))};
}

void detail::AnchoredSubmaps::fuseInto(const Submap& s, const Eigen::Isometry3d& D, const Placement& at,
                                       std::vector<float>& out, std::vector<float>& scratch, const Box* clip,
                                       const std::vector<std::uint8_t>* mask) const {
  const detail::VoxelGrid& grid = map_->grid();
  const auto boxIndex = [&](const VoxelIndex& v) -> std::optional<std::size_t> {
    const VoxelIndex l = v - s.lo;
    if ((l.array() < 0).any() || (l.array() >= s.dims.array()).any()) return std::nullopt;
    return boxSlot(l, s.dims);
  };
  // Submap values are already within the clamps, so add()'s rule (unset = 0) is the fusion rule.
  const auto fuse = [&](std::size_t target, float value) {
    if (mask && !(*mask)[target]) return;
    out[target] = add(out[target], value);
  };
  // Every source voxel lands on source + k: a copy (of the sources whose target is in clip).
  const auto fuseShifted = [&](const VoxelIndex& k) {
    VoxelIndex from = VoxelIndex::Zero(), to = s.dims - VoxelIndex::Ones();
    if (clip) {
      from = from.cwiseMax(clip->lo - k - s.lo);
      to = to.cwiseMin(clip->hi - k - s.lo);
    }
    for (int z = from.z(); z <= to.z(); ++z) {
      for (int y = from.y(); y <= to.y(); ++y) {
        for (int x = from.x(); x <= to.x(); ++x) {
          const float value = s.log_odds[boxSlot(VoxelIndex(x, y, z), s.dims)];
          if (std::isnan(value)) continue;
          const VoxelIndex v = s.lo + VoxelIndex(x, y, z) + k;
          if (grid.contains(v)) fuse(grid.linear(v), value);
        }
      }
    }
  };

  if (at.shift) return fuseShifted(*at.shift);
  if (!at.box) return;
  VoxelIndex a = at.box->lo, b = at.box->hi;
  if (clip) {
    // Each target voxel's value depends on its own pull and the pushes onto it only, so a
    // sub-box of the target gives the same values there.
    a = a.cwiseMax(clip->lo);
    b = b.cwiseMin(clip->hi);
  }
  if ((b.array() < a.array()).any()) return;
  const VoxelIndex tdims = (b - a).array() + 1;
  scratch.assign(static_cast<std::size_t>(tdims.prod()), kNone);
  const auto targetSlot = [&](const VoxelIndex& v) { return boxSlot(v - a, tdims); };

  // Nearest-neighbour pull: every target voxel whose centre comes from inside the box.
  const Eigen::Isometry3d D_inv = D.inverse();
  for (int z = a.z(); z <= b.z(); ++z) {
    for (int y = a.y(); y <= b.y(); ++y) {
      for (int x = a.x(); x <= b.x(); ++x) {
        const VoxelIndex v(x, y, z);
        const auto src = boxIndex(map_->voxelOf(D_inv * map_->centerOf(v)));
        if (src) scratch[targetSlot(v)] = s.log_odds[*src];
      }
    }
  }
  // Push of the occupied voxels: a rotation can skip a source voxel, never a wall voxel.
  for (int z = 0; z < s.dims.z(); ++z) {
    for (int y = 0; y < s.dims.y(); ++y) {
      for (int x = 0; x < s.dims.x(); ++x) {
        const float value = s.log_odds[boxSlot(VoxelIndex(x, y, z), s.dims)];
        if (!(value >= occ_log_)) continue;
        const VoxelIndex t = map_->voxelOf(D * map_->centerOf(s.lo + VoxelIndex(x, y, z)));
        if ((t.array() < a.array()).any() || (t.array() > b.array()).any()) continue;
        float& slot = scratch[targetSlot(t)];
        if (std::isnan(slot) || slot < value) slot = value;
      }
    }
  }
  for (int z = a.z(); z <= b.z(); ++z) {
    for (int y = a.y(); y <= b.y(); ++y) {
      for (int x = a.x(); x <= b.x(); ++x) {
        const VoxelIndex v(x, y, z);
        const float value = scratch[targetSlot(v)];
        if (!std::isnan(value)) fuse(grid.linear(v), value);
      }
    }
  }
}

// The nearest-neighbour resampling below is a shift by whole voxels k when the motion D moves
// every source voxel centre to within 0.45 voxel (per axis) of its centre shifted by k, and
// D^-1 every centre of the target box to within 0.45 voxel of its centre shifted by -k: then the
// pull finds source v - k for every target v, and the push lands every occupied source voxel s
// on s + k, where the pull already put the same value. Each component of D p - p is affine in
// p, so its extremes over a box lie at the box's corners. This is the common case under a loop
// correction (most submaps move by a near-translation), and it gives the same values as the
// general path, in a fraction of the time (BM_MapReanchorFuseMine).
std::optional<VoxelIndex> detail::AnchoredSubmaps::voxelShift(const Submap& s, const Eigen::Isometry3d& D,
                                                              const Vec3& tlo, const Vec3& thi) const {
  const double res = map_->resolution();
  const double tolerance = 0.45 * res;
  const Vec3 lo_c = map_->centerOf(s.lo);
  const Vec3 hi_c = map_->centerOf(s.lo + s.dims - VoxelIndex::Ones());
  const Vec3 mid_shift = D * (0.5 * (lo_c + hi_c)) - 0.5 * (lo_c + hi_c);
  if (!(mid_shift.cwiseAbs().maxCoeff() < 1e6 * res)) return std::nullopt;  // far off: the general path clips
  const VoxelIndex k = (mid_shift / res).array().round().cast<int>();
  const Vec3 k_W = k.cast<double>() * res;
  const auto within = [&](const Eigen::Isometry3d& M, const Vec3& lo, const Vec3& hi, const Vec3& expected) {
    for (int c = 0; c < 8; ++c) {
      const Vec3 p = boxCorner(lo, hi, c);
      if (!((M * p - p - expected).cwiseAbs().maxCoeff() < tolerance)) return false;
    }
    return true;
  };
  if (!within(D, lo_c, hi_c, k_W)) return std::nullopt;
  // The target box's voxel centres (the general path's a .. b before clipping to the grid).
  const Vec3 a_c = map_->centerOf(map_->voxelOf(tlo));
  const Vec3 b_c = map_->centerOf(map_->voxelOf(thi));
  if (!within(D.inverse(), a_c, b_c, -k_W)) return std::nullopt;
  return k;
}

std::vector<float> detail::AnchoredSubmaps::fuse(const AnchorPose& anchor_pose) {
  close();
  std::vector<float> out(map_->grid().size(), kNone);
  std::vector<float> scratch;
  for (Submap& s : closed_) {
    if (s.anchor) s.T_WA_fused = anchor_pose(*s.anchor);
    const Eigen::Isometry3d D = placedMotion(s);
    s.at = placement(s, D);
    s.placed = true;
    fuseInto(s, D, s.at, out, scratch);
  }
  fused_once_ = true;
  return out;
}

std::vector<float> detail::AnchoredSubmaps::fuseAsPlaced() const {
  std::vector<float> out(map_->grid().size(), kNone);
  std::vector<float> scratch;
  for (const Submap& s : closed_) {
    const Eigen::Isometry3d D = placedMotion(s);
    fuseInto(s, D, s.placed ? s.at : placement(s, D), out, scratch);
  }
  return out;
}

detail::AnchoredSubmaps::Refused detail::AnchoredSubmaps::refuse(const AnchorPose& anchor_pose, double min_shift) {
  Refused r;
  if (!fused_once_) {
    r.full = true;
    r.values = fuse(anchor_pose);
    r.moved = closed_.size();
    return r;
  }
  close();
  // Place anew what needs it; the old and new footprints of those are what changes.
  std::vector<Box> dirty;
  for (Submap& s : closed_) {
    if (s.placed && pendingShift(s, anchor_pose) < min_shift) continue;
    ++r.moved;
    // Where its values are in the map now: where it was placed, or, never placed, where its
    // frames were integrated.
    const std::optional<Box> before = s.placed ? s.at.box : placement(s, Eigen::Isometry3d::Identity()).box;
    if (before) dirty.push_back(*before);
    if (s.anchor) s.T_WA_fused = anchor_pose(*s.anchor);
    s.placed = true;
    s.at = placement(s, placedMotion(s));
    if (s.at.box) dirty.push_back(*s.at.box);
  }
  if (dirty.empty()) return r;

  const detail::VoxelGrid& grid = map_->grid();
  if (work_.size() != grid.size()) {
    work_.assign(grid.size(), kNone);
    mask_.assign(grid.size(), 0);
  }
  for (const Box& d : dirty) {
    for (int z = d.lo.z(); z <= d.hi.z(); ++z) {
      for (int y = d.lo.y(); y <= d.hi.y(); ++y) {
        for (int x = d.lo.x(); x <= d.hi.x(); ++x) {
          const auto idx = static_cast<std::uint32_t>(grid.linear(VoxelIndex(x, y, z)));
          if (mask_[idx]) continue;
          mask_[idx] = 1;
          r.voxels.push_back(idx);
        }
      }
    }
  }
  // Every submap that writes into the changed voxels, in recording order: the same additions
  // as fuse() makes there.
  std::vector<float> scratch;
  for (const Submap& s : closed_) {
    if (!s.at.box) continue;
    std::optional<Box> clip;
    for (const Box& d : dirty) {
      if (!d.intersects(*s.at.box)) continue;
      clip = clip ? Box{clip->lo.cwiseMin(d.lo), clip->hi.cwiseMax(d.hi)} : d;
    }
    if (!clip) continue;
    const Box c{clip->lo.cwiseMax(s.at.box->lo), clip->hi.cwiseMin(s.at.box->hi)};
    fuseInto(s, placedMotion(s), s.at, work_, scratch, &c, &mask_);
  }
  std::sort(r.voxels.begin(), r.voxels.end());
  r.values.reserve(r.voxels.size());
  for (const std::uint32_t idx : r.voxels) {
    r.values.push_back(work_[idx]);
    work_[idx] = kNone;
    mask_[idx] = 0;
  }
  return r;
}

std::size_t detail::AnchoredSubmaps::memoryBytes() const {
  std::size_t bytes = 0;
  for (const Submap& s : closed_) bytes += s.log_odds.capacity() * sizeof(float) + sizeof(Submap);
  if (open_) bytes += open_->log_odds.size() * (sizeof(std::uint32_t) + sizeof(float) + 2 * sizeof(void*));
  bytes += work_.capacity() * sizeof(float) + mask_.capacity();
  return bytes;
}

}  // namespace real
