#include "real/sim/place_recognition.hpp"

#include <algorithm>
#include <cmath>

#include "real/core/error.hpp"
#include "real/sim/depth_camera.hpp"

namespace real::sim {

const char* toString(PlaceRecognitionRule rule) {
  switch (rule) {
    case PlaceRecognitionRule::Model: return "model";
    case PlaceRecognitionRule::Always: return "always";
  }
  return "model";
}

PlaceRecognitionRule placeRecognitionRuleFromString(const std::string& name) {
  if (name == "model") return PlaceRecognitionRule::Model;
  if (name == "always") return PlaceRecognitionRule::Always;
  throw Error("place recognition rule must be 'model' or 'always', got '" + name + "'");
}

void PlaceRecognitionOptions::validate() const {
  const auto fraction = [](double v, const char* field) {
    real::detail::require(v >= 0.0 && v <= 1.0, std::string("PlaceRecognitionOptions.") + field +
                                                    " must lie in [0, 1], got " + real::detail::toString(v));
  };
  fraction(recall_matched, "recall_matched");
  real::detail::requirePositive(distance_half, "PlaceRecognitionOptions.distance_half");
  real::detail::requirePositive(yaw_half, "PlaceRecognitionOptions.yaw_half");
  fraction(min_overlap, "min_overlap");
  real::detail::require(view_columns >= 1, "PlaceRecognitionOptions.view_columns must be >= 1, got " +
                                               std::to_string(view_columns));
  real::detail::require(view_rows >= 1, "PlaceRecognitionOptions.view_rows must be >= 1, got " +
                                            std::to_string(view_rows));
  real::detail::requirePositive(view_voxel, "PlaceRecognitionOptions.view_voxel");
}

double recognitionProbability(const PlaceRecognitionOptions& o, const Pose4& earlier, const Pose4& current,
                              double overlap) {
  if (overlap < o.min_overlap) return 0.0;
  const double d = (current.p_W - earlier.p_W).norm() / o.distance_half;
  const double yaw = std::abs(wrapAngle(current.yaw - earlier.yaw)) / o.yaw_half;
  return o.recall_matched * std::exp2(-(d * d + yaw * yaw));
}

std::int64_t viewKey(const Vec3& p_W, double voxel) {
  constexpr std::int64_t kOffset = std::int64_t{1} << 20;
  constexpr std::int64_t kMask = (std::int64_t{1} << 21) - 1;
  std::int64_t key = 0;
  for (int axis = 0; axis < 3; ++axis) {
    const auto i = static_cast<std::int64_t>(std::floor(p_W[axis] / voxel)) + kOffset;
    key = (key << 21) | (i & kMask);
  }
  return key;
}

double viewOverlap(const std::vector<std::int64_t>& a, const std::vector<std::int64_t>& b) {
  if (a.empty() || b.empty()) return 0.0;
  std::size_t common = 0;
  for (auto i = a.begin(), j = b.begin(); i != a.end() && j != b.end();) {
    if (*i < *j) {
      ++i;
    } else if (*j < *i) {
      ++j;
    } else {
      ++common;
      ++i;
      ++j;
    }
  }
  return static_cast<double>(common) / static_cast<double>(std::max(a.size(), b.size()));
}

SceneView rayCastSceneView(const RayCaster& caster, const PinholeCamera& camera,
                           const PlaceRecognitionOptions& options) {
  options.validate();
  camera.validate();
  // Ray directions in the optical frame C, through the centres of a view_columns x view_rows
  // grid of equal cells over the image.
  std::vector<Vec3> rays_C;
  for (int r = 0; r < options.view_rows; ++r) {
    for (int c = 0; c < options.view_columns; ++c) {
      const double u = (c + 0.5) * camera.width / options.view_columns;
      const double v = (r + 0.5) * camera.height / options.view_rows;
      rays_C.push_back(Vec3((u - camera.cx) / camera.fx, (v - camera.cy) / camera.fy, 1.0).normalized());
    }
  }
  const double range = camera.max_range;
  const double voxel = options.view_voxel;
  return [&caster, rays_C = std::move(rays_C), range, voxel](const Pose4& truth) {
    const Eigen::Isometry3d T_WC = cameraPoseFromBody(truth.p_W, truth.yaw);
    std::vector<std::int64_t> keys;
    keys.reserve(rays_C.size());
    for (const Vec3& d_C : rays_C) {
      const RayHit hit = caster.raycast(T_WC.translation(), T_WC.linear() * d_C, range);
      if (hit.hit) keys.push_back(viewKey(hit.p_W, voxel));
    }
    std::sort(keys.begin(), keys.end());
    keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
    return keys;
  };
}

}  // namespace real::sim
