#pragma once
// Test reference: minimum snap as a dense equality-constrained least squares, solved through
// its KKT system with Eigen. Deliberately independent of the library's solvers: polynomials of
// any degree in normalised time tau = t / T_i per segment, constraints written row by row.

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <Eigen/Dense>

#include <real/trajectory/min_snap_segment.hpp>

namespace real::test {

struct DenseMinSnap {
  int degree = 7;
  std::vector<double> durations;
  Eigen::VectorXd coefficients;  ///< per axis, per segment, degree + 1 normalised coefficients
  Eigen::MatrixXd null_space;    ///< directions that keep every constraint
  Eigen::MatrixXd constraints;   ///< A: every boundary, waypoint and continuity condition, A x = b
  Eigen::VectorXd values;        ///< b
  double cost = 0.0;

  /// Library segments (one per duration, degree 7) in this parametrisation: coefficient k of
  /// t^k becomes c_k T_i^k (normalised time), zero beyond degree 7. The reference's checks
  /// (constraints, cost, null space) then apply to OUR solution, not to the reference's own.
  Eigen::VectorXd layoutOf(const std::vector<PolynomialSegment<3>>& segments) const {
    const int m = degree + 1;
    const int count = static_cast<int>(durations.size());
    Eigen::VectorXd x = Eigen::VectorXd::Zero(3 * count * m);
    for (int axis = 0; axis < 3; ++axis) {
      for (int i = 0; i < count; ++i) {
        double power = 1.0;
        for (int k = 0; k <= PolynomialSegment<3>::kOrder && k < m; ++k, power *= segments[i].duration()) {
          x((axis * count + i) * m + k) = segments[i].coefficients()(k, axis) * power;
        }
      }
    }
    return x;
  }

  /// Snap cost of any coefficient vector in this parametrisation.
  double costAt(const Eigen::VectorXd& x) const {
    const int m = degree + 1;
    const int segments = static_cast<int>(durations.size());
    double j = 0.0;
    for (int axis = 0; axis < 3; ++axis) {
      for (int i = 0; i < segments; ++i) {
        const Eigen::VectorXd c = x.segment((axis * segments + i) * m, m);
        j += c.dot(unitHessian() * c) / std::pow(durations[i], 7);
      }
    }
    return j;
  }

  /// Integral over tau in [0, 1] of (d^4/dtau^4 sum c_k tau^k)^2, as a quadratic form.
  Eigen::MatrixXd unitHessian() const {
    const int m = degree + 1;
    Eigen::MatrixXd q = Eigen::MatrixXd::Zero(m, m);
    for (int k = 4; k < m; ++k)
      for (int l = 4; l < m; ++l)
        q(k, l) = ff(k, 4) * ff(l, 4) / (k + l - 7);
    return q;
  }
  /// Row of derivative d at tau in {0, 1}, with respect to t (factor T^-d).
  Eigen::RowVectorXd derivativeRow(int d, double tau, double T) const {
    Eigen::RowVectorXd r = Eigen::RowVectorXd::Zero(degree + 1);
    for (int k = d; k <= degree; ++k) r(k) = ff(k, d) * std::pow(tau, k - d) / std::pow(T, d);
    return r;
  }
  static double ff(int n, int d) {
    double f = 1;
    for (int i = 0; i < d; ++i) f *= n - i;
    return f;
  }
};

/// Minimum snap through `points` (size segments + 1) with fixed p, v, a, j at both ends
/// (start / end rows 1..3 give v, a, j; row 0 is ignored in favour of the points), positions
/// fixed at interior points, derivatives 1..`continuity` continuous there.
inline DenseMinSnap denseMultiSegment(const BoundaryState<3>& start, const std::vector<Eigen::Vector3d>& points,
                                      const BoundaryState<3>& end, const std::vector<double>& durations,
                                      int degree, int continuity = 3) {
  DenseMinSnap out;
  out.degree = degree;
  out.durations = durations;
  const int m = degree + 1;
  const int segments = static_cast<int>(durations.size());
  const int per_axis = segments * m;
  const int n = 3 * per_axis;
  std::vector<Eigen::RowVectorXd> rows;
  std::vector<double> rhs;
  auto addRow = [&](int axis, int seg, const Eigen::RowVectorXd& r, int seg2,
                    const Eigen::RowVectorXd& r2, double value) {
    Eigen::RowVectorXd full = Eigen::RowVectorXd::Zero(n);
    full.segment(axis * per_axis + seg * m, m) += r;
    if (seg2 >= 0) full.segment(axis * per_axis + seg2 * m, m) -= r2;
    rows.push_back(full);
    rhs.push_back(value);
  };
  const Eigen::RowVectorXd none;
  for (int axis = 0; axis < 3; ++axis) {
    for (int d = 0; d < 4; ++d) {
      addRow(axis, 0, out.derivativeRow(d, 0.0, durations[0]), -1, none,
             d == 0 ? points[0](axis) : start(d, axis));
      addRow(axis, segments - 1, out.derivativeRow(d, 1.0, durations[segments - 1]), -1, none,
             d == 0 ? points[segments](axis) : end(d, axis));
    }
    for (int i = 0; i + 1 < segments; ++i) {
      addRow(axis, i, out.derivativeRow(0, 1.0, durations[i]), -1, none, points[i + 1](axis));
      addRow(axis, i + 1, out.derivativeRow(0, 0.0, durations[i + 1]), -1, none, points[i + 1](axis));
      for (int d = 1; d <= continuity; ++d) {
        addRow(axis, i, out.derivativeRow(d, 1.0, durations[i]), i + 1,
               out.derivativeRow(d, 0.0, durations[i + 1]), 0.0);
      }
    }
  }
  const int c = static_cast<int>(rows.size());
  Eigen::MatrixXd A(c, n);
  Eigen::VectorXd b(c);
  for (int r = 0; r < c; ++r) {
    A.row(r) = rows[r];
    b(r) = rhs[r];
  }
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  const Eigen::MatrixXd q = out.unitHessian();
  for (int axis = 0; axis < 3; ++axis)
    for (int i = 0; i < segments; ++i)
      H.block(axis * per_axis + i * m, axis * per_axis + i * m, m, m) = q / std::pow(durations[i], 7);
  Eigen::MatrixXd kkt = Eigen::MatrixXd::Zero(n + c, n + c);
  kkt.topLeftCorner(n, n) = 2 * H;
  kkt.topRightCorner(n, c) = A.transpose();
  kkt.bottomLeftCorner(c, n) = A;
  Eigen::VectorXd r = Eigen::VectorXd::Zero(n + c);
  r.tail(c) = b;
  out.coefficients = kkt.partialPivLu().solve(r).head(n);
  out.null_space = A.fullPivLu().kernel();
  out.constraints = A;
  out.values = b;
  out.cost = out.costAt(out.coefficients);
  return out;
}

inline DenseMinSnap denseSingleSegment(const BoundaryState<3>& b0, const BoundaryState<3>& b1, double T,
                                       int degree) {
  return denseMultiSegment(b0, {b0.row(0).transpose(), b1.row(0).transpose()}, b1, {T}, degree);
}

/// How far `x` (a solution in the reference's layout, e.g. layoutOf ours) is from meeting the
/// reference's constraints: max |A x - b| relative to 1 + max |b|.
inline double constraintResidual(const DenseMinSnap& ref, const Eigen::VectorXd& x) {
  return (ref.constraints * x - ref.values).lpNorm<Eigen::Infinity>() /
         (1.0 + ref.values.lpNorm<Eigen::Infinity>());
}

/// The smallest relative cost change (costAt(x + s) - costAt(x)) / costAt(x) over `directions`
/// random null-space directions, each tried with both signs: s = +-step |x| u / |u|, u a
/// Gaussian combination of the null-space basis. Along the null space the cost is the
/// parabola costAt(x) + 2 g.s + s' H s, so at a constrained minimum (g.s = 0) every change is
/// s' H s > 0, while at a feasible point that is not the minimum one of the two signs lowers
/// the cost once |g.s| outweighs s' H s, which a small `step` ensures.
inline double smallestCostRise(const DenseMinSnap& ref, const Eigen::VectorXd& x, std::mt19937& rng,
                               int directions, double step) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  const double base = ref.costAt(x);
  double smallest = std::numeric_limits<double>::infinity();
  for (int k = 0; k < directions; ++k) {
    Eigen::VectorXd weights(ref.null_space.cols());
    for (Eigen::Index i = 0; i < weights.size(); ++i) weights(i) = gauss(rng);
    const Eigen::VectorXd u = ref.null_space * weights;
    const Eigen::VectorXd s = step * x.norm() / u.norm() * u;
    for (double sign : {1.0, -1.0}) smallest = std::min(smallest, (ref.costAt(x + sign * s) - base) / base);
  }
  return smallest;
}

/// Snap cost by 4-point Gauss-Legendre quadrature, exact for the degree-6 integrand s^2.
template <int Dim>
double quadratureSnapCost(const PolynomialSegment<Dim>& seg) {
  const double x[4] = {-0.8611363115940526, -0.3399810435848563, 0.3399810435848563, 0.8611363115940526};
  const double w[4] = {0.3478548451374538, 0.6521451548625461, 0.6521451548625461, 0.3478548451374538};
  const double T = seg.duration();
  double j = 0.0;
  for (int i = 0; i < 4; ++i) j += w[i] * seg.evaluate(0.5 * T * (x[i] + 1), 4).squaredNorm();
  return 0.5 * T * j;
}

}  // namespace real::test
