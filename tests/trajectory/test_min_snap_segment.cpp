#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <random>

#include <Eigen/Dense>

#include <real/trajectory/min_snap_segment.hpp>

#include "dense_min_snap.hpp"

using real::BoundaryState;

namespace {

BoundaryState<3> randomBoundary(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  BoundaryState<3> b;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 3; ++c) b(r, c) = u(rng);
  return b;
}

struct Problem {
  BoundaryState<3> b0, b1;
  double T;
  real::PolynomialSegment<3> seg;
};

// A random boundary-value problem with duration in [t_min, t_max] and our segment for it.
Problem randomProblem(std::mt19937& rng, double t_min, double t_max) {
  Problem p;
  p.b0 = randomBoundary(rng);
  p.b1 = randomBoundary(rng);
  p.T = std::uniform_real_distribution<double>(t_min, t_max)(rng);
  p.seg = real::minSnapSegment<3>(p.b0, p.b1, p.T);
  return p;
}

}  // namespace

TEST_CASE("Minimum-snap segment meets its boundary conditions and its derivatives match finite differences",
          "[traj][minsnap]") {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 200; ++trial) {
    const auto [b0, b1, T, seg] = randomProblem(rng, 0.2, 5.0);
    REQUIRE(seg.duration() == T);
    for (int d = 0; d < 4; ++d) {
      // 1e-9 relative: the solve and Horner evaluation lose a few digits to cancellation of
      // terms of size |b| T^k / T^k; observed errors are ~1e-13.
      CHECK((seg.evaluate(0.0, d) - b0.row(d).transpose()).norm() <= 1e-9 * (1 + b0.row(d).norm()));
      CHECK((seg.evaluate(T, d) - b1.row(d).transpose()).norm() <= 1e-9 * (1 + b1.row(d).norm()));
    }
    // Central differences of derivative d-1 against derivative d, d = 1..4, at interior
    // instants, with h = 1e-4 T: the truncation error h^2/6 |x^(d+2)| is ~1e-8 |x^(d)| (each
    // derivative scales by 1/T) and rounding eps |x^(d-1)| / h ~ 1e-12 / T, so 1e-5 relative
    // is a safe bound.
    const double h = 1e-4 * T;
    for (double s : {0.13, 0.5, 0.91}) {
      const double t = s * T;
      for (int d = 1; d <= 4; ++d) {
        const Eigen::Vector3d fd = (seg.evaluate(t + h, d - 1) - seg.evaluate(t - h, d - 1)) / (2 * h);
        const Eigen::Vector3d exact = seg.evaluate(t, d);
        CHECK((fd - exact).norm() <= 1e-5 * (1 + exact.norm()));
      }
    }
    // The same solve through a shared per-duration inverse gives the same coefficients.
    const real::MinSnapBoundaryInverse inverse(T);
    CHECK((inverse.solve<3>(b0, b1).coefficients() - seg.coefficients()).norm() <=
          1e-12 * (1 + seg.coefficients().norm()));
  }
}

TEST_CASE("Minimum-snap segment is optimal against a dense degree-11 constrained least squares",
          "[traj][minsnap]") {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 50; ++trial) {
    const auto [b0, b1, T, seg] = randomProblem(rng, 0.3, 4.0);
    // The reference optimises over degree-11 polynomials: 4 more free coefficients per axis,
    // so equality shows the 7th-order closed form is the optimum of eq. (2) on a larger space.
    // The cost formula itself is checked against 4-point Gauss-Legendre quadrature (exact).
    const real::test::DenseMinSnap ref = real::test::denseSingleSegment(b0, b1, T, 11);
    // Equal within 1e-7 relative: both are exact optima of the same problem; the KKT solve of
    // the reference in normalised time loses ~8 digits to conditioning.
    CHECK(seg.snapCost() <= ref.cost * (1 + 1e-7) + 1e-9);
    CHECK(seg.snapCost() == Approx(ref.cost).epsilon(1e-7));
    CHECK(seg.snapCost() == Approx(real::test::quadratureSnapCost(seg)).epsilon(1e-9));
    // OUR coefficients in the reference's layout (degree 11, the top 4 zero) meet its
    // constraints: 1e-9 relative, the solve's rounding is ~1e-13 (|b| T^d / T^d cancellation).
    const Eigen::VectorXd x = ref.layoutOf({seg});
    CHECK(real::test::constraintResidual(ref, x) <= 1e-9);
    CHECK(ref.costAt(x) == Approx(seg.snapCost()).epsilon(1e-9));
    // Moving OUR solution along the constraint null space (the 12 free directions of the
    // degree-11 space: 8 conditions per axis on 12 coefficients) only raises the cost, both
    // signs. Steps of 1e-4 |x|: at 1e-6 the rise of these degree-11 directions drowns in the
    // rounding of costAt (one trial gave -0), at 1e-4 it is well above it, and our point
    // moved off the optimum along the null space by 1e-4 |x| (feasible, not optimal; tried by
    // hand) fails here in all 50 trials. (In degree 7 a single segment has no free coefficient: this checks
    // that the closed form is the optimum of the larger space, as eq. 3 says.)
    CHECK(real::test::smallestCostRise(ref, x, rng, 5, 1e-4) > 0.0);
  }
}

TEST_CASE("Minimum-snap inputs that are not finite are rejected by name", "[traj][minsnap]") {
  BoundaryState<3> ok = BoundaryState<3>::Zero(), bad = BoundaryState<3>::Zero();
  bad(1, 2) = std::numeric_limits<double>::quiet_NaN();
  REQUIRE_THROWS_WITH(real::minSnapSegment<3>(bad, ok, 1.0),
                      Catch::Contains("minSnapSegment start must be finite"));
  REQUIRE_THROWS_WITH(real::minSnapSegment<3>(ok, bad, 1.0),
                      Catch::Contains("minSnapSegment end must be finite"));
  REQUIRE_THROWS_WITH(real::minSnapSegment<3>(ok, ok, 0.0),
                      Catch::Contains("minSnapSegment duration must be > 0, got 0"));
  REQUIRE_THROWS_WITH(real::MinSnapBoundaryInverse(std::numeric_limits<double>::infinity()),
                      Catch::Contains("MinSnapBoundaryInverse duration must be > 0"));
}

TEST_CASE("A millimetre rest-to-rest segment far from the origin ends at rest to rounding", "[traj][minsnap]") {
  // The leg of a stop-and-go flight that crashed small_maze seed 6 (1.7 mm in 2.5 ms at about
  // (20, 25, 1.5) m). Its end jerk must be within what Trajectory::append accepts against a
  // following hover (1e-6 absolute at a rest of 0): solved from absolute positions it was 7e-4.
  BoundaryState<3> from = BoundaryState<3>::Zero(), to = BoundaryState<3>::Zero();
  from.row(0) << 20.453, 25.5216, 1.4774;
  to.row(0) << 20.4527, 25.5208, 1.47594;
  const double T = 35.0 / 16.0 * (to.row(0) - from.row(0)).norm() / 1.5;
  const real::PolynomialSegment<3> seg = real::minSnapSegment<3>(from, to, T);
  for (int d = 1; d < 4; ++d) {
    CHECK(seg.evaluate(0.0, d).norm() <= 1e-6);
    CHECK(seg.evaluate(T, d).norm() <= 1e-6);
  }
  CHECK((seg.evaluate(T, 0) - to.row(0).transpose()).norm() <= 1e-12);
  CHECK((seg.evaluate(0.0, 0) - from.row(0).transpose()).norm() == 0.0);
}
