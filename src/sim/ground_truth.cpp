#include "real/sim/ground_truth.hpp"

#include <cmath>
#include <deque>
#include <string>

#include "real/core/error.hpp"
#include "real/sim/detail/triangle_box.hpp"

namespace real::sim {

void GroundTruthOptions::validate() const {
  real::detail::requirePositive(resolution, "GroundTruthOptions.resolution");
  real::detail::requireNonNegative(clearance, "GroundTruthOptions.clearance");
}

GroundTruth::GroundTruth(const World& world, const Aabb& bounds, const Vec3& start_W,
                         const GroundTruthOptions& options)
    : options_(options), bounds_(bounds) {
  options.validate();
  bounds.validate("GroundTruth bounds");
  real::detail::requireFinite(start_W, "GroundTruth start_W");
  const double res = options.resolution;
  // The same voxel range as MapView::minVoxel / maxVoxel: centres inside V.
  lo_ = ((bounds.min / res).array() - 0.5).ceil().cast<int>().matrix();
  const VoxelIndex hi = ((bounds.max / res).array() - 0.5).floor().cast<int>().matrix();
  dims_ = (hi - lo_).array() + 1;
  real::detail::require((dims_.array() > 0).all(), "GroundTruth bounds hold no voxel centre");
  const auto inGrid = [&](const VoxelIndex& v) {
    return ((v - lo_).array() >= 0).all() && ((v - lo_).array() < dims_.array()).all();
  };
  cells_.assign(static_cast<std::size_t>(dims_.prod()), VoxelTruth::Free);

  // 1. Voxelise, in voxel units (coordinates / res) so that surfaces on voxel faces stay exact.
  const auto n_vertices = static_cast<int>(world.vertices.size());
  const Vec3 half = Vec3::Constant(0.5);
  for (std::size_t t = 0; t < world.triangles.size(); ++t) {
    const Eigen::Vector3i& tri = world.triangles[t];
    real::detail::require((tri.array() >= 0).all() && (tri.array() < n_vertices).all(),
                    "World triangle " + std::to_string(t) + " indexes a missing vertex: " +
                        real::detail::toString(tri));
    const Vec3 a = world.vertices[tri(0)] / res, b = world.vertices[tri(1)] / res,
               c = world.vertices[tri(2)] / res;
    real::detail::requireFinite(a, "World vertex " + std::to_string(tri(0)));
    real::detail::requireFinite(b, "World vertex " + std::to_string(tri(1)));
    real::detail::requireFinite(c, "World vertex " + std::to_string(tri(2)));
    // Closed cubes: a triangle at x = k touches voxels k - 1 and k.
    const VoxelIndex vmin = (a.cwiseMin(b).cwiseMin(c).array().ceil() - 1.0).cast<int>().matrix().cwiseMax(lo_);
    const VoxelIndex vmax = a.cwiseMax(b).cwiseMax(c).array().floor().cast<int>().matrix().cwiseMin(
        lo_ + dims_ - VoxelIndex::Ones());
    for (int z = vmin.z(); z <= vmax.z(); ++z) {
      for (int y = vmin.y(); y <= vmax.y(); ++y) {
        for (int x = vmin.x(); x <= vmax.x(); ++x) {
          const VoxelIndex v(x, y, z);
          VoxelTruth& cell = cells_[linear(v)];
          if (cell == VoxelTruth::Occupied) continue;
          const auto overlap = detail::triangleBoxOverlap(a, b, c, v.cast<double>() + half, half);
          if (overlap == detail::TriangleBoxOverlap::Interior) cell = VoxelTruth::Occupied;
          if (overlap == detail::TriangleBoxOverlap::Touch) cell = VoxelTruth::Boundary;
        }
      }
    }
  }

  // 2. Voxel offsets a ball of `clearance` around a voxel centre touches (MapView's rule: the
  // closed cube within the radius), in voxel units.
  const double r = options.clearance / res;
  const int reach = static_cast<int>(std::ceil(r + 0.5));
  std::vector<VoxelIndex> ball;
  for (int z = -reach; z <= reach; ++z) {
    for (int y = -reach; y <= reach; ++y) {
      for (int x = -reach; x <= reach; ++x) {
        const Vec3 gap = (VoxelIndex(x, y, z).cast<double>().cwiseAbs().array() - 0.5).cwiseMax(0.0);
        if (gap.norm() <= r) ball.emplace_back(x, y, z);
      }
    }
  }
  const auto fits = [&](const VoxelIndex& v) {
    for (const VoxelIndex& o : ball) {
      const VoxelIndex w = v + o;
      if (!inGrid(w) || cells_[linear(w)] != VoxelTruth::Free) return false;
    }
    return true;
  };

  // Flood fill the centres the vehicle fits at, 6-connected, breadth first.
  const VoxelIndex start = (start_W / res).array().floor().cast<int>().matrix();
  if (!inGrid(start) || !fits(start)) {
    status_ = GroundTruthStatus::StartBlocked;
    return;
  }
  enum : std::uint8_t { kNone = 0, kReached = 1, kFree = 2, kBound = 4 };
  std::vector<std::uint8_t> mark(cells_.size(), kNone);
  std::deque<VoxelIndex> queue{start};
  mark[linear(start)] = kReached;
  while (!queue.empty()) {
    const VoxelIndex v = queue.front();
    queue.pop_front();
    for (const VoxelIndex& o : ball) mark[linear(v + o)] |= kFree;  // 3. swept by the body
    for (int axis = 0; axis < 3; ++axis) {
      for (int step : {-1, 1}) {
        VoxelIndex w = v;
        w(axis) += step;
        if (!inGrid(w) || (mark[linear(w)] & kReached) || !fits(w)) continue;
        mark[linear(w)] |= kReached;
        queue.push_back(w);
      }
    }
  }

  // 4. Non-free voxels 26-adjacent to explorable free ones.
  for (int z = 0; z < dims_.z(); ++z) {
    for (int y = 0; y < dims_.y(); ++y) {
      for (int x = 0; x < dims_.x(); ++x) {
        const VoxelIndex v = lo_ + VoxelIndex(x, y, z);
        if (!(mark[linear(v)] & kFree)) continue;
        for (int dz = -1; dz <= 1; ++dz)
          for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
              const VoxelIndex w = v + VoxelIndex(dx, dy, dz);
              if (inGrid(w) && cells_[linear(w)] != VoxelTruth::Free) mark[linear(w)] |= kBound;
            }
      }
    }
  }
  for (int z = 0; z < dims_.z(); ++z) {
    for (int y = 0; y < dims_.y(); ++y) {
      for (int x = 0; x < dims_.x(); ++x) {
        const VoxelIndex v = lo_ + VoxelIndex(x, y, z);
        const std::uint8_t m = mark[linear(v)];
        if (m & kFree) free_.push_back(v);
        if (m & kBound) {
          occupied_.push_back(v);
          occupied_truth_.push_back(cells_[linear(v)]);
        }
      }
    }
  }
}

std::size_t GroundTruth::linear(const VoxelIndex& v) const {
  const VoxelIndex l = v - lo_;
  return (static_cast<std::size_t>(l.z()) * dims_.y() + l.y()) * dims_.x() + l.x();
}

VoxelTruth GroundTruth::truth(const VoxelIndex& v) const {
  const VoxelIndex l = v - lo_;
  real::detail::require((l.array() >= 0).all() && (l.array() < dims_.array()).all(),
                  "GroundTruth::truth: voxel " + real::detail::toString(v) + " lies outside V");
  return cells_[linear(v)];
}

double GroundTruth::explorableVolume() const {
  const double res = options_.resolution;
  return static_cast<double>(explorableCount()) * res * res * res;
}

Coverage GroundTruth::coverage(const MapView& map) const {
  real::detail::require(map.resolution() == options_.resolution,
                  "GroundTruth::coverage: map resolution " + real::detail::toString(map.resolution()) +
                      " differs from the ground truth's " + real::detail::toString(options_.resolution));
  Coverage c;
  c.total = explorableCount();
  for (const VoxelIndex& v : free_) {
    const Occupancy o = map.occupancy(v);
    c.known += o != Occupancy::Unknown;
    c.correct += o == Occupancy::Free;
    c.free_as_occupied += o == Occupancy::Occupied;
  }
  for (std::size_t i = 0; i < occupied_.size(); ++i) {
    const Occupancy o = map.occupancy(occupied_[i]);
    c.known += o != Occupancy::Unknown;
    const bool boundary = occupied_truth_[i] == VoxelTruth::Boundary;
    c.correct += boundary ? o != Occupancy::Unknown : o == Occupancy::Occupied;
    c.occupied_as_free += !boundary && o == Occupancy::Free;
  }
  if (c.total > 0) {
    c.coverage = static_cast<double>(c.correct) / static_cast<double>(c.total);
    c.known_fraction = static_cast<double>(c.known) / static_cast<double>(c.total);
  }
  const double res = options_.resolution;
  c.explored_volume_m3 = static_cast<double>(c.correct) * res * res * res;
  return c;
}

}  // namespace real::sim
