#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include <real/trajectory/detail/uniform_sampling.hpp>
#include <real/trajectory/min_snap_segment.hpp>
#include <real/trajectory/refinement.hpp>

using real::BoundaryState;
using real::Vec3;

namespace {

// Arc length of `segment` between local times a and b, by 200 chords (a lower bound that is
// within ~1e-5 relative of the arc for these smooth pieces).
double arcLength(const real::PolynomialSegment<3>& segment, double a, double b) {
  double arc = 0.0;
  Vec3 prev = segment.evaluate(a);
  for (int k = 1; k <= 200; ++k) {
    const Vec3 p = segment.evaluate(a + (b - a) * k / 200.0);
    arc += (p - prev).norm();
    prev = p;
  }
  return arc;
}

}  // namespace

TEST_CASE("Uniform sampling meets its spacing, or says it did not at its interval ceiling", "[traj][sampling]") {
  // A very fast, long segment: 400 m/s at the start, braking to rest 5 m further in 2 s (an arc
  // of hundreds of metres, ~10^4 samples at 0.1 m).
  BoundaryState<3> from = BoundaryState<3>::Zero(), to = BoundaryState<3>::Zero();
  from.row(1) << 400.0, 100.0, 0.0;
  from.row(2) << -50.0, 20.0, 0.0;
  to.row(0) << 5.0, 0.0, 0.0;
  const real::PolynomialSegment<3> fast = real::minSnapSegment<3>(from, to, 2.0);
  const double spacing = 0.1;
  Eigen::Matrix3Xd points;
  int n = 0;
  // Forced to the fallback: at most 64 intervals. The bound returned is above the spacing, and
  // it is honest: the arc between consecutive samples never exceeds it.
  const double capped = real::detail::sampleUniform({fast}, spacing, &points, n, nullptr, 64);
  CHECK(n == 64);
  CHECK(capped > spacing);
  REQUIRE(points.cols() == 65);
  double longest_capped = 0.0;
  for (int k = 0; k < n; ++k) longest_capped = std::max(longest_capped, arcLength(fast, 2.0 * k / n, 2.0 * (k + 1) / n));
  CHECK(longest_capped <= capped);
  CHECK(longest_capped > spacing);  // 64 samples really are too few: the ceiling was needed
  // Without the small ceiling the rounds go on until the bound holds: the arc between any two
  // consecutive samples is within the spacing.
  const double gap = real::detail::sampleUniform({fast}, spacing, &points, n);
  CHECK(gap <= spacing);
  CHECK(n < real::detail::kMaxSampleIntervals);
  REQUIRE(points.cols() == n + 1);
  double longest = 0.0;
  for (int k = 0; k < n; ++k) longest = std::max(longest, arcLength(fast, 2.0 * k / n, 2.0 * (k + 1) / n));
  CHECK(longest <= gap);
  CHECK(longest > 0.5 * spacing);  // the bound is not trivially loose: n is not wildly oversized
  CHECK((points.rightCols<1>() - Vec3(5.0, 0.0, 0.0)).norm() < 1e-9);
}

TEST_CASE("A refinement is within its sample spacing or refused, however fast the start", "[traj][sampling]") {
  // From 1.5 m/s up to 3e4 m/s, 2 m from the goal: the faster starts give one segment of
  // hundreds of metres to tens of kilometres of arc; beyond 1e5 samples (kMaxSampleIntervals)
  // it must be refused. No repair rounds: midpoints would split the arc into pieces short enough
  // to sample. An Ok result is never sampled coarser than sample_spacing, the spacing graph
  // flights size their clearance predicate from.
  real::RefinementOptions o;
  o.max_repair_iterations = 0;
  const auto clear = [](const Vec3&) { return true; };
  int ok = 0, refused = 0;
  for (const double speed : {1.5, 30.0, 300.0, 3e3, 3e4}) {
    real::FlatState start;
    start.p_W = Vec3(20.0, 25.0, 1.5);
    start.v_W = Vec3(-speed, speed / 3.0, 0.0);
    const real::RefinementResult r =
        real::refineTrajectory(start, {Vec3(22.0, 25.0, 1.5)}, std::nullopt, clear, o);
    if (r.status == real::RefinementStatus::Found) {
      ++ok;
      CHECK(r.samples.max_gap <= o.sample_spacing);
      CHECK(!r.trajectory.empty());
      // Consecutive samples of the one segment: chord <= max_gap (the arc bound is above it).
      double chord = 0.0;
      for (std::size_t k = 0; k + 1 < r.samples.points_W.size(); ++k) {
        chord = std::max(chord, (r.samples.points_W[k + 1] - r.samples.points_W[k]).norm());
      }
      CHECK(chord <= r.samples.max_gap);
    } else {
      ++refused;
      CHECK(r.status == real::RefinementStatus::RepairFailed);
      CHECK(r.trajectory.empty());
    }
  }
  CHECK(ok >= 3);       // 1.5, 30 and 300 m/s are sampled within the spacing
  CHECK(refused >= 1);  // 3e3 and 3e4 m/s (kilometres of arc) are refused
}
