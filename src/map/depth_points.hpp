#pragma once
// The world point of a depth pixel, written once so that backProjectDepth and both insertion
// modes round it identically (the modes then agree on every end voxel).

#include <Eigen/Core>

#include "real/core/types.hpp"

namespace real::detail {

/// p_W = R_WC (a d, b d, d) + o_W for pixel ray (a, b, 1) in C (PinholeCamera::ray) at depth
/// d, evaluated as (R_WC e_x a + (R_WC e_y b + R_WC e_z)) d + o_W so that a caller may hold the
/// column term (column(R_WC, a)) and the row term (row(R_WC, b)) and get the same rounding.
inline Vec3 pixelColumnTerm(const Eigen::Matrix3d& R_WC, double a) { return R_WC.col(0) * a; }
inline Vec3 pixelRowTerm(const Eigen::Matrix3d& R_WC, double b) {
  return Vec3(R_WC(0, 1) * b + R_WC(0, 2), R_WC(1, 1) * b + R_WC(1, 2), R_WC(2, 1) * b + R_WC(2, 2));
}
inline Vec3 pixelPoint(const Vec3& column, const Vec3& row, const Vec3& o_W, double d) {
  return Vec3((column.x() + row.x()) * d + o_W.x(), (column.y() + row.y()) * d + o_W.y(),
              (column.z() + row.z()) * d + o_W.z());
}
inline Vec3 pixelPoint(const Eigen::Matrix3d& R_WC, const Vec3& o_W, double a, double b, double d) {
  return pixelPoint(pixelColumnTerm(R_WC, a), pixelRowTerm(R_WC, b), o_W, d);
}

}  // namespace real::detail
