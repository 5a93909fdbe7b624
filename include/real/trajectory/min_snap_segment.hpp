#pragma once

#include <algorithm>
#include <cmath>

#include <Eigen/Core>
#include <Eigen/LU>

#include "real/core/error.hpp"
#include "real/trajectory/polynomial.hpp"

namespace real {

/// Position, velocity, acceleration and jerk at one end of a segment, one column per axis
/// (rows: 0 = p, 1 = v, 2 = a, 3 = j).
template <int Dim>
using BoundaryState = Eigen::Matrix<double, 4, Dim>;

namespace detail {

/// Exponent of T carried by boundary row r of [p0 v0 a0 j0 p1 v1 a1 j1]: the derivative order.
constexpr int boundaryOrder(int r) { return r % 4; }

/// The boundary matrix for T = 1: row r is derivative boundaryOrder(r) of [1 t ... t^7] at
/// t = 0 (r < 4) or t = 1 (r >= 4).
inline Eigen::Matrix<double, 8, 8> unitBoundaryMatrix() {
  Eigen::Matrix<double, 8, 8> M = Eigen::Matrix<double, 8, 8>::Zero();
  for (int r = 0; r < 8; ++r) {
    const int d = boundaryOrder(r);
    for (int k = d; k < 8; ++k) {
      if (r < 4 && k != d) continue;  // at t = 0 only t^d survives d derivatives
      M(r, k) = PolynomialSegment<1>::fallingFactorial(k, d);
    }
  }
  return M;
}

/// Inverse of the unit boundary matrix, computed once (LU with full pivoting; the matrix is
/// exact in doubles and well conditioned, cond ~ 1e4).
inline const Eigen::Matrix<double, 8, 8>& unitBoundaryInverse() {
  static const Eigen::Matrix<double, 8, 8> inv = unitBoundaryMatrix().fullPivLu().inverse();
  return inv;
}

}  // namespace detail

/// The closed-form minimum-snap solve for one duration T (eq. 2-3): the coefficients of the
/// 7th-order polynomial meeting p, v, a, j at both ends are c = M(T)^-1 [b0; b1]. M(T) depends
/// only on T, so one instance serves every segment of that duration and every axis.
///
/// M(T)^-1 is not inverted per T: with tau = t / T, coefficient k scales by T^-k and a boundary
/// derivative of order d by T^d, so M(T)^-1 = diag(T^-k) M(1)^-1 diag(T^d).
class MinSnapBoundaryInverse {
 public:
  /// Throws real::Error unless T > 0 and finite.
  explicit MinSnapBoundaryInverse(double T) : duration_(T) {
    detail::requirePositive(T, "MinSnapBoundaryInverse duration");
    const auto& unit = detail::unitBoundaryInverse();
    double coeff_scale = 1.0;  // T^-k
    for (int k = 0; k < 8; ++k) {
      for (int r = 0; r < 8; ++r) {
        double s = coeff_scale;
        for (int d = 0; d < detail::boundaryOrder(r); ++d) s *= T;
        inverse_(k, r) = unit(k, r) * s;
      }
      coeff_scale /= T;
    }
  }

  double duration() const { return duration_; }
  /// M(T)^-1: maps [p0 v0 a0 j0 p1 v1 a1 j1] (per axis) to the 8 coefficients.
  const Eigen::Matrix<double, 8, 8>& matrix() const { return inverse_; }

  /// The minimum-snap segment from `start` to `end` over this duration. Inputs must be finite
  /// (checked by PolynomialSegment's constructor on the result).
  ///
  /// Solved for the displacement from the start position, then shifted back (exact: the
  /// constant polynomial p0 has coefficients (p0, 0, ..., 0)). The higher coefficients of a short
  /// segment are differences of entries scaled by T^-k; taken of absolute positions they lost
  /// the digits of the position itself: a 1.7 mm, 2.5 ms rest-to-rest leg 25 m from the origin
  /// ended with a jerk of 7e-4 m/s^3 instead of 0, which Trajectory::append refused.
  template <int Dim>
  PolynomialSegment<Dim> solve(const BoundaryState<Dim>& start, const BoundaryState<Dim>& end) const {
    Eigen::Matrix<double, 8, Dim> b;
    b.template topRows<4>() = start;
    b.template bottomRows<4>() = end;
    const Eigen::Matrix<double, 1, Dim> p0 = start.row(0);
    b.row(0) -= p0;
    b.row(4) -= p0;
    Eigen::Matrix<double, 8, Dim> c = inverse_ * b;
    c.row(0) += p0;
    return PolynomialSegment<Dim>(c, duration_);
  }

 private:
  double duration_;
  Eigen::Matrix<double, 8, 8> inverse_;
};

/// The minimum-snap segment (eq. 2-3) from `start` to `end` over `duration` [s]. Throws
/// real::Error naming the field when an input is not finite or the duration is not > 0.
template <int Dim>
PolynomialSegment<Dim> minSnapSegment(const BoundaryState<Dim>& start, const BoundaryState<Dim>& end,
                                      double duration) {
  detail::requireFinite(start, "minSnapSegment start");
  detail::requireFinite(end, "minSnapSegment end");
  detail::requirePositive(duration, "minSnapSegment duration");
  return MinSnapBoundaryInverse(duration).solve<Dim>(start, end);
}

/// [-] Peak over mean speed of a rest-to-rest minimum-snap segment (zero velocity,
/// acceleration and jerk at both ends): its speed profile 140 s^3 (1 - s)^3 peaks at s = 1/2.
inline constexpr double kRestToRestPeakRatio = 35.0 / 16.0;

/// [s] The duration of a rest-to-rest minimum-snap segment over `distance` (metres, or radians
/// for a yaw turn) whose rate peaks at exactly `peak_rate`.
inline double restToRestDuration(double distance, double peak_rate) {
  return kRestToRestPeakRatio * distance / peak_rate;
}

/// [-] Peak acceleration of a rest-to-rest minimum-snap segment over `distance` d in `duration`
/// T, in units of d / T^2: 420 s^2 (1 - s)^2 (1 - 2 s) peaks at s = 1/2 -+ 1/sqrt(20), where
/// it is 84 / (5 sqrt 5).
inline constexpr double kRestToRestPeakAccelerationRatio = 7.5131884037922985;

/// [s] The duration of a rest-to-rest minimum-snap segment over `distance` whose rate peaks
/// at no more than `peak_rate` and whose second derivative at no more than `peak_acceleration`.
/// The rate alone leaves a short segment fast to reverse: 6 cm at a 1.5 m/s peak take 88 ms
/// and peak at 58 m/s^2.
inline double restToRestDuration(double distance, double peak_rate, double peak_acceleration) {
  return std::max(restToRestDuration(distance, peak_rate),
                  std::sqrt(kRestToRestPeakAccelerationRatio * distance / peak_acceleration));
}

/// The rest-to-rest minimum-snap segment from a to b over `duration` [s]. It stays on the
/// straight segment between them (every derivative is parallel to b - a), so it is exactly as
/// clear as that segment.
template <int Dim>
PolynomialSegment<Dim> restToRestSegment(const Eigen::Matrix<double, Dim, 1>& a,
                                         const Eigen::Matrix<double, Dim, 1>& b, double duration) {
  BoundaryState<Dim> from = BoundaryState<Dim>::Zero(), to = BoundaryState<Dim>::Zero();
  from.row(0) = a.transpose();
  to.row(0) = b.transpose();
  return minSnapSegment<Dim>(from, to, duration);
}

}  // namespace real
