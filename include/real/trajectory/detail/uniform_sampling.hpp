#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Core>

#include "real/trajectory/polynomial.hpp"

namespace real::detail {

/// Powers [t_m^k] (row k, column m) of the n + 1 uniform instants t_m = m T / n.
using SampleBasis = Eigen::Matrix<double, 8, Eigen::Dynamic>;

inline SampleBasis sampleBasis(double T, int n) {
  SampleBasis basis(8, n + 1);
  for (int m = 0; m <= n; ++m) {
    const double t = T * m / n;
    double power = 1.0;
    for (int k = 0; k < 8; ++k, power *= t) basis(k, m) = power;
  }
  return basis;
}

/// The points of one segment at the instants of `basis` (one small product).
inline Eigen::Matrix3Xd samplesAt(const PolynomialSegment<3>& segment, const SampleBasis& basis) {
  return segment.coefficients().transpose().lazyProduct(basis);
}

/// Upper bound on max |a(t)| over [0, T]: the Taylor expansion of a (a polynomial of degree 5)
/// about T / 2 is exact, so |a(t)| <= sum_m |a^(m)(T/2)| (T/2)^m / m!.
inline double accelerationBound(const PolynomialSegment<3>& segment) {
  const double h = 0.5 * segment.duration();
  double bound = 0.0, factor = 1.0;
  for (int m = 0; m <= 5; ++m) {
    bound += segment.evaluate(h, m + 2).norm() * factor;
    factor *= h / (m + 1);
  }
  return bound;
}

/// [-] sampleUniform's default ceiling on the intervals per segment: 1e5, 10 km of arc at the
/// default 0.1 m spacing (no step or flight the library plans comes near it).
constexpr int kMaxSampleIntervals = 100000;

/// Chooses a common number n of uniform time intervals (each segment over its own duration)
/// so that the ARC LENGTH between consecutive points (n + 1 per segment, both ends included) is
/// <= `spacing`; returns the largest such bound. On an interval of length dt the speed obeys
/// |v| <= |v_k| + A tau and |v| <= |v_k+1| + A (dt - tau) (A bounds |a|), so the arc is at most
/// dt (|v_k| + |v_k+1|) / 2 + A dt^2 / 2: a rigorous bound, never below the chord. A coarse pass
/// at 16 intervals predicts n from its largest chord (chords shrink like 1/n); n then grows
/// until the bound holds, without a limit on the rounds: it grows by at least one per round,
/// and the bound falls to 0 as n grows. Only `max_intervals` stops it: the result then exceeds
/// `spacing` (it is still the rigorous bound of the samples at n = max_intervals), and a
/// caller that needs `spacing` must refuse it. When `out` is given, the points go there in
/// consecutive column blocks, one per segment. `basis_out` (the instants' powers) requires
/// every segment to share one duration.
inline double sampleUniform(const std::vector<PolynomialSegment<3>>& segments, double spacing,
                            Eigen::Matrix3Xd* out, int& n, SampleBasis* basis_out = nullptr,
                            int max_intervals = kMaxSampleIntervals) {
  n = std::min(16, max_intervals);
  bool coarse = true;
  if (basis_out) {
    for (const auto& segment : segments) {
      require(segment.duration() == segments.front().duration(),
              "sampleUniform basis_out needs segments of one duration");
    }
  }
  Eigen::Matrix3Xd velocity;
  std::vector<Eigen::Matrix<double, 8, 3>> velocity_coefficients(segments.size());
  std::vector<double> accel_bound(segments.size());
  for (std::size_t s = 0; s < segments.size(); ++s) {
    auto& vc = velocity_coefficients[s];  // coefficients of v(t), degree 6 (row 7 zero)
    vc.setZero();
    for (int k = 1; k < 8; ++k) vc.row(k - 1) = k * segments[s].coefficients().row(k);
    accel_bound[s] = accelerationBound(segments[s]);
  }
  // The next n from a wanted (real, possibly huge or NaN) count: at least 1, at most the ceiling.
  const auto nextCount = [max_intervals](double wanted) {
    return wanted < max_intervals ? std::max(1, static_cast<int>(std::ceil(wanted))) : max_intervals;
  };
  for (;;) {
    SampleBasis basis;
    double basis_duration = -1.0;  // the duration `basis` was built for
    const Eigen::Index cols = n + 1;
    const bool store = out != nullptr && !coarse;
    if (store) out->resize(3, static_cast<Eigen::Index>(segments.size()) * cols);
    double gap = 0.0, linear = 0.0, quadratic = 0.0;
    for (std::size_t s = 0; s < segments.size(); ++s) {
      const double T = segments[s].duration(), dt = T / n;
      if (T != basis_duration) {
        basis = sampleBasis(T, n);
        basis_duration = T;
      }
      // Positions only where they are kept: the bound needs the speeds alone.
      if (store) {
        out->middleCols(static_cast<Eigen::Index>(s) * cols, cols).noalias() =
            segments[s].coefficients().transpose().lazyProduct(basis);
      }
      velocity.noalias() = velocity_coefficients[s].transpose().lazyProduct(basis);
      const Eigen::RowVectorXd speed = velocity.colwise().norm();
      const double lin = 0.5 * dt * (speed.head(n) + speed.tail(n)).maxCoeff();
      const double quad = 0.5 * accel_bound[s] * dt * dt;
      gap = std::max(gap, lin + quad);
      linear = std::max(linear, lin);
      quadratic = std::max(quadratic, quad);
    }
    if (!coarse && (gap <= spacing || n >= max_intervals)) {
      if (basis_out) *basis_out = basis;
      return gap;
    }
    if (coarse) {
      // Scaling the step by x = n / n_new scales the bound like linear x + quadratic x^2:
      // take the x that meets `spacing` (with 2 % headroom).
      const double target = spacing / 1.02;
      const double x = quadratic > 0.0 ? (-linear + std::sqrt(linear * linear + 4.0 * quadratic * target)) /
                                             (2.0 * quadratic)
                                       : (linear > 0.0 ? target / linear : 1.0);
      n = nextCount(n / x);
    } else {
      n = nextCount(std::max(n + 1.0, n * 1.02 * gap / spacing));
    }
    coarse = false;
  }
}

}  // namespace real::detail
