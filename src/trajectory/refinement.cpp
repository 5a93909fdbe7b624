#include "real/trajectory/refinement.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Cholesky>

#include "real/trajectory/min_snap_segment.hpp"

namespace real {

namespace {

/// [-] the most samples one segment may need (at sample_spacing) before it is refused unsampled:
/// 10 km of arc at the default 0.1 m. A segment that long is never flown, and sampling it
/// rigorously allocated without bound: at v_max 0.75 m/s one refinement from a fast, hard-braking
/// state asked for more than 24 GB and the run was killed (small_maze seed 2).
constexpr double kMaxSamplesPerSegment = 1e5;

/// [m] upper bound on a segment's arc length, T max |v|: the Taylor expansion of v (degree 6)
/// about T / 2 is exact, so |v(t)| <= sum_m |v^(m)(T/2)| (T/2)^m / m! (as
/// detail::accelerationBound does for a). Bounding by the coefficients in t instead
/// (sum_k k |c_k| T^(k-1)) was far too loose on long ordinary segments and refused some.
double arcLengthBound(const PolynomialSegment<3>& segment) {
  const double h = 0.5 * segment.duration();
  double speed = 0.0, factor = 1.0;
  for (int m = 0; m <= 6; ++m) {
    speed += segment.evaluate(h, m + 1).norm() * factor;
    factor *= h / (m + 1);
  }
  return segment.duration() * speed;
}

/// Snap cost in boundary space for T = 1: H1 = M1^-T Q1 M1^-1, with Q1 the coefficient-space
/// Hessian of the integral of the squared 4th derivative over [0, 1].
const Eigen::Matrix<double, 8, 8>& unitBoundaryHessian() {
  static const Eigen::Matrix<double, 8, 8> h = [] {
    Eigen::Matrix<double, 8, 8> q = Eigen::Matrix<double, 8, 8>::Zero();
    for (int k = 4; k < 8; ++k) {
      for (int l = 4; l < 8; ++l) {
        q(k, l) = PolynomialSegment<1>::fallingFactorial(k, 4) * PolynomialSegment<1>::fallingFactorial(l, 4) /
                  static_cast<double>(k + l - 7);
      }
    }
    const auto& inv = detail::unitBoundaryInverse();
    Eigen::Matrix<double, 8, 8> out = inv.transpose() * q * inv;
    return Eigen::Matrix<double, 8, 8>(0.5 * (out + out.transpose()));
  }();
  return h;
}

/// H(T)_{mn} = T^(d_m + d_n - 7) H1_{mn}: the cost of a segment of duration T as a quadratic
/// form in its boundary vector [p0 v0 a0 j0 p1 v1 a1 j1].
Eigen::Matrix<double, 8, 8> boundaryHessian(double T) {
  double pow_d[4] = {1.0, T, T * T, T * T * T};
  const double scale = 1.0 / (pow_d[3] * pow_d[3] * T);  // T^-7
  Eigen::Matrix<double, 8, 8> h;
  const auto& unit = unitBoundaryHessian();
  for (int m = 0; m < 8; ++m)
    for (int n = 0; n < 8; ++n) h(m, n) = unit(m, n) * scale * pow_d[m % 4] * pow_d[n % 4];
  return h;
}

}  // namespace

std::vector<PolynomialSegment<3>> solveMinimumSnap(const BoundaryState<3>& start, const std::vector<Vec3>& points_W,
                                                   const BoundaryState<3>& end, const std::vector<double>& durations) {
  const std::size_t M = durations.size();
  detail::require(M >= 1, "solveMinimumSnap durations is empty");
  detail::require(points_W.size() == M + 1, "solveMinimumSnap needs durations.size() + 1 = " +
                                                std::to_string(M + 1) + " points_W, got " +
                                                std::to_string(points_W.size()));
  detail::requireFinite(start, "solveMinimumSnap start");
  detail::requireFinite(end, "solveMinimumSnap end");
  for (std::size_t i = 0; i < M; ++i) {
    detail::requirePositive(durations[i], "solveMinimumSnap durations[" + std::to_string(i) + "]");
  }
  for (std::size_t i = 0; i <= M; ++i) {
    detail::requireFinite(points_W[i], "solveMinimumSnap points_W[" + std::to_string(i) + "]");
  }
  using Mat3 = Eigen::Matrix3d;
  // z_k = (v, a, j) at point k (rows), one column per axis; z_0 and z_M are fixed.
  std::vector<Mat3> z(M + 1, Mat3::Zero());
  z[0] = start.bottomRows<3>();
  z[M] = end.bottomRows<3>();
  if (M > 1) {
    std::vector<Eigen::Matrix<double, 8, 8>> H(M);
    for (std::size_t i = 0; i < M; ++i) H[i] = boundaryHessian(durations[i]);
    // Stationarity in z_k (k = 1 .. M-1): D_k z_k + U_{k-1}^T z_{k-1} + U_k z_{k+1} = R_k.
    std::vector<Mat3> D(M), U(M), R(M);
    for (std::size_t k = 1; k < M; ++k) {
      const auto& Hp = H[k - 1];  // segment ending at point k (z_k in rows 5..7)
      const auto& Hn = H[k];      // segment starting at point k (z_k in rows 1..3)
      D[k] = Hp.block<3, 3>(5, 5) + Hn.block<3, 3>(1, 1);
      U[k] = Hn.block<3, 3>(1, 5);
      R[k] = -(Hp.block<3, 1>(5, 0) * points_W[k - 1].transpose() + Hp.block<3, 1>(5, 4) * points_W[k].transpose() +
               Hn.block<3, 1>(1, 0) * points_W[k].transpose() + Hn.block<3, 1>(1, 4) * points_W[k + 1].transpose());
      if (k == 1) R[k] -= Hp.block<3, 3>(5, 1) * z[0];
      if (k == M - 1) R[k] -= Hn.block<3, 3>(1, 5) * z[M];
    }
    // Block Thomas elimination; the system is symmetric positive definite (a strictly convex
    // cost in the free derivatives), so every pivot block D_k is SPD and LLT needs no pivoting.
    std::vector<Eigen::LLT<Mat3>> llt(M);
    llt[1].compute(D[1]);
    for (std::size_t k = 2; k < M; ++k) {
      const Mat3 W = llt[k - 1].solve(U[k - 1]).transpose();  // U_{k-1}^T D_{k-1}^-1
      D[k] -= W * U[k - 1];
      R[k] -= W * R[k - 1];
      llt[k].compute(D[k]);
    }
    z[M - 1] = llt[M - 1].solve(R[M - 1]);
    for (std::size_t k = M - 2; k >= 1; --k) z[k] = llt[k].solve(R[k] - U[k] * z[k + 1]);
  }
  std::vector<PolynomialSegment<3>> segments;
  segments.reserve(M);
  for (std::size_t i = 0; i < M; ++i) {
    BoundaryState<3> b0, b1;
    b0 << points_W[i].transpose(), z[i];
    b1 << points_W[i + 1].transpose(), z[i + 1];
    segments.push_back(MinSnapBoundaryInverse(durations[i]).solve<3>(b0, b1));
  }
  return segments;
}

void RefinementOptions::validate() const {
  detail::requirePositive(v_max, "RefinementOptions.v_max");
  detail::requirePositive(sample_spacing, "RefinementOptions.sample_spacing");
  if (!(sample_spacing <= 0.3)) {  // as PeacockOptions: no voxel of Table I may fit between samples
    throw Error("RefinementOptions.sample_spacing must be <= 0.3 (the 0.3 m voxel edge of Table I), got " +
                detail::toString(sample_spacing));
  }
  if (max_repair_iterations < 0) {
    throw Error("RefinementOptions.max_repair_iterations must be >= 0, got " +
                std::to_string(max_repair_iterations));
  }
}

namespace {

std::vector<double> refinementDurations(const std::vector<Vec3>& points, double start_speed, double end_speed,
                                        const RefinementOptions& o) {
  const std::size_t M = points.size() - 1;
  std::vector<double> T(M);
  for (std::size_t i = 0; i < M; ++i) {
    T[i] = (points[i + 1] - points[i]).norm() / o.v_max;  // eq. 10
    if (!o.ease_ends) continue;
    const double s0 = i == 0 ? std::min(start_speed, o.v_max) : o.v_max;
    const double s1 = i + 1 == M ? std::min(end_speed, o.v_max) : o.v_max;
    const double factor = s0 + s1 > 0.0 ? std::min(2.0 * o.v_max / (s0 + s1), kRestToRestPeakRatio) : kRestToRestPeakRatio;
    T[i] *= factor;
  }
  return T;
}

/// Tests points a + (b - a) k / n, k = 0 .. n, with n = ceil(|b - a| / spacing).
bool edgeClear(const Vec3& a, const Vec3& b, double spacing, const PointPredicate& is_clear) {
  const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / spacing)));
  for (int k = 0; k <= n; ++k) {
    if (!is_clear(a + (b - a) * (static_cast<double>(k) / n))) return false;
  }
  return true;
}

}  // namespace

RefinementResult refineTrajectory(const FlatState& start, const std::vector<Vec3>& waypoints_W,
                                  const std::optional<Vec3>& end_velocity_W, const PointPredicate& is_clear,
                                  const RefinementOptions& options) {
  options.validate();
  start.validate("refineTrajectory start");
  detail::require(!waypoints_W.empty(), "refineTrajectory waypoints_W is empty");
  for (std::size_t i = 0; i < waypoints_W.size(); ++i) {
    detail::requireFinite(waypoints_W[i], "refineTrajectory waypoints_W[" + std::to_string(i) + "]");
  }
  if (end_velocity_W) detail::requireFinite(*end_velocity_W, "refineTrajectory end_velocity_W");
  detail::require(static_cast<bool>(is_clear), "refineTrajectory is_clear is empty");

  RefinementResult result;
  std::vector<Vec3> points{start.p_W};
  for (const Vec3& w : waypoints_W) {
    // Drop repeated points, and any within 1 mm (the clearance margin of clearanceRadius) of
    // the previous one: a segment over such a leg lasts microseconds, and its ill-conditioned
    // coefficients made the uniform sampler take millions of samples.
    if ((w - points.back()).norm() > 1e-3) points.push_back(w);
  }
  if (points.size() == 1) {
    result.status = RefinementStatus::AlreadyThere;
    result.waypoints_W = points;
    return result;
  }
  for (std::size_t i = 0; i + 1 < points.size(); ++i) {
    if (!edgeClear(points[i], points[i + 1], options.sample_spacing, is_clear)) {
      result.status = RefinementStatus::PathBlocked;
      result.waypoints_W = points;
      return result;
    }
  }
  const Vec3 v_end = end_velocity_W.value_or(Vec3::Zero());
  BoundaryState<3> b0, b1 = BoundaryState<3>::Zero();
  b0 << start.p_W.transpose(), start.v_W.transpose(), start.a_W.transpose(), start.j_W.transpose();
  b1.row(1) = v_end.transpose();
  for (int iteration = 0;; ++iteration) {
    b1.row(0) = points.back().transpose();
    const std::vector<double> durations = refinementDurations(points, start.v_W.norm(), v_end.norm(), options);
    const std::vector<PolynomialSegment<3>> segments = solveMinimumSnap(b0, points, b1, durations);
    PathSamples samples;
    std::vector<bool> violates(segments.size(), false);
    for (std::size_t i = 0; i < segments.size(); ++i) {
      if (!(arcLengthBound(segments[i]) <= kMaxSamplesPerSegment * options.sample_spacing)) {
        violates[i] = true;  // not sampled, never handed out: repaired or the refinement fails
        continue;
      }
      const std::size_t first = samples.points_W.size();
      const double gap = detail::appendSegmentSamples(segments[i], options.sample_spacing, i == 0, samples.points_W);
      samples.max_gap = std::max(samples.max_gap, gap);
      // The sampler meets sample_spacing unless it hit its ceiling (detail::kMaxSampleIntervals):
      // such a segment is refused like an unsampled one, so an Ok result always has
      // max_gap <= sample_spacing, the spacing callers size their predicate from.
      violates[i] = !(gap <= options.sample_spacing);
      for (std::size_t k = first; k < samples.points_W.size() && !violates[i]; ++k) {
        violates[i] = !is_clear(samples.points_W[k]);
      }
    }
    result.waypoints_W = points;
    result.durations = durations;
    result.repair_iterations = iteration;
    if (std::none_of(violates.begin(), violates.end(), [](bool v) { return v; })) {
      Trajectory traj(start.time);
      for (const auto& seg : segments) traj.append(seg, YawPlan::followVelocity(start.yaw));
      result.status = RefinementStatus::Found;
      result.trajectory = std::move(traj);
      result.samples = std::move(samples);
      return result;
    }
    if (iteration == options.max_repair_iterations) {
      result.status = RefinementStatus::RepairFailed;
      return result;
    }
    // Repair: the midpoint of each violating segment's straight edge becomes a waypoint.
    std::vector<Vec3> repaired{points.front()};
    for (std::size_t i = 0; i < segments.size(); ++i) {
      if (violates[i]) repaired.push_back(0.5 * (points[i] + points[i + 1]));
      repaired.push_back(points[i + 1]);
    }
    points = std::move(repaired);
  }
}

}  // namespace real
