#pragma once

#include <algorithm>
#include <cmath>

#include <Eigen/Core>

#include "real/trajectory/polynomial.hpp"
#include "real/trajectory/trajectory.hpp"

namespace real::detail {

/// Upper bound on |x^(d)(t)| over [0, T] for derivative order d in [1, 7]. x^(d) is a
/// polynomial of degree n = 7 - d; written in the Bernstein basis of [0, T] it is a convex
/// combination of its n + 1 control vectors at every t, so its norm never exceeds the largest
/// control vector's (much tighter than summing |c_k| T^k, whose terms cancel in a re-solved
/// step). Control vectors from the monomial coefficients beta_m of x^(d)(T u):
/// b_i = sum_{m <= i} C(i, m) / C(n, m) beta_m.
template <int Dim>
double derivativeBound(const PolynomialSegment<Dim>& segment, int order) {
  constexpr int kOrder = PolynomialSegment<Dim>::kOrder;
  using Point = typename PolynomialSegment<Dim>::Point;
  const int degree = kOrder - order;
  const auto& c = segment.coefficients();
  const double T = segment.duration();
  Point beta[kOrder + 1];
  double power = 1.0;  // T^m
  for (int m = 0; m <= degree; ++m, power *= T) {
    beta[m] = PolynomialSegment<Dim>::fallingFactorial(m + order, order) * power * c.row(m + order).transpose();
  }
  const auto binomial = [](int n, int k) {
    double r = 1.0;
    for (int q = 1; q <= k; ++q) r = r * (n - k + q) / q;
    return r;
  };
  double bound = 0.0;
  for (int i = 0; i <= degree; ++i) {
    Point b = Point::Zero();
    for (int m = 0; m <= i; ++m) b += binomial(i, m) / binomial(degree, m) * beta[m];
    bound = std::max(bound, b.norm());
  }
  return bound;
}

/// [-] Upper bound on |x^(d)(t)| over [0, T] for d in [1, 5] from n + 1 uniform instants
/// t_k = k dt, dt = T / n: max_k |x^(d)(t_k)| + B dt^2 / 8, B = derivativeBound(segment, d + 2)
/// (see speedBound for why it is rigorous).
template <int Dim>
double sampledDerivativeBound(const PolynomialSegment<Dim>& segment, int order, int n) {
  constexpr int kOrder = PolynomialSegment<Dim>::kOrder;
  using Point = typename PolynomialSegment<Dim>::Point;
  const auto& c = segment.coefficients();
  const double dt = segment.duration() / n;
  double peak = 0.0;
  for (int k = 0; k <= n; ++k) {
    const double t = dt * k;
    Point x = Point::Zero();  // Horner on x^(d) (evaluate() builds an error message per call)
    for (int m = kOrder; m >= order; --m) {
      x = x * t + PolynomialSegment<Dim>::fallingFactorial(m, order) * c.row(m).transpose();
    }
    peak = std::max(peak, x.norm());
  }
  return peak + derivativeBound(segment, order + 2) * dt * dt / 8.0;
}

/// [m/s] Upper bound on the speed |x'(t)| over [0, T] from n + 1 uniform instants t_k = k dt,
/// dt = T / n: max_k |x'(t_k)| + J dt^2 / 8, J = derivativeBound(segment, 3). Between two
/// instants x' stays within (t - t_k)(t_k+1 - t) / 2 J <= J dt^2 / 8 of its chord (the
/// linear-interpolation error bound, valid for vector functions), and the chord's norm is at
/// most the larger end's (the norm is convex). Rigorous for any n >= 1; a larger n only makes
/// it tighter (the slack falls like 1 / n^2).
template <int Dim>
double speedBound(const PolynomialSegment<Dim>& segment, int n) {
  return sampledDerivativeBound(segment, 1, n);
}

/// [-] Uniform intervals of speedBound where the library bounds what it flies (Peacock first
/// steps, graph flights). Its slack J dt^2 / 8 (J the Bernstein jerk bound) is part of the
/// bound, so a coarse grid can only slow a flight a little more than needed: at 64 intervals
/// the bound exceeds a 4001-instant dense maximum by at most 7.2e-3 m/s (0.5 % of the default
/// v_max) over the Peacock start states of tests/trajectory/test_peacock_speed.cpp, the most at
/// re-solves from mid-step, whose jerk is largest; for graph flights see
/// tests/planning/test_graph_flight.cpp.
constexpr int kSpeedBoundIntervals = 64;

/// [m/s] Upper bound on the speed of a whole trajectory: the largest speedBound of its pieces'
/// positions, each over n intervals (0 for an empty trajectory). Rigorous, like speedBound.
inline double speedBound(const Trajectory& trajectory, int n = kSpeedBoundIntervals) {
  double bound = 0.0;
  for (const TrajectoryPiece& piece : trajectory.pieces()) bound = std::max(bound, speedBound(piece.position_W, n));
  return bound;
}

/// [m/s^2] Upper bound on the acceleration |x''(t)| over [0, T], the same construction as
/// speedBound one order up: max_k |x''(t_k)| + S dt^2 / 8, S = derivativeBound(segment, 4).
template <int Dim>
double accelerationBound(const PolynomialSegment<Dim>& segment, int n) {
  return sampledDerivativeBound(segment, 2, n);
}

/// [m/s^2] Upper bound on the acceleration of a whole trajectory (0 for an empty one).
inline double accelerationBound(const Trajectory& trajectory, int n = kSpeedBoundIntervals) {
  double bound = 0.0;
  for (const TrajectoryPiece& piece : trajectory.pieces()) {
    bound = std::max(bound, accelerationBound(piece.position_W, n));
  }
  return bound;
}

}  // namespace real::detail
