#pragma once

#include <optional>

#include <Eigen/Core>

#include "real/map/depth_image.hpp"

namespace real::detail {

/// Image coordinates (u right, v down, pixel (i, j) covers [i, i + 1) x [j, j + 1)) of a point
/// p_C in the optical frame C, or nullopt when it lies behind the camera (z <= 0) or outside
/// the image.
inline std::optional<Eigen::Vector2d> pixelOf(const PinholeCamera& camera, const Vec3& p_C) {
  if (p_C.z() <= 0.0) return std::nullopt;
  const double u = camera.fx * p_C.x() / p_C.z() + camera.cx;
  const double v = camera.fy * p_C.y() / p_C.z() + camera.cy;
  if (!(u >= 0.0 && u < camera.width && v >= 0.0 && v < camera.height)) return std::nullopt;
  return Eigen::Vector2d(u, v);
}

}  // namespace real::detail
