#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <real/map/grid_map.hpp>
#include <real/planning/global_planner.hpp>
#include <real/planning/graph_flight.hpp>
#include <real/trajectory/detail/derivative_bound.hpp>
#include <real/trajectory/min_snap_segment.hpp>

#include "fixtures.hpp"

using real::GraphFlightMethod;
using real::GraphFlightStatus;
using real::Occupancy;
using real::Vec3;

namespace {

/// An L-shaped corridor, 2.4 m wide and high: leg A along x (y in [0.6, 3.0]), leg B along y
/// (x in [8.4, 10.8]). Around it everything is Unknown, except the block inside the corner,
/// which is `inner` (Occupied or Unknown: both must be avoided). Nodes every metre along the
/// legs' centre lines, as an exploration would leave them; edges up to r_max = 6 m.
struct LCorridor {
  real::GridMap map{real::Aabb{Vec3(0, 0, 0), Vec3(12, 12, 3)}, 0.3};
  real::PoseGraph graph;
  /// `half_width` [m]: half the legs' width around their centre lines y = 1.8 and x = 9.6.
  explicit LCorridor(Occupancy inner, double half_width = 1.2) {
    const double w = half_width;
    map.setBox(real::Aabb{Vec3(0.6, 1.8 - w, 0.3), Vec3(9.6 + w, 1.8 + w, 2.7)}, Occupancy::Free);
    map.setBox(real::Aabb{Vec3(9.6 - w, 1.8 - w, 0.3), Vec3(9.6 + w, 10.8, 2.7)}, Occupancy::Free);
    map.setBox(real::Aabb{Vec3(0.0, 1.9 + w, 0.0), Vec3(9.5 - w, 12, 3)}, inner);
    for (int x = 1; x <= 9; ++x) graph.addNode(map, Vec3(x + 0.2, 1.8, 1.5), 0.0, x);
    graph.addNode(map, Vec3(9.6, 1.8, 1.5), 0.0, 9.5);  // the corner
    for (int y = 3; y <= 10; ++y) graph.addNode(map, Vec3(9.6, y, 1.5), M_PI / 2, 10 + y);
  }
};

real::FlatState moving(const Vec3& p, const Vec3& v, const Vec3& a, const Vec3& j, double t) {
  real::FlatState s;
  s.p_W = p;
  s.v_W = v;
  s.a_W = a;
  s.j_W = j;
  s.yaw = std::atan2(v.y(), v.x());
  s.time = t;
  return s;
}

real::GraphFlightOptions flightOptions() {
  real::GraphFlightOptions o;
  o.vehicle_radius = 0.4;
  o.refinement.v_max = 1.5;
  return o;
}

// Every sample, 2 cm of arc apart, clear with the vehicle radius by brute force over the
// grid. Between samples a point is within 1 cm of one, far below the 5 cm the planner adds.
void requireDenseClear(const real::MapView& map, const real::Trajectory& t, double radius) {
  const real::PathSamples samples = t.samplePoints(0.02);
  REQUIRE(samples.max_gap <= 0.02 + 1e-9);
  std::size_t blocked = 0;
  for (const Vec3& p : samples.points_W) blocked += real_test::denseBallFree(map, p, radius) ? 0 : 1;
  CHECK(blocked == 0);
}

// Continuity at the switch: the flight starts at the state it was given (1e-6: the polynomial
// evaluation at t = 0 is exact up to rounding of the coefficients).
void requireJoins(const real::Trajectory& t, const real::FlatState& s) {
  const real::FlatState s0 = t.sample(s.time);
  CHECK((s0.p_W - s.p_W).norm() < 1e-6);
  CHECK((s0.v_W - s.v_W).norm() < 1e-6);
  CHECK((s0.a_W - s.a_W).norm() < 1e-6);
  CHECK((s0.j_W - s.j_W).norm() < 1e-6);
}

double maxSpeed(const real::Trajectory& t) {
  double vmax = 0.0;
  for (double s = t.startTime(); s <= t.endTime(); s += 0.005) vmax = std::max(vmax, t.sample(s).v_W.norm());
  return vmax;
}

/// The time at which the trajectory passes p_W at a piece boundary (refined waypoints are
/// piece boundaries); NaN when none is within 1e-6.
double timeAt(const real::Trajectory& t, const Vec3& p_W) {
  for (const real::TrajectoryPiece& piece : t.pieces()) {
    if ((t.sample(piece.start_time).p_W - p_W).norm() < 1e-6) return piece.start_time;
  }
  return std::nan("");
}

}  // namespace

TEST_CASE("A refined flight round a corner stays clear, joins the moving state and keeps speed",
          "[planning][flight]") {
  for (const Occupancy inner : {Occupancy::Occupied, Occupancy::Unknown}) {
    INFO("inner block " << (inner == Occupancy::Occupied ? "occupied" : "unknown"));
    LCorridor c(inner);
    // Flying +x at 1.2 m/s, still accelerating and with some jerk: a local step's end state.
    const real::FlatState s = moving(Vec3(2.7, 1.9, 1.5), Vec3(1.2, 0.05, 0), Vec3(0.3, -0.1, 0.05),
                                     Vec3(-0.2, 0.1, 0), 10.0);
    const std::size_t goal = c.graph.size() - 1;  // (9.6, 10, 1.5), up leg B
    const real::GraphPath path = real::findPathFrom(c.graph, s.p_W, c.graph.connectPosition(c.map, s.p_W), goal);
    REQUIRE(path.status == real::PathStatus::Found);
    const real::GraphFlightOptions o = flightOptions();
    const real::GraphFlightResult f = real::planGraphFlight(c.map, c.graph, s, path, M_PI, o);
    REQUIRE(f.method == GraphFlightMethod::Refined);
    const real::Trajectory& t = f.trajectory;

    // (a) The corner is really turned: the flight ends up leg B, at rest, facing the target yaw.
    const real::FlatState end = t.sample(t.endTime());
    CHECK((end.p_W - c.graph.node(goal).p_W).norm() < 1e-6);
    CHECK(end.v_W.norm() < 1e-6);
    CHECK(std::abs(real::wrapAngle(end.yaw - M_PI)) < 1e-6);
    requireDenseClear(c.map, t, o.vehicle_radius);

    // (b) It joins the moving state continuously in p, v, a, j (and yaw, which follows v).
    requireJoins(t, s);
    CHECK(std::abs(real::wrapAngle(t.sample(s.time).yaw - s.yaw)) < 1e-6);

    // (c) Speed: eq. 10 times every interior segment at l / v_max, and a minimum-snap curve
    // through fixed points overshoots that mean between them; planGraphFlight stretches the
    // timing until a rigorous bound on the speed is within speed_factor v_max, so any sample
    // is too (1e-9: rounding of the polynomial evaluation).
    CHECK(maxSpeed(t) <= o.speed_factor * o.refinement.v_max * (1 + 1e-9));
    // No stop at interior graph nodes: where the path turns by less than 100 degrees the
    // vehicle passes at more than 0.3 v_max (stop-and-go would pass at 0).
    int checked = 0;
    for (std::size_t i = 1; i + 1 < path.waypoints_W.size(); ++i) {
      const Vec3 in = (path.waypoints_W[i] - path.waypoints_W[i - 1]).normalized();
      const Vec3 out = (path.waypoints_W[i + 1] - path.waypoints_W[i]).normalized();
      if (std::acos(std::clamp(in.dot(out), -1.0, 1.0)) > 100.0 * M_PI / 180.0) continue;
      const double ti = timeAt(t, path.waypoints_W[i]);
      REQUIRE(std::isfinite(ti));
      CHECK(t.sample(ti).v_W.norm() > 0.3 * o.refinement.v_max);
      ++checked;
    }
    CHECK(checked >= 1);
  }
}

namespace {

/// The largest |x^(order)| of a trajectory's positions at instants 1 ms apart (at most) on
/// every piece: a lower bound on its true maximum.
double denseDerivative(const real::Trajectory& t, int order) {
  double dense = 0.0;
  for (const real::TrajectoryPiece& piece : t.pieces()) {
    const double T = piece.position_W.duration();
    const int n = std::max(1, static_cast<int>(std::ceil(T / 1e-3)));
    for (int i = 0; i <= n; ++i) dense = std::max(dense, piece.position_W.evaluate(T * i / n, order).norm());
  }
  return dense;
}

/// [m/s] The largest speed at those instants.
double denseSpeed(const real::Trajectory& t) { return denseDerivative(t, 1); }

}  // namespace

TEST_CASE("With turn_on_approach the flight turns on its last segment, same path, yaw-rate bound",
          "[planning][flight]") {
  LCorridor c(Occupancy::Occupied);
  const real::FlatState s = moving(Vec3(2.7, 1.9, 1.5), Vec3(1.2, 0.05, 0), Vec3(0.3, -0.1, 0.05),
                                   Vec3(-0.2, 0.1, 0), 10.0);
  const std::size_t goal = c.graph.size() - 1;
  const real::GraphPath path = real::findPathFrom(c.graph, s.p_W, c.graph.connectPosition(c.map, s.p_W), goal);
  REQUIRE(path.status == real::PathStatus::Found);
  real::GraphFlightOptions o = flightOptions();
  // Arriving up leg B (heading +y), then facing -y: half a turn.
  const real::GraphFlightResult in_place = real::planGraphFlight(c.map, c.graph, s, path, -M_PI / 2, o);
  o.turn_on_approach = true;
  const real::GraphFlightResult approach = real::planGraphFlight(c.map, c.graph, s, path, -M_PI / 2, o);
  REQUIRE(in_place.method == GraphFlightMethod::Refined);
  REQUIRE(approach.method == GraphFlightMethod::Refined);
  const real::Trajectory& a = approach.trajectory;
  const real::Trajectory& b = in_place.trajectory;
  // The same positions (only the yaw plan changed), so the clearance checks still hold.
  for (double t = a.startTime(); t <= std::min(a.endTime(), b.endTime()); t += 0.01) {
    CHECK((a.sample(t).p_W - b.sample(t).p_W).norm() < 1e-9);
  }
  requireDenseClear(c.map, a, o.vehicle_radius);
  // Part of the half turn is flown: the turn in place on arrival is shorter. Only the last
  // moving piece turns, and since limitHeadingRate splits a flight whose heading it holds into
  // pieces of at most 0.25 s, that piece is short here: 0.08 s saved (0.3 s and more before).
  CHECK(a.endTime() < b.endTime() - 0.05);
  double peak = 0.0;
  for (double t = a.startTime(); t <= a.endTime(); t += 1e-3) peak = std::max(peak, std::abs(a.sample(t).yaw_rate));
  CHECK(peak <= o.yaw_rate_max * (1 + 1e-9));
  CHECK(std::abs(real::wrapAngle(a.sample(a.endTime()).yaw + M_PI / 2)) < 1e-6);
  requireJoins(a, s);
}

TEST_CASE("The speed bound planGraphFlight keeps is rigorous and close to the dense maximum",
          "[planning][flight]") {
  // Against the speed sampled every 1 ms, detail::speedBound must never be below it, wherever
  // the peak falls (1e-9: rounding of the evaluation). A bound sampled at 32 instants per
  // piece is below it on most of these: their pieces last 3 to 11 s, and a peak between two
  // of 32 instants can be missed by up to ~1e-2 m/s.
  SECTION("refined flights of the corner, from moving states and from rest") {
    // From across leg A at 0 to 1.5 m/s, the faster ones accelerating and jerking. It must
    // also be tight: a loose bound would stretch ordinary flights below v_max. Measured slack
    // 3.4e-3 m/s at most (0.23 % of v_max), on the longest pieces from moving starts; 5e-3
    // leaves room for rounding in other solvers, not for a bound several times as loose.
    LCorridor c(Occupancy::Occupied);
    const real::GraphFlightOptions o = flightOptions();
    const std::size_t goal = c.graph.size() - 1;
    for (const double x : {1.5, 2.7, 4.1, 6.3}) {
      for (const double speed : {0.0, 0.3, 0.9, 1.5}) {
        INFO("start x " << x << " m, speed " << speed << " m/s");
        const Vec3 a = speed > 0.5 ? Vec3(-0.4, 0.2, 0.0) : Vec3::Zero();
        const Vec3 j = speed > 1.0 ? Vec3(0.3, -0.2, 0.1) : Vec3::Zero();
        const real::FlatState s = moving(Vec3(x, 1.8, 1.5), Vec3(speed, 0, 0), a, j, 0.0);
        const real::GraphPath path =
            real::findPathFrom(c.graph, s.p_W, c.graph.connectPosition(c.map, s.p_W), goal);
        REQUIRE(path.status == real::PathStatus::Found);
        const real::GraphFlightResult f = real::planGraphFlight(c.map, c.graph, s, path, 0.0, o);
        REQUIRE(f.status != GraphFlightStatus::NoClearTrajectory);
        const double dense = denseSpeed(f.trajectory), bound = real::detail::speedBound(f.trajectory);
        CHECK(dense <= bound * (1 + 1e-9));
        CHECK(bound - dense <= 5e-3);
        CHECK(bound <= o.speed_factor * o.refinement.v_max);
      }
    }
  }
  SECTION("single long segments whose speed peaks anywhere") {
    // Random boundary states (fixed seed), 3 to 9 s long: the peak falls at no particular
    // instant. Their jerk is higher for their speed than a flight's, so the slack is too: at
    // most 1.03 % measured, 1.5 % allowed.
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int k = 0; k < 20; ++k) {
      real::BoundaryState<3> from = real::BoundaryState<3>::Zero(), to = real::BoundaryState<3>::Zero();
      for (int axis = 0; axis < 3; ++axis) {
        from.col(axis) << 0.0, 1.5 * u(rng), 0.5 * u(rng), 0.2 * u(rng);
        to.col(axis) << 6.0 * u(rng), 1.5 * u(rng), 0.0, 0.0;
      }
      const double T = 6.0 + 3.0 * u(rng);
      const real::Trajectory t(real::minSnapSegment<3>(from, to, T), real::YawPlan::followVelocity(0.0), 0.0);
      const double dense = denseSpeed(t), bound = real::detail::speedBound(t);
      INFO("segment " << k << ", T " << T << " s");
      CHECK(dense <= bound * (1 + 1e-9));
      CHECK(bound <= 1.015 * dense);
    }
  }
  CHECK(real::detail::speedBound(real::Trajectory(3.0)) == 0.0);  // nothing to fly
}

namespace {

/// Flying +y at v_max towards leg B's closed end (free up to y = 10.8); the goal is 5.3 m back
/// down leg B. Without repair rounds (1.0 m from the end), a refinement from this state swings
/// past the end before it turns back, while the brake (0.56 m) stops short of it and the
/// straight way back from rest needs no repair: the flight brakes, then leaves the other way.
struct Reversal {
  LCorridor c{Occupancy::Occupied};
  real::FlatState s = moving(Vec3(9.6, 9.3, 1.5), Vec3(0, 1.5, 0), Vec3::Zero(), Vec3::Zero(), 3.0);
  std::size_t goal = 0;
  real::GraphPath path;
  real::GraphFlightOptions o = flightOptions();
  Reversal() {
    for (std::size_t k = 0; k < c.graph.size(); ++k) {
      if ((c.graph.node(k).p_W - Vec3(9.6, 4, 1.5)).norm() < 1e-9) goal = k;
    }
    path = real::findPathFrom(c.graph, s.p_W, c.graph.connectPosition(c.map, s.p_W), goal);
    o.refinement.max_repair_iterations = 0;
  }
};

}  // namespace

TEST_CASE("A flight that cannot be refined from the moving state brakes, then refines from rest",
          "[planning][flight]") {
  const Reversal r;
  const auto& [c, s, goal, path, o] = r;
  REQUIRE((c.graph.node(goal).p_W - Vec3(9.6, 4, 1.5)).norm() < 1e-9);
  REQUIRE(path.status == real::PathStatus::Found);
  const real::GraphFlightResult f = real::planGraphFlight(c.map, c.graph, s, path, 0.0, o);
  INFO(real::describe(f));
  REQUIRE(f.first_attempt != real::RefinementStatus::Found);
  REQUIRE(f.method == GraphFlightMethod::BrakedThenRefined);
  requireJoins(f.trajectory, s);
  requireDenseClear(c.map, f.trajectory, o.vehicle_radius);
  const real::FlatState end = f.trajectory.sample(f.trajectory.endTime());
  CHECK((end.p_W - c.graph.node(goal).p_W).norm() < 1e-6);
  CHECK(end.v_W.norm() < 1e-6);
  CHECK(std::abs(real::wrapAngle(end.yaw)) < 1e-6);
}

TEST_CASE("With turn_while_braking the turn to the leaving heading starts on the brake; the positions are unchanged",
          "[planning][flight]") {
  // The reversal above: the flight brakes, then leaves with a half turn of the heading.
  const Reversal r;
  const auto& [c, s, goal, path, defaults] = r;
  real::GraphFlightOptions o = defaults;
  REQUIRE(path.status == real::PathStatus::Found);
  const real::GraphFlightResult plain = real::planGraphFlight(c.map, c.graph, s, path, 0.0, o);
  o.turn_while_braking = true;
  const real::GraphFlightResult turning = real::planGraphFlight(c.map, c.graph, s, path, 0.0, o);
  REQUIRE(plain.method == GraphFlightMethod::BrakedThenRefined);
  REQUIRE(turning.method == GraphFlightMethod::BrakedThenRefined);
  const real::Trajectory& a = plain.trajectory;
  const real::Trajectory& b = turning.trajectory;
  requireJoins(b, s);
  requireDenseClear(c.map, b, o.vehicle_radius);
  // The instant the brake comes to rest, and the instant the refined flight sets off.
  const auto firstTime = [](const real::Trajectory& t, double from, auto&& pred) {
    for (double x = from; x <= t.endTime(); x += 0.001) {
      if (pred(t.sample(x))) return x;
    }
    return t.endTime();
  };
  const auto still = [](const real::FlatState& x) { return x.v_W.norm() < 1e-6; };
  const auto going = [](const real::FlatState& x) { return x.v_W.norm() > 1e-3; };
  const double rest_a = firstTime(a, s.time, still), rest_b = firstTime(b, s.time, still);
  CHECK(rest_b == Approx(rest_a).margin(2e-3));
  const double go_a = firstTime(a, rest_a, going), go_b = firstTime(b, rest_b, going);
  // Less is turned at rest: the yaw turned on the brake (up to about 1 rad at 1 rad/s here).
  const double saved = a.endTime() - b.endTime();
  CHECK(saved > 0.25);
  CHECK(go_a - go_b == Approx(saved).margin(3e-3));
  const double leave = a.sample(go_a).yaw;
  CHECK(std::abs(real::wrapAngle(b.sample(rest_b).yaw - leave)) < std::abs(real::wrapAngle(a.sample(rest_a).yaw - leave)) - 0.3);
  // Same positions: the brake at the same instants, the refined flight shifted by `saved`.
  double worst = 0.0, peak_rate = 0.0;
  for (double x = s.time; x <= rest_a; x += 0.01) worst = std::max(worst, (a.sample(x).p_W - b.sample(x).p_W).norm());
  for (double x = 0.0; x <= a.endTime() - go_a; x += 0.01) {
    worst = std::max(worst, (a.sample(go_a + x).p_W - b.sample(go_b + x).p_W).norm());
  }
  CHECK(worst < 1e-3);
  for (double x = b.startTime(); x <= b.endTime(); x += 0.002) peak_rate = std::max(peak_rate, std::abs(b.sample(x).yaw_rate));
  CHECK(peak_rate <= o.yaw_rate_max * (1.0 + 1e-6));
  const real::FlatState end = b.sample(b.endTime());
  CHECK((end.p_W - c.graph.node(goal).p_W).norm() < 1e-6);
  CHECK(std::abs(real::wrapAngle(end.yaw)) < 1e-6);
}

TEST_CASE("Without any clear refinement the flight falls back to stop-and-go along the edges",
          "[planning][flight]") {
  // Legs 1.2 m wide: the vehicle's 0.45 m ball fits on the centre lines with 0.15 m to spare,
  // so any cut of the corner hits the inner block.
  LCorridor c(Occupancy::Occupied, 0.6);
  const real::FlatState s = moving(Vec3(5.2, 1.8, 1.5), Vec3(1.0, 0, 0), Vec3::Zero(), Vec3::Zero(), 0.0);
  const std::size_t goal = c.graph.size() - 1;
  const real::GraphPath path = real::findPathFrom(c.graph, s.p_W, c.graph.connectPosition(c.map, s.p_W), goal);
  REQUIRE(path.status == real::PathStatus::Found);
  real::GraphFlightOptions o = flightOptions();
  // Without repair rounds the single solve cuts the inner corner, from any state.
  o.refinement.max_repair_iterations = 0;
  const real::GraphFlightResult f = real::planGraphFlight(c.map, c.graph, s, path, 0.0, o);
  INFO(real::describe(f));
  REQUIRE(f.method == GraphFlightMethod::StopAndGo);
  requireJoins(f.trajectory, s);
  requireDenseClear(c.map, f.trajectory, o.vehicle_radius);
  // Stop-and-go keeps v_max exactly (rest-to-rest pieces peak at v_max) and stops at corners.
  CHECK(maxSpeed(f.trajectory) <= o.refinement.v_max * (1 + 1e-9));
  CHECK((f.trajectory.sample(f.trajectory.endTime()).p_W - c.graph.node(goal).p_W).norm() < 1e-6);
}

TEST_CASE("The global plan's path, flown by planGraphFlight, ends facing the chosen cluster", "[planning][flight]") {
  LCorridor c(Occupancy::Occupied);
  const real::FlatState s = moving(Vec3(2.7, 1.9, 1.5), Vec3(1.0, 0, 0), Vec3::Zero(), Vec3::Zero(), 1.0);
  // One cluster up leg B beyond the last node.
  real::FrontierTarget cluster;
  cluster.id = 7;
  cluster.centre_W = Vec3(9.6, 11.0, 1.5);
  cluster.size = 50.0;
  const std::vector<real::FrontierTarget> clusters = {cluster};
  const real::GlobalPlanResult plan = real::planGlobal(c.map, c.graph, s, clusters);
  REQUIRE(plan.status == real::GlobalPlanStatus::Found);
  const real::GraphFlightResult flight = real::planGraphFlight(c.map, c.graph, s, plan.path, plan.final_yaw, flightOptions());
  REQUIRE(flight.status == real::GraphFlightStatus::Found);
  REQUIRE(flight.method == GraphFlightMethod::Refined);
  requireJoins(flight.trajectory, s);
  const real::FlatState end = flight.trajectory.sample(flight.trajectory.endTime());
  CHECK((end.p_W - plan.path.waypoints_W.back()).norm() < 1e-6);
  // The cluster is straight up +y from the last node.
  CHECK(std::abs(real::wrapAngle(end.yaw - M_PI / 2)) < 1e-6);
}

TEST_CASE("Graph flight rejects bad input by name", "[planning][flight]") {
  LCorridor c(Occupancy::Occupied);
  const real::FlatState s = moving(Vec3(2.7, 1.9, 1.5), Vec3(1.0, 0, 0), Vec3::Zero(), Vec3::Zero(), 1.0);
  const real::GraphPath path = real::findPathFrom(c.graph, s.p_W, c.graph.connectPosition(c.map, s.p_W), 3);
  real::GraphFlightOptions bad = flightOptions();
  bad.vehicle_radius = 0.0;
  REQUIRE_THROWS_WITH(real::planGraphFlight(c.map, c.graph, s, path, 0.0, bad),
                      Catch::Contains("GraphFlightOptions.vehicle_radius"));
  bad = flightOptions();
  bad.refinement.v_max = -1.0;
  REQUIRE_THROWS_WITH(real::planGraphFlight(c.map, c.graph, s, path, 0.0, bad), Catch::Contains("v_max"));
  REQUIRE_THROWS_WITH(real::planGraphFlight(c.map, c.graph, s, path, std::nan(""), flightOptions()),
                      Catch::Contains("final_yaw"));
  REQUIRE_THROWS_WITH(real::planGraphFlight(c.map, c.graph, s, real::GraphPath{}, 0.0, flightOptions()),
                      Catch::Contains("must be Found"));
}

TEST_CASE("Stop-and-go skips a leg shorter than a millimetre instead of a degenerate segment",
          "[planning][flight]") {
  // A graph path may start a few micrometres from the vehicle (a node it stands on, moved by a
  // pose correction). A rest-to-rest segment over such a leg lasts microseconds; its
  // coefficients scale with 1 / T^7 and its end state is rounding noise, which the next piece
  // then refused as a jump in acceleration. Legs up to 1 mm long are now skipped; the flight
  // still ends within 1 mm of the last waypoint (the clearance margin) and at rest.
  real::FlatState rest;
  rest.p_W = Vec3(1.0, 1.0, 1.0);
  rest.yaw = 0.3;
  rest.time = 5.0;
  for (const double leg : {2e-6, 3e-5, 5e-4}) {
    const std::vector<Vec3> waypoints{rest.p_W + Vec3(leg, 0.0, 0.0), Vec3(3.0, 1.0, 1.0), Vec3(3.0, 1.0 + leg, 1.0)};
    real::Trajectory t;
    REQUIRE_NOTHROW(t = real::stopAndGoTrajectory(rest, waypoints, 1.0, 1.5, 1.0));
    const real::FlatState end = t.sample(t.endTime());
    CHECK((end.p_W - waypoints.back()).norm() <= 1e-3);
    CHECK(end.v_W.norm() < 1e-9);
    CHECK(end.a_W.norm() < 1e-9);
    CHECK(std::abs(real::wrapAngle(end.yaw - 1.0)) < 1e-9);
    // The 2 m leg is flown, at no more than v_max.
    double peak = 0.0;
    for (double s = t.startTime(); s <= t.endTime(); s += 0.01) peak = std::max(peak, t.sample(s).v_W.norm());
    CHECK(peak <= 1.5 * (1.0 + 1e-3));
    CHECK(peak >= 1.0);
  }
}

TEST_CASE("A flight to a node centimetres from a moving vehicle brakes first instead of stopping there at 2 g",
          "[planning][flight][acceleration]") {
  LCorridor c(Occupancy::Occupied);
  std::size_t node = 0;
  for (std::size_t k = 0; k < c.graph.size(); ++k) {
    if ((c.graph.node(k).p_W - Vec3(5.2, 1.8, 1.5)).norm() < 1e-9) node = k;
  }
  REQUIRE((c.graph.node(node).p_W - Vec3(5.2, 1.8, 1.5)).norm() < 1e-9);
  const real::GraphFlightOptions o = flightOptions();
  real::GraphFlightOptions unbounded = o;
  unbounded.max_acceleration = 1e9;
  // The node 5 cm ahead of and beside a vehicle flying at 1 m/s along the leg (behind it the
  // refinement already overshoots the speed bound).
  for (const Vec3& p : {Vec3(5.15, 1.8, 1.5), Vec3(5.2, 1.85, 1.5)}) {
    const real::FlatState s = moving(p, Vec3(1.0, 0, 0), Vec3::Zero(), Vec3::Zero(), 3.0);
    real::GraphPath path;
    path.status = real::PathStatus::Found;
    path.waypoints_W = {s.p_W, c.graph.node(node).p_W};
    path.nodes = {node};
    path.length = (path.waypoints_W[1] - path.waypoints_W[0]).norm();
    CAPTURE(p.transpose());
    // Eq. 10 alone times the 5 cm segment at 33 ms: beyond the bound (38 m/s^2 ahead).
    const real::GraphFlightResult violent = real::planGraphFlight(c.map, c.graph, s, path, 0.0, unbounded);
    REQUIRE(violent.method == GraphFlightMethod::Refined);
    CHECK(denseDerivative(violent.trajectory, 2) > 1.5 * o.max_acceleration);
    const real::GraphFlightResult f = real::planGraphFlight(c.map, c.graph, s, path, 0.0, o);
    INFO(real::describe(f));
    REQUIRE(f.status == GraphFlightStatus::Found);
    CHECK(f.method != GraphFlightMethod::Refined);
    CHECK(f.first_too_fast);
    requireJoins(f.trajectory, s);
    requireDenseClear(c.map, f.trajectory, o.vehicle_radius);
    CHECK(denseDerivative(f.trajectory, 2) <= o.max_acceleration);
    CHECK((f.trajectory.endState().p_W - c.graph.node(node).p_W).norm() < 1e-6);
  }
}

TEST_CASE("Stop-and-go legs of a few centimetres keep leg_acceleration_max", "[planning][flight][acceleration]") {
  // Nodes a few centimetres apart (a node the vehicle stands on moved by a correction, nodes of
  // a corner rule): timed by v_max alone, a 6 cm leg took 88 ms and peaked at 58 m/s^2.
  real::FlatState rest;
  rest.p_W = Vec3(1.0, 1.0, 1.0);
  rest.time = 2.0;
  const std::vector<Vec3> waypoints{Vec3(1.06, 1.0, 1.0), Vec3(1.06, 1.03, 1.0), Vec3(3.0, 1.03, 1.0)};
  for (const double a_max : {4.0, 1.0}) {
    const real::Trajectory t = real::stopAndGoTrajectory(rest, waypoints, 0.0, 1.5, 1.0, a_max);
    double peak_a = 0.0, peak_v = 0.0;
    for (const real::TrajectoryPiece& piece : t.pieces()) {
      const double T = piece.position_W.duration();
      for (int i = 0; i <= 2000; ++i) {
        peak_a = std::max(peak_a, piece.position_W.evaluate(T * i / 2000, 2).norm());
        peak_v = std::max(peak_v, piece.position_W.evaluate(T * i / 2000, 1).norm());
      }
    }
    CAPTURE(a_max);
    CHECK(peak_a <= a_max * (1 + 1e-6));
    CHECK(peak_a >= 0.99 * a_max);  // the short legs are timed by the bound, exactly
    CHECK(peak_v <= 1.5 * (1 + 1e-9));
    CHECK((t.endState().p_W - waypoints.back()).norm() < 1e-9);
  }
  // The long leg alone is still timed by v_max when that keeps the bound.
  CHECK(real::restToRestDuration(1.94, 1.5, 4.0) == Approx(real::restToRestDuration(1.94, 1.5)));
  CHECK(real::restToRestDuration(0.06, 1.5, 4.0) == Approx(std::sqrt(real::kRestToRestPeakAccelerationRatio * 0.06 / 4.0)));
}

namespace {

/// [rad/s] The largest yaw rate at instants 1 ms apart, as reported and as the wrapped yaw's
/// difference quotient (a jump of the heading near rest shows as a huge one).
double denseYawRate(const real::Trajectory& t) {
  double peak = 0.0, previous = t.sample(t.startTime()).yaw;
  const int n = static_cast<int>(std::ceil(t.duration() / 1e-3));
  for (int i = 1; i <= n; ++i) {
    const real::FlatState s = t.sample(t.startTime() + t.duration() * i / n);
    peak = std::max({peak, std::abs(s.yaw_rate), std::abs(real::wrapAngle(s.yaw - previous)) / (t.duration() / n)});
    previous = s.yaw;
  }
  return peak;
}

/// [rad/s] The same for the velocity heading of the flight's moving part (>= 0.1 m/s), which
/// is what the yaw followed before limitHeadingRate.
double denseHeadingRate(const real::Trajectory& t) {
  double peak = 0.0;
  for (double time = t.startTime(); time <= t.endTime(); time += 1e-3) {
    const real::FlatState s = t.sample(time);
    const double d = s.v_W.x() * s.v_W.x() + s.v_W.y() * s.v_W.y();
    if (d >= 0.01) peak = std::max(peak, std::abs(s.v_W.x() * s.a_W.y() - s.v_W.y() * s.a_W.x()) / d);
  }
  return peak;
}

}  // namespace

TEST_CASE("Every graph flight keeps the yaw rate limit, also where its heading turns faster",
          "[planning][flight][heading]") {
  // Refined flights round the L's corner from rest and from a moving start, in corridors from
  // wide to narrow (a narrow one pulls the curve tighter round the corner), and a braked one.
  int violating_headings = 0, flights = 0;
  for (const double half_width : {1.2, 0.9, 0.7}) {
    LCorridor c(Occupancy::Occupied, half_width);
    const std::size_t goal = c.graph.size() - 1;
    real::FlatState rest;
    rest.p_W = Vec3(5.2, 1.8, 1.5);
    rest.time = 1.0;
    const real::FlatState fast = moving(Vec3(6.7, 1.8, 1.5), Vec3(1.5, 0, 0), Vec3::Zero(), Vec3::Zero(), 2.0);
    real::FlatState sideways = rest;  // from rest facing away from the flight
    sideways.yaw = 2.5;
    for (const real::FlatState& s : {rest, fast, sideways}) {
      for (const bool turn_first : {true, false}) {
      INFO("half width " << half_width << ", start speed " << s.v_W.norm() << ", yaw " << s.yaw
                         << ", turn before departure " << turn_first);
      const real::GraphPath path = real::findPathFrom(c.graph, s.p_W, c.graph.connectPosition(c.map, s.p_W), goal);
      REQUIRE(path.status == real::PathStatus::Found);
      real::GraphFlightOptions o = flightOptions();
      o.turn_before_departure = turn_first;
      const real::GraphFlightResult f = real::planGraphFlight(c.map, c.graph, s, path, 0.0, o);
      REQUIRE(f.status != GraphFlightStatus::NoClearTrajectory);
      ++flights;
      violating_headings += denseHeadingRate(f.trajectory) > o.yaw_rate_max ? 1 : 0;
      // Within psi_dot_max at every millisecond (the sampled check keeps 0.99 of it).
      INFO(real::describe(f));
      CHECK(denseYawRate(f.trajectory) <= o.yaw_rate_max * (1 + 1e-9));
      CHECK(std::abs(real::wrapAngle(f.trajectory.sample(s.time).yaw - s.yaw)) < 1e-6);
      requireJoins(f.trajectory, s);
      requireDenseClear(c.map, f.trajectory, o.vehicle_radius);
      // Without the turn before departure a flight from rest starts moving at once (the
      // hover turn, when there is one, keeps the position constant for its whole length).
      const double moving_after = f.trajectory.sample(s.time + 0.05).v_W.norm();
      if (s.v_W.norm() == 0.0 && std::abs(real::wrapAngle(s.yaw)) > 0.5) {
        CHECK((moving_after > 0.0) == !turn_first);
      }
      }
    }
  }
  INFO(violating_headings << " of " << flights << " flights turn their heading faster than the limit");
  CHECK(violating_headings >= 6);  // the case is a real test of the limit
}

TEST_CASE("With slow_down_steps a flight that cannot be refined from the moving state slows down when that arrives sooner",
          "[planning][flight]") {
  // Starts at v_max in leg A, along it or up to 1 rad off, and in leg B in five directions, to
  // every node: ahead, round the corner, and behind the vehicle (a reversal at speed). Where
  // the refinement from the moving state fails, the flight may slow down on the brake instead
  // of stopping. Every slowed flight must be one the library may hand out (joins the state,
  // clear, within the speed and yaw-rate bounds, ends at the goal at rest facing final_yaw)
  // and must not arrive later than braking to rest would.
  LCorridor c(Occupancy::Occupied);
  real::GraphFlightOptions o = flightOptions();
  const real::GraphFlightOptions off = o;
  REQUIRE(off.slow_down_steps == 0);  // off by default
  o.slow_down_steps = 2;
  std::vector<real::FlatState> starts;
  for (const double x : {5.0, 6.0, 7.0, 7.5, 8.0, 8.5, 9.0}) {
    for (const double dir : {-0.6, -0.3, 0.0, 0.3, 0.6, 1.0}) {
      starts.push_back(moving(Vec3(x, 1.8, 1.5), 1.5 * Vec3(std::cos(dir), std::sin(dir), 0), Vec3::Zero(),
                              Vec3::Zero(), 2.0));
    }
  }
  for (const double y : {3.0, 6.0, 9.0}) {
    for (const double dir : {0.0, 0.8, 1.6, 2.4, 3.14}) {
      starts.push_back(moving(Vec3(9.6, y, 1.5), 1.5 * Vec3(std::cos(dir), std::sin(dir), 0), Vec3::Zero(),
                              Vec3::Zero(), 2.0));
    }
  }
  const double final_yaw = 0.7;
  int slowed = 0, sooner = 0, only = 0;
  for (const real::FlatState& s : starts) {
    for (std::size_t goal = 0; goal < c.graph.size(); goal += 3) {
      const real::GraphPath path = real::findPathFrom(c.graph, s.p_W, c.graph.connectPosition(c.map, s.p_W), goal);
      REQUIRE(path.status == real::PathStatus::Found);
      const real::GraphFlightResult f = real::planGraphFlight(c.map, c.graph, s, path, final_yaw, o);
      CAPTURE(s.p_W.transpose(), s.v_W.transpose(), goal, real::describe(f));
      // (Some starts near a wall, heading into it, have no clear brake at all.)
      if (f.status != GraphFlightStatus::Found || f.method != GraphFlightMethod::SlowedThenRefined) continue;
      ++slowed;
      CHECK(f.first_attempt != real::RefinementStatus::Found);
      requireJoins(f.trajectory, s);
      requireDenseClear(c.map, f.trajectory, o.vehicle_radius);
      CHECK(maxSpeed(f.trajectory) <= o.speed_factor * o.refinement.v_max * (1.0 + 1e-3));
      CHECK(denseYawRate(f.trajectory) <= o.yaw_rate_max * (1.0 + 1e-6));
      const real::FlatState end = f.trajectory.endState();
      CHECK((end.p_W - c.graph.node(goal).p_W).norm() < 1e-6);
      CHECK(end.v_W.norm() < 1e-6);
      CHECK(std::abs(real::wrapAngle(end.yaw - final_yaw)) < 1e-6);
      const real::GraphFlightResult g = real::planGraphFlight(c.map, c.graph, s, path, final_yaw, off);
      CHECK(g.method != GraphFlightMethod::SlowedThenRefined);
      if (g.status != GraphFlightStatus::Found) {
        ++only;  // braking to rest found no flight at all: the slowed one is the only flight
        continue;
      }
      CHECK(f.trajectory.endTime() <= g.trajectory.endTime());
      if (f.trajectory.endTime() < g.trajectory.endTime() - 1.0) ++sooner;
    }
  }
  // The option is not idle here: many of these flights slow down, and many arrive a second or
  // more before the stop and the turn in place would have let them.
  INFO(slowed << " slowed, " << sooner << " a second sooner, " << only << " the only flight");
  CHECK(slowed >= 100);
  CHECK(sooner >= 70);
}
