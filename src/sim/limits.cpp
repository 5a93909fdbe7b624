#include "real/sim/limits.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "real/core/error.hpp"

namespace real::sim {

namespace {

/// [B] memory a voxel of V costs a run: the planner map's dense mirror and its bookkeeping, the
/// frontier's and the ground truth's per-voxel arrays (docs/simulation.md, measured as the
/// growth of the peak RSS with V).
constexpr double kBytesPerVoxel = 50.0;

std::string megabytes(double bytes) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.0f MB", bytes / 1e6);
  return buf;
}

}  // namespace

void SimulationLimits::validate(const std::string& what) const {
  real::detail::require(max_triangles >= 1, what + ".max_triangles must be >= 1, got 0");
  real::detail::require(max_voxels >= 1, what + ".max_voxels must be >= 1, got 0");
}

std::size_t voxelCount(const Aabb& bounds, double resolution) {
  // MapView's convention, in doubles so that no bounds overflow an int: a voxel is in V when its
  // centre is, i.e. indices ceil(min / res - 0.5) .. floor(max / res - 0.5) per axis.
  const double max = static_cast<double>(std::numeric_limits<std::size_t>::max());
  double count = 1.0;
  for (int axis = 0; axis < 3; ++axis) {
    const double n = std::floor(bounds.max(axis) / resolution - 0.5) - std::ceil(bounds.min(axis) / resolution - 0.5) + 1.0;
    count *= std::max(0.0, n);
    if (!(count < max)) return std::numeric_limits<std::size_t>::max();  // also NaN
  }
  return static_cast<std::size_t>(count);
}

void requireMapWithinLimits(const Aabb& bounds, double resolution, const SimulationLimits& limits,
                            const std::string& what) {
  const std::size_t voxels = voxelCount(bounds, resolution);
  if (voxels <= limits.max_voxels) return;
  throw Error(what + ".bounds " + real::detail::toString(bounds.min) + " .. " + real::detail::toString(bounds.max) +
              " at " + what + ".resolution " + real::detail::toString(resolution) + " m hold " +
              (voxels == std::numeric_limits<std::size_t>::max() ? std::string("more than 1.8e19")
                                                                  : std::to_string(voxels)) +
              " voxels (about " + megabytes(static_cast<double>(voxels) * kBytesPerVoxel) +
              " for the planner's map and the ground truth), more than SimulationLimits.max_voxels = " +
              std::to_string(limits.max_voxels) +
              ": coarsen the resolution, shrink the bounds or raise the limit (scenario limits.max_voxels, "
              "real-explore --max-voxels)");
}

}  // namespace real::sim
