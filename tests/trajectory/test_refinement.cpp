#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <random>

#include <real/trajectory/refinement.hpp>

#include "dense_min_snap.hpp"

using real::BoundaryState;
using real::Vec3;

namespace {

struct Problem {
  BoundaryState<3> start, end;
  std::vector<Vec3> points;
  std::vector<double> durations;
};

Problem randomProblem(std::mt19937& rng, int segments) {
  std::uniform_real_distribution<double> u(-3.0, 3.0), d(0.5, 2.0);
  Problem p;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 3; ++c) {
      p.start(r, c) = u(rng);
      p.end(r, c) = u(rng);
    }
  for (int i = 0; i <= segments; ++i) p.points.emplace_back(u(rng), u(rng), u(rng));
  for (int i = 0; i < segments; ++i) p.durations.push_back(d(rng));
  return p;
}

// Inside the L-shaped corridor (two 1 m wide legs, 2 m high) shrunk by `margin` on every side.
bool insideL(const Vec3& p, double margin) {
  const bool z = p.z() >= margin && p.z() <= 2.0 - margin;
  const bool leg_x = p.x() >= margin && p.x() <= 6.0 - margin && p.y() >= margin && p.y() <= 1.0 - margin;
  const bool leg_y = p.x() >= 5.0 + margin && p.x() <= 6.0 - margin && p.y() >= margin && p.y() <= 6.0 - margin;
  return z && (leg_x || leg_y);
}

}  // namespace

TEST_CASE("Multi-segment minimum snap is optimal against a dense constrained least squares",
          "[traj][refine]") {
  std::mt19937 rng(31);
  for (int segments : {1, 2, 3, 5, 8}) {
    for (int trial = 0; trial < 5; ++trial) {
      const Problem p = randomProblem(rng, segments);
      const auto ours = real::solveMinimumSnap(p.start, p.points, p.end, p.durations);
      double cost = 0.0;
      for (const auto& s : ours) cost += s.snapCost();
      // The reference: degree-7 pieces, only p, v, a, j continuity imposed (ours is C^6 by
      // optimality), dense KKT. 1e-7 relative: the KKT solve loses ~8 digits.
      const real::test::DenseMinSnap ref = real::test::denseMultiSegment(p.start, p.points, p.end, p.durations, 7);
      CHECK(cost <= ref.cost * (1 + 1e-7));
      CHECK(cost == Approx(ref.cost).epsilon(1e-7));
      // OUR segments in the reference's layout meet its constraints (boundary states, every
      // waypoint, continuity of v, a, j): 1e-9 relative, the block solve rounds at ~1e-12.
      const Eigen::VectorXd x = ref.layoutOf(ours);
      CHECK(real::test::constraintResidual(ref, x) <= 1e-9);
      CHECK(ref.costAt(x) == Approx(cost).epsilon(1e-9));
      // Moving OUR solution along the null space (3 (3M - 3) free directions; none for one
      // segment, whose 8 conditions fix its 8 coefficients) only raises the cost, both signs.
      // Steps of 1e-6 |x|: the rise s'Hs is then ~1e-12 relative, still above the rounding of
      // costAt, and small enough that a gradient along the null space shows: with the
      // solver's interior v, a, j scaled by 1 + 1e-5 (feasible, not optimal; tried by hand)
      // all 20 multi-segment trials fail here, and only 1 fails the cost comparison above.
      if (segments > 1) CHECK(real::test::smallestCostRise(ref, x, rng, 5, 1e-6) > 0.0);
    }
  }
}

TEST_CASE("Refined trajectory is continuous to snap at interior waypoints and timed by eq. 10",
          "[traj][refine]") {
  std::mt19937 rng(32);
  std::uniform_real_distribution<double> u(-4.0, 4.0);
  const auto always = [](const Vec3&) { return true; };
  for (bool ease : {false, true}) {
    real::RefinementOptions o;
    o.ease_ends = ease;
    real::FlatState start;
    start.p_W = Vec3(u(rng), u(rng), u(rng));
    start.v_W = Vec3(0.4, -0.3, 0.1);
    start.a_W = Vec3(0.2, 0.1, -0.1);
    start.j_W = Vec3(-0.3, 0.25, 0.15);  // non-zero: the refinement must start with it too
    start.time = 4.0;
    std::vector<Vec3> waypoints;
    for (int i = 0; i < 6; ++i) waypoints.emplace_back(u(rng), u(rng), u(rng));
    const Vec3 v_end(0.5, 0.5, 0.0);
    const real::RefinementResult r = real::refineTrajectory(start, waypoints, v_end, always, o);
    REQUIRE(r.status == real::RefinementStatus::Found);
    REQUIRE(r.trajectory.pieceCount() == 6);
    // Durations: eq. 10 (l_i / v_max), the ends scaled by min(2 v / (s_i + s_i+1), 35/16).
    std::vector<Vec3> pts{start.p_W};
    pts.insert(pts.end(), waypoints.begin(), waypoints.end());
    for (std::size_t i = 0; i < 6; ++i) {
      double T = (pts[i + 1] - pts[i]).norm() / o.v_max;
      if (ease && i == 0) T *= 2 * o.v_max / (start.v_W.norm() + o.v_max);
      if (ease && i == 5) T *= 2 * o.v_max / (o.v_max + v_end.norm());
      CHECK(r.durations[i] == Approx(T).epsilon(1e-12));
      CHECK(r.trajectory.piece(i).position_W.duration() == Approx(T).epsilon(1e-12));
    }
    // Continuity: derivatives 0..4 equal on both sides of every interior waypoint, relative
    // 1e-7 (the block solve and Horner evaluation at t = T lose ~9 digits at worst).
    for (std::size_t i = 0; i + 1 < 6; ++i) {
      const auto& a = r.trajectory.piece(i).position_W;
      const auto& b = r.trajectory.piece(i + 1).position_W;
      CHECK((a.evaluate(a.duration()) - waypoints[i]).norm() < 1e-9);
      for (int d = 0; d <= 4; ++d) {
        const Vec3 x = a.evaluate(a.duration(), d), y = b.evaluate(0.0, d);
        CHECK((x - y).norm() <= 1e-7 * (1 + y.norm()));
      }
    }
    const real::FlatState s0 = r.trajectory.sample(4.0), s1 = r.trajectory.sample(r.trajectory.endTime());
    CHECK((s0.v_W - start.v_W).norm() < 1e-9);
    CHECK((s0.a_W - start.a_W).norm() < 1e-9);
    CHECK((s0.j_W - start.j_W).norm() < 1e-9);
    CHECK((s1.p_W - waypoints.back()).norm() < 1e-9);
    CHECK((s1.v_W - v_end).norm() < 1e-9);
    CHECK(s1.a_W.norm() < 1e-9);
    CHECK(s1.j_W.norm() < 1e-9);
  }
}

TEST_CASE("Corner-cutting repair keeps a refined path inside an L-shaped corridor", "[traj][refine]") {
  // Vehicle radius 0.2 m; the predicate adds half the sample spacing, as documented.
  const double r = 0.2;
  real::RefinementOptions o;
  const auto clear = [&](const Vec3& p) { return insideL(p, r + o.sample_spacing / 2); };
  real::FlatState start;
  start.p_W = Vec3(0.5, 0.5, 1.0);
  const std::vector<Vec3> path{Vec3(5.5, 0.5, 1.0), Vec3(5.5, 5.5, 1.0)};
  // Without repair the smooth curve cuts the corner: the test corridor really is tight.
  o.max_repair_iterations = 0;
  const real::RefinementResult cut = real::refineTrajectory(start, path, std::nullopt, clear, o);
  CHECK(cut.status == real::RefinementStatus::RepairFailed);
  CHECK(cut.trajectory.empty());
  o.max_repair_iterations = 6;
  const real::RefinementResult fixed = real::refineTrajectory(start, path, std::nullopt, clear, o);
  REQUIRE(fixed.status == real::RefinementStatus::Found);
  CHECK(fixed.repair_iterations >= 1);
  CHECK(fixed.samples.max_gap <= o.sample_spacing);
  // Dense check, every millisecond, against the corridor shrunk by the vehicle radius only.
  int outside = 0;
  for (double t = fixed.trajectory.startTime(); t <= fixed.trajectory.endTime(); t += 1e-3) {
    outside += !insideL(fixed.trajectory.sample(t).p_W, r);
  }
  CHECK(outside == 0);
  CHECK((fixed.trajectory.sample(fixed.trajectory.endTime()).p_W - path.back()).norm() < 1e-9);
  // A path whose straight edge leaves the corridor cannot be repaired.
  const real::RefinementResult blocked =
      real::refineTrajectory(start, {Vec3(5.5, 5.5, 1.0)}, std::nullopt, clear, o);
  CHECK(blocked.status == real::RefinementStatus::PathBlocked);
  CHECK(real::refineTrajectory(start, {start.p_W}, std::nullopt, clear, o).status ==
        real::RefinementStatus::AlreadyThere);
}

TEST_CASE("Refinement options and non-finite inputs are rejected by name", "[traj][refine]") {
  const auto always = [](const Vec3&) { return true; };
  real::FlatState start;
  real::RefinementOptions o;
  o.v_max = 0.0;
  REQUIRE_THROWS_WITH(real::refineTrajectory(start, {Vec3(1, 0, 0)}, std::nullopt, always, o),
                      "RefinementOptions.v_max must be > 0, got 0");
  o = {};
  o.max_repair_iterations = -1;
  REQUIRE_THROWS_WITH(o.validate(), "RefinementOptions.max_repair_iterations must be >= 0, got -1");
  o = {};
  o.sample_spacing = 0.0;
  REQUIRE_THROWS_WITH(o.validate(), "RefinementOptions.sample_spacing must be > 0, got 0");
  o.sample_spacing = -0.1;
  REQUIRE_THROWS_WITH(o.validate(), "RefinementOptions.sample_spacing must be > 0, got -0.1");
  o.sample_spacing = 0.5;  // a 0.3 m voxel could sit between two samples
  REQUIRE_THROWS_WITH(real::refineTrajectory(start, {Vec3(1, 0, 0)}, std::nullopt, always, o),
                      "RefinementOptions.sample_spacing must be <= 0.3 (the 0.3 m voxel edge of Table I), got 0.5");
  o.sample_spacing = 0.3;
  CHECK_NOTHROW(o.validate());
  o = {};
  REQUIRE_THROWS_WITH(real::refineTrajectory(start, {Vec3(1, 0, 0), Vec3(1, std::nan(""), 0)}, std::nullopt, always),
                      Catch::Contains("refineTrajectory waypoints_W[1] must be finite"));
  REQUIRE_THROWS_WITH(real::refineTrajectory(start, {}, std::nullopt, always),
                      Catch::Contains("waypoints_W is empty"));
  REQUIRE_THROWS_WITH(real::refineTrajectory(start, {Vec3(1, 0, 0)},
                                             Vec3(std::numeric_limits<double>::infinity(), 0, 0), always),
                      Catch::Contains("refineTrajectory end_velocity_W must be finite"));
  start.j_W.x() = std::nan("");
  REQUIRE_THROWS_WITH(real::refineTrajectory(start, {Vec3(1, 0, 0)}, std::nullopt, always),
                      Catch::Contains("refineTrajectory start.j_W must be finite"));
  BoundaryState<3> b = BoundaryState<3>::Zero();
  REQUIRE_THROWS_WITH(real::solveMinimumSnap(b, {Vec3::Zero(), Vec3::UnitX()}, b, {-1.0}),
                      Catch::Contains("solveMinimumSnap durations[0] must be > 0, got -1"));
  REQUIRE_THROWS_WITH(real::solveMinimumSnap(b, {Vec3::Zero(), Vec3(0, 0, std::nan(""))}, b, {1.0}),
                      "solveMinimumSnap points_W[1] must be finite, got (0, 0, nan)");
  REQUIRE_THROWS_WITH(real::solveMinimumSnap(b, {Vec3(std::nan(""), 0, 0), Vec3::UnitX(), Vec3::UnitY()}, b,
                                             {1.0, 1.0}),
                      "solveMinimumSnap points_W[0] must be finite, got (nan, 0, 0)");
  REQUIRE_THROWS_WITH(real::solveMinimumSnap(b, {Vec3::Zero()}, b, {1.0}),
                      Catch::Contains("needs durations.size() + 1 = 2 points_W, got 1"));
}

TEST_CASE("A waypoint micrometres from a moving start is dropped, not refined into a degenerate segment",
          "[traj][refine]") {
  // After a pose correction a graph path can begin at a node a few micrometres from the vehicle.
  // That leg used to become a segment of microseconds whose ill-conditioned coefficients made
  // the uniform sampler run for minutes. Points within 1 mm of the previous one are dropped.
  real::RefinementOptions o;
  const auto clear = [](const Vec3&) { return true; };
  real::FlatState start;
  start.p_W = Vec3(1.0, 1.0, 1.0);
  start.v_W = Vec3(1.2, 0.3, 0.0);
  start.a_W = Vec3(0.2, -0.4, 0.1);
  for (const double offset : {2e-6, 1e-5, 8e-4}) {
    const std::vector<Vec3> path{start.p_W + Vec3(0.0, offset, 0.0), Vec3(4.0, 1.0, 1.0)};
    const real::RefinementResult r = real::refineTrajectory(start, path, std::nullopt, clear, o);
    REQUIRE(r.status == real::RefinementStatus::Found);
    CHECK(r.waypoints_W.size() == 2);  // the start and the far waypoint
    // The samples are as many as the ~3 m path needs at sample_spacing (a generous factor 20
    // for the curve's excess length and the sampler's doubling), not millions.
    CHECK(r.samples.points_W.size() <= static_cast<std::size_t>(20 * 3.0 / o.sample_spacing) + 64);
    CHECK((r.trajectory.sample(r.trajectory.endTime()).p_W - path.back()).norm() < 1e-9);
  }
  CHECK(real::refineTrajectory(start, {start.p_W + Vec3(5e-4, 0, 0)}, std::nullopt, clear, o).status ==
        real::RefinementStatus::AlreadyThere);
}

TEST_CASE("A segment too long to sample is refused without sampling it", "[traj][refine]") {
  // A start far faster than the path allows (here 3e4 m/s, 2 m from the goal) gives a
  // minimum-snap segment whose arc runs to kilometres. Sampling it rigorously allocated without
  // bound (a run at v_max 0.75 m/s was killed at 24 GB). Such a segment is never flown: it is
  // refused unsampled (limit 1e5 samples), so the refinement fails with few samples taken.
  real::RefinementOptions o;
  o.max_repair_iterations = 2;
  const auto clear = [](const Vec3&) { return true; };
  real::FlatState start;
  start.p_W = Vec3(20.0, 25.0, 1.5);
  start.v_W = Vec3(-3e4, 1e4, 0.0);
  start.a_W = Vec3(5e3, 0.0, 0.0);
  const real::RefinementResult r = real::refineTrajectory(start, {Vec3(22.0, 25.0, 1.5)}, std::nullopt, clear, o);
  CHECK(r.status == real::RefinementStatus::RepairFailed);
  CHECK(r.trajectory.empty());
  // Fewer samples than the refused segment would have needed (it would take ~1e6 here).
  CHECK(r.samples.points_W.size() < 100000);
}
