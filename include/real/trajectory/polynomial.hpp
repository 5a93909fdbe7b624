#pragma once

#include <string>

#include <Eigen/Core>

#include "real/core/error.hpp"

namespace real {

/// A polynomial of order 7 in local time t in [0, T], for `Dim` axes at once: the shape of a
/// minimum-snap trajectory piece (eq. 3 with n = 4 gives a 7th-order Euler-Lagrange solution).
///
///   x(t) = sum_{k=0..7} c_k t^k,   c_k in R^Dim (row k of coefficients()).
///
/// Written once for any axis count: Dim = 3 for position, Dim = 1 for yaw.
template <int Dim>
class PolynomialSegment {
 public:
  static constexpr int kOrder = 7;
  static constexpr int kCoefficients = kOrder + 1;
  using Point = Eigen::Matrix<double, Dim, 1>;
  /// Row k holds the coefficient of t^k for every axis.
  using Coefficients = Eigen::Matrix<double, kCoefficients, Dim>;
  using Rotation = Eigen::Matrix<double, Dim, Dim>;

  /// A constant zero polynomial of duration 0 (an empty placeholder).
  PolynomialSegment() : coefficients_(Coefficients::Zero()), duration_(0.0) {}

  /// Throws real::Error when a coefficient is not finite or `duration` is not > 0.
  PolynomialSegment(const Coefficients& coefficients, double duration)
      : coefficients_(coefficients), duration_(duration) {
    detail::requireFinite(coefficients, "PolynomialSegment coefficients");
    detail::requirePositive(duration, "PolynomialSegment duration");
  }

  /// A constant polynomial equal to `value` on [0, duration].
  static PolynomialSegment constant(const Point& value, double duration) {
    Coefficients c = Coefficients::Zero();
    c.row(0) = value.transpose();
    return PolynomialSegment(c, duration);
  }

  /// [s] length of the interval on which the polynomial is meant to be used.
  double duration() const { return duration_; }
  const Coefficients& coefficients() const { return coefficients_; }

  /// The `derivative`-th time derivative (0 = value, ..., 4 = snap, up to 7) at local time t.
  /// t is not clamped: outside [0, T] this is the polynomial's extrapolation.
  Point evaluate(double t, int derivative = 0) const {
    // The message is built only on failure: evaluate() is on every hot path (sampling,
    // bounds, validation), and building it per call was a heap allocation each time.
    if (derivative < 0 || derivative > kOrder) {
      throw Error("PolynomialSegment derivative must be in [0, 7], got " + std::to_string(derivative));
    }
    // Horner on the differentiated coefficients d_k = c_k k! / (k - derivative)!.
    Point value = Point::Zero();
    for (int k = kOrder; k >= derivative; --k) {
      value = value * t + fallingFactorial(k, derivative) * coefficients_.row(k).transpose();
    }
    return value;
  }

  /// Snap cost J = integral over [0, T] of |x''''(t)|^2 dt, summed over axes (eq. 2).
  double snapCost() const {
    double cost = 0.0;
    for (int k = 4; k <= kOrder; ++k) {
      for (int l = 4; l <= kOrder; ++l) {
        const int p = k + l - 7;  // exponent of the integrated product, >= 1
        const double q = fallingFactorial(k, 4) * fallingFactorial(l, 4) *
                         powInt(duration_, p) / static_cast<double>(p);
        cost += q * coefficients_.row(k).dot(coefficients_.row(l));
      }
    }
    return cost;
  }

  /// The same curve on the sub-interval [t_begin, t_end] of local time, re-parametrised to
  /// start at 0 (Taylor shift: new c_k = x^(k)(t_begin) / k!). Requires t_begin < t_end.
  PolynomialSegment restricted(double t_begin, double t_end) const {
    // The message is built only on failure (limitHeadingRate splits every long piece).
    if (!(t_begin < t_end)) {
      throw Error("PolynomialSegment::restricted needs t_begin < t_end, got " + detail::toString(t_begin) +
                  " and " + detail::toString(t_end));
    }
    Coefficients c;
    for (int k = 0; k <= kOrder; ++k) {
      c.row(k) = evaluate(t_begin, k).transpose() / fallingFactorial(k, k);
    }
    return PolynomialSegment(c, t_end - t_begin);
  }

  /// The image under the rigid (or any affine) map x -> R x + t. Minimum-snap optimality is
  /// preserved by linear maps, so this is how a body-frame bank is placed in the world.
  PolynomialSegment transformed(const Rotation& R, const Point& t) const {
    Coefficients c = coefficients_ * R.transpose();
    c.row(0) += t.transpose();
    PolynomialSegment out;
    out.coefficients_ = c;
    out.duration_ = duration_;
    return out;
  }

  /// n! / (n - d)!, the factor that differentiating t^n d times brings down.
  static constexpr double fallingFactorial(int n, int d) {
    double f = 1.0;
    for (int i = 0; i < d; ++i) f *= static_cast<double>(n - i);
    return f;
  }

 private:
  static double powInt(double x, int n) {
    double r = 1.0;
    for (int i = 0; i < n; ++i) r *= x;
    return r;
  }

  Coefficients coefficients_;
  double duration_;
};

}  // namespace real
