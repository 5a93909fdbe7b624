#pragma once

#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "real/core/error.hpp"
#include "real/core/types.hpp"

namespace real {

/// Pinhole depth camera. Its frame C is the optical frame: +z along the optical axis, +x to
/// the right of the image, +y down the image. A pixel (u, v) looks along
/// ((u + 0.5 - cx) / fx, (v + 0.5 - cy) / fy, 1) in C.
struct PinholeCamera {
  int width = 160;        ///< [px]
  int height = 120;       ///< [px]
  double fx = 80.0;       ///< [px] focal length along x
  double fy = 80.0;       ///< [px] focal length along y
  double cx = 80.0;       ///< [px] principal point, x
  double cy = 60.0;       ///< [px] principal point, y
  double max_range = 6.0; ///< [m] r_max: returns beyond it are treated as free rays of this length

  /// A camera whose image spans `h_fov` x `v_fov` [rad] with the principal point at the centre.
  /// The paper's camera is 90 x 67.5 deg (Table I).
  static PinholeCamera fromFov(double h_fov, double v_fov, int width, int height, double max_range) {
    detail::require(h_fov > 0.0 && h_fov < 3.1, "PinholeCamera h_fov must be in (0, 3.1) rad, got " + detail::toString(h_fov));
    detail::require(v_fov > 0.0 && v_fov < 3.1, "PinholeCamera v_fov must be in (0, 3.1) rad, got " + detail::toString(v_fov));
    PinholeCamera c;
    c.width = width;
    c.height = height;
    c.fx = 0.5 * width / std::tan(0.5 * h_fov);
    c.fy = 0.5 * height / std::tan(0.5 * v_fov);
    c.cx = 0.5 * width;
    c.cy = 0.5 * height;
    c.max_range = max_range;
    c.validate();
    return c;
  }

  double horizontalFov() const { return 2.0 * std::atan(0.5 * width / fx); }
  double verticalFov() const { return 2.0 * std::atan(0.5 * height / fy); }

  /// Direction in C (not normalised, z = 1) of the ray through the centre of pixel (u, v).
  Vec3 ray(int u, int v) const { return Vec3((u + 0.5 - cx) / fx, (v + 0.5 - cy) / fy, 1.0); }

  /// Throws real::Error naming the first invalid field.
  void validate() const {
    detail::require(width > 0 && height > 0 && width <= 4096 && height <= 4096,
                    "PinholeCamera width and height must be in 1..4096, got " +
                        std::to_string(width) + " x " + std::to_string(height));
    detail::requirePositive(fx, "PinholeCamera.fx");
    detail::requirePositive(fy, "PinholeCamera.fy");
    detail::requireFinite(cx, "PinholeCamera.cx");
    detail::requireFinite(cy, "PinholeCamera.cy");
    detail::requirePositive(max_range, "PinholeCamera.max_range");
  }
};

/// A depth image: depth along the optical axis (C's z) in metres, row-major, width x height.
/// A pixel with no return holds NaN, 0 or +inf.
struct DepthImage {
  int width = 0;
  int height = 0;
  std::vector<float> depth;  ///< [m] row-major, size width * height

  DepthImage() = default;
  DepthImage(int w, int h) : width(w), height(h), depth(static_cast<std::size_t>(w) * h, std::numeric_limits<float>::quiet_NaN()) {}

  float& at(int u, int v) { return depth[static_cast<std::size_t>(v) * width + u]; }
  float at(int u, int v) const { return depth[static_cast<std::size_t>(v) * width + u]; }
  static bool isReturn(float d) { return std::isfinite(d) && d > 0.0f; }
};

/// The fixed rotation from the optical frame C to a body frame B with x forward, y left, z up:
/// C's z (optical axis) is B's x, C's x (image right) is B's -y, C's y (image down) is B's -z.
inline Eigen::Matrix3d rotationBodyFromOptical() {
  Eigen::Matrix3d R_BC;
  R_BC << 0, 0, 1,
         -1, 0, 0,
          0, -1, 0;
  return R_BC;
}

/// Pose of a forward-looking camera in the world: body at p_W with heading `yaw` and `pitch`
/// (positive pitch looks down, aerospace convention), optical frame attached by
/// rotationBodyFromOptical().
inline Eigen::Isometry3d cameraPoseFromBody(const Vec3& p_W, double yaw, double pitch = 0.0) {
  Eigen::Isometry3d T_WC = Eigen::Isometry3d::Identity();
  const Eigen::Matrix3d R_WB = (Eigen::AngleAxisd(yaw, Vec3::UnitZ()) *
                                Eigen::AngleAxisd(pitch, Vec3::UnitY())).toRotationMatrix();
  T_WC.linear() = R_WB * rotationBodyFromOptical();
  T_WC.translation() = p_W;
  return T_WC;
}

}  // namespace real
