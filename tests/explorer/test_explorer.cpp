#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include <real/explorer.hpp>
#include <real/planning/trajectory_check.hpp>

#include "toy_host.hpp"

using real::ExplorerMode;
using real::Trigger;
using real::Vec3;
using real::test::Box;
using real::test::ToyHost;
using real::test::ToyWorld;

namespace {

real::ExplorerOptions optionsFor(const real::Aabb& bounds) { return real::test::toyOptions(bounds); }
using real::test::restAt;

// Every handed-out trajectory keeps the vehicle radius from every true surface. The map's
// occupied voxels cover the surfaces and unknown space is never entered, so the true distance
// may not fall below the radius (1e-6 for rounding of the sampled states).
void requireSafe(const ToyHost& host, double radius) { CHECK(host.min_clearance >= radius - 1e-6); }

}  // namespace

TEST_CASE("An enclosed empty room ends in Finished, safely", "[explorer]") {
  const ToyWorld world{real::Aabb{Vec3(0, 0, 0), Vec3(8, 6, 3)}, {}};
  real::Explorer explorer(optionsFor(world.room));
  ToyHost host{world, explorer};
  host.run(restAt(Vec3(2, 2, 1.5)), 400.0);
  REQUIRE(host.finished);
  CHECK(explorer.mode() == ExplorerMode::Finished);
  CHECK(host.sawMode(ExplorerMode::Local));
  // Nearly all of the room is known at the end (the corners the camera never sees are few).
  const double known = static_cast<double>(explorer.map().knownCount()) * std::pow(0.3, 3);
  CHECK(known > 0.9 * world.room.volume());
  requireSafe(host, explorer.options().vehicle_radius);
}

TEST_CASE("A host calling plan() at every step keeps what was handed out until it is due", "[explorer]") {
  // The 8 x 6 m room of the test above and the corridor of the one below, with plan() called
  // every 50 ms instead of at next_plan_time. A routine local plan (mode Local, no trigger)
  // must not replace the trajectory before its due time: early calls answer Unchanged, so a
  // turn in place is flown to its end and a Peacock step to its replanning point.
  for (const real::Aabb& room : {real::Aabb{Vec3(0, 0, 0), Vec3(8, 6, 3)}, real::Aabb{Vec3(0, 0, 0), Vec3(22, 3, 3)}}) {
    const ToyWorld world{room, {}};
    real::Explorer explorer(optionsFor(world.room));
    ToyHost host{world, explorer};
    host.plan_every_step = true;
    const Vec3 start = room.max.x() > 10 ? Vec3(11, 1.5, 1.5) : Vec3(2, 2, 1.5);
    host.run(restAt(start), 400.0);
    REQUIRE(host.finished);
    requireSafe(host, explorer.options().vehicle_radius);
    int early_replans = 0, unchanged = 0, routine = 0;
    for (std::size_t i = 1; i < host.plans.size(); ++i) {
      const real::PlanResult& r = host.plans[i].result;
      if (r.status == real::PlanStatus::Unchanged) ++unchanged;
      if (r.status != real::PlanStatus::NewTrajectory || r.mode != ExplorerMode::Local || r.trigger != Trigger::None) continue;
      ++routine;
      if (host.plans[i].t < host.plans[i - 1].result.next_plan_time - 1e-9) ++early_replans;
    }
    INFO("plans " << host.plans.size() << ", routine local plans " << routine << ", Unchanged " << unchanged);
    CHECK(routine > 0);
    CHECK(early_replans == 0);
    CHECK(unchanged > 4 * routine);  // most calls come early and are cheap
  }
}

TEST_CASE("A corridor dead end triggers global planning", "[explorer]") {
  // A 3 m wide corridor, 22 m long; the start sees 6 m each way after its turn in place.
  const ToyWorld world{real::Aabb{Vec3(0, 0, 0), Vec3(22, 3, 3)}, {}};
  real::Explorer explorer(optionsFor(world.room));
  ToyHost host{world, explorer};
  host.run(restAt(Vec3(11, 1.5, 1.5)), 400.0);
  CHECK(host.finished);
  CHECK(host.sawMode(ExplorerMode::Global));
  CHECK((host.sawTrigger(Trigger::DeadEnd) || host.sawTrigger(Trigger::CollisionAhead) ||
         host.sawTrigger(Trigger::Blocked)));
  requireSafe(host, explorer.options().vehicle_radius);
}

// Issue 7 asks for "a loop around a block triggers loop-closing when enabled". In this ring
// the vehicle explores both ways round and meets itself head-on, where eq. 7's yaw factor
// exp(-pi) stays below kappa, so no closure is selected: the enabled half only checks that the
// mode and the diagnostics agree (a scenario that forces a closure is still to be written).
TEST_CASE("Loop-closing never happens when disabled", "[explorer]") {
  // A square ring corridor, 3.5 m wide, around a 7 x 7 m block.
  const ToyWorld world{real::Aabb{Vec3(0, 0, 0), Vec3(14, 14, 3)}, {Box{Vec3(3.5, 3.5, 0), Vec3(10.5, 10.5, 3)}}};
  for (const bool enabled : {true, false}) {
    real::ExplorerOptions o = optionsFor(world.room);
    o.loop_closing = enabled;
    real::Explorer explorer(o);
    ToyHost host{world, explorer};
    host.run(restAt(Vec3(1.75, 1.75, 1.5)), 500.0);
    INFO("loop closing " << (enabled ? "on" : "off"));
    CHECK(host.sawMode(ExplorerMode::LoopClosing) == (explorer.diagnostics().loop_closures_started > 0));
    if (!enabled) CHECK_FALSE(host.sawMode(ExplorerMode::LoopClosing));
    requireSafe(host, o.vehicle_radius);
  }
}

TEST_CASE("Consecutive plans join continuously up to jerk and keep within v_max", "[explorer]") {
  const ToyWorld world{real::Aabb{Vec3(0, 0, 0), Vec3(22, 3, 3)}, {}};
  real::Explorer explorer(optionsFor(world.room));
  const double v_max = explorer.options().v_max;
  const real::PeacockOptions& peacock = explorer.options().peacock;
  // Record each new trajectory's start against the state it was planned from.
  double t = 0.0, next_plan = 0.0;
  real::FlatState state = restAt(Vec3(3, 1.5, 1.5));
  int new_plans = 0, local_plans = 0, frames = 0;
  double max_speed = 0.0, worst_local_ratio = 0.0;
  // The speed bound of the trajectory being flown (set at each new trajectory).
  double bound = std::numeric_limits<double>::infinity();
  for (; t < 60.0; t += 0.05) {
    if (frames <= static_cast<int>(t * 10.0 + 1e-9)) {
      const Eigen::Isometry3d T_WC = real::cameraPoseFromBody(state.p_W, state.yaw);
      explorer.integrate(world.render(explorer.options().camera, T_WC), T_WC, t);
      ++frames;
    }
    if (t >= next_plan - 1e-9) {
      state.time = t;
      const real::PlanResult r = explorer.plan(state);
      next_plan = r.next_plan_time;
      if (r.status == real::PlanStatus::Finished) break;
      if (r.status == real::PlanStatus::NewTrajectory) {
        ++new_plans;
        const real::FlatState s0 = explorer.trajectory().sample(t);
        // The new trajectory starts at the state it was given: p, v, a, j to 1e-6.
        CHECK((s0.p_W - state.p_W).norm() < 1e-6);
        CHECK((s0.v_W - state.v_W).norm() < 1e-6);
        CHECK((s0.a_W - state.a_W).norm() < 1e-6);
        CHECK((s0.j_W - state.j_W).norm() < 1e-5);
        // Local trajectories (first step, cruise, brake; turns; brakes) keep the bank's
        // rigorous bound, max(max_speed_ratio v_max, |v_start| + 0.01 m/s) (PeacockOptions::
        // speedLimitFrom): the first step is bounded by detail::speedBound, the cruise flies at
        // its end speed and the brake only slows down. Global flights keep speed_factor v_max,
        // by the same rigorous bound (planGraphFlight).
        const bool local = r.mode == real::ExplorerMode::Local;
        local_plans += local ? 1 : 0;
        bound = local ? peacock.speedLimitFrom(state.v_W.norm())
                      : explorer.options().flight.speed_factor * v_max;
      }
    }
    state = explorer.trajectory().sample(t + 0.05);
    max_speed = std::max(max_speed, state.v_W.norm());
    // Only rounding is allowed above either bound (1e-9 m/s): both are rigorous, not measured.
    CHECK(state.v_W.norm() <= bound + 1e-9);
    if (explorer.mode() == real::ExplorerMode::Local) worst_local_ratio = std::max(worst_local_ratio, state.v_W.norm() / v_max);
  }
  CHECK(new_plans > 5);
  CHECK(local_plans > 5);
  // The steps do reach v_max (the bound is not met by flying slowly). The Explorer before the
  // cruise after each step (ExplorerOptions::cruise_after_step), which flew marked steps too,
  // fails the checks above: with the stretch a plan 0.05 s late re-solved a step from the
  // brake's jerk and peaked at 1.60 v_max, without it the bent steps peaked at 1.11 v_max.
  CHECK(max_speed >= v_max - 1e-6);
  // Every local plan here starts at most at v_max (global flights in this corridor stay
  // below 1.01 v_max), so the whole local flight keeps max_speed_ratio v_max.
  INFO("fastest sample in local mode " << worst_local_ratio << " v_max");
  CHECK(worst_local_ratio <= peacock.max_speed_ratio + 1e-9);
}

TEST_CASE("The Explorer's Peacock fan keeps within max_speed_ratio v_max from every step end",
          "[explorer]") {
  // A local plan is due at the end of the first step being flown (replan_fraction 1), and the
  // cruise after the step makes that the start state even for a late host: v_max along the end
  // direction, no acceleration or jerk. The Explorer widens the fan beyond the bank's default
  // (up to 0.6 rad of yaw at low v_max), so the bound is checked on its resolved options, at
  // the speeds of Table II and the toy tests' 1 m/s, against dense samples (4001 instants;
  // the bound is rigorous, so 1e-12 m/s is rounding only).
  for (const double v_max : {0.75, 1.0, 1.5, 2.5}) {
    real::ExplorerOptions o = optionsFor(real::Aabb{Vec3(0, 0, 0), Vec3(10, 10, 3)});
    o.v_max = v_max;
    o.camera = real::ExplorerOptions().camera;
    const real::PeacockBank bank(o.resolved().peacock);
    for (int i = 0; i < bank.pitchCount(); ++i) {
      for (int j = 0; j < bank.yawCount(); ++j) {
        const real::PolynomialSegment<3>& step = bank.firstStep_B(i, j);
        const double T = step.duration();
        real::FlatState end;
        end.p_W = step.evaluate(T);
        end.v_W = step.evaluate(T, 1);
        end.yaw = std::atan2(end.v_W.y(), end.v_W.x());
        const real::PlacedPeacockBank placed = bank.placeFrom(end);
        REQUIRE(placed.speedLimit() == Approx(bank.options().max_speed_ratio * v_max));
        for (int a = 0; a < bank.pitchCount(); ++a) {
          for (int b = 0; b < bank.yawCount(); ++b) {
            INFO("v_max " << v_max << ", from the end of (" << i << ", " << j << "), entry (" << a << ", " << b << ")");
            CHECK(placed.firstStepWithinSpeedBound(a, b));
            const real::PolynomialSegment<3>& next = placed.firstStep_W(a, b);
            double dense = 0.0;
            for (int k = 0; k <= 4000; ++k) dense = std::max(dense, next.evaluate(next.duration() * k / 4000.0, 1).norm());
            CHECK(dense <= placed.speedLimit() + 1e-12);
          }
        }
      }
    }
  }
}

TEST_CASE("Bad input is rejected with a clear error and leaves the Explorer usable", "[explorer]") {
  const ToyWorld world{real::Aabb{Vec3(0, 0, 0), Vec3(8, 6, 3)}, {}};
  real::ExplorerOptions bad = optionsFor(world.room);
  bad.v_max = -1.0;
  REQUIRE_THROWS_WITH(real::Explorer(bad), Catch::Contains("v_max"));
  real::ExplorerOptions no_cruise = optionsFor(world.room);
  no_cruise.cruise_after_step = -0.1;
  REQUIRE_THROWS_WITH(real::Explorer(no_cruise), Catch::Contains("ExplorerOptions.cruise_after_step must be >= 0, got -0.1"));
  real::ExplorerOptions bad_abort = optionsFor(world.room);
  bad_abort.abort_back_min_cells = -1;
  REQUIRE_THROWS_WITH(real::Explorer(bad_abort), Catch::Contains("ExplorerOptions.abort_back_min_cells must be >= 0, got -1"));
  real::ExplorerOptions no_bounds = optionsFor(world.room);
  no_bounds.bounds = real::Aabb{};
  REQUIRE_THROWS_WITH(real::Explorer(no_bounds), Catch::Contains("bounds"));

  real::Explorer explorer(optionsFor(world.room));
  real::FlatState s = restAt(Vec3(2, 2, 1.5));
  s.time = 1.0;
  const Eigen::Isometry3d T_WC = real::cameraPoseFromBody(s.p_W, s.yaw);
  explorer.integrate(world.render(explorer.options().camera, T_WC), T_WC, 1.0);
  real::FlatState nan_state = s;
  nan_state.v_W.x() = std::nan("");
  REQUIRE_THROWS_WITH(explorer.plan(nan_state), Catch::Contains("v_W must be finite"));
  REQUIRE_NOTHROW(explorer.plan(s));
  real::FlatState earlier = s;
  earlier.time = 0.5;
  REQUIRE_THROWS_WITH(explorer.plan(earlier), Catch::Contains("must not go backwards"));
  Eigen::Isometry3d bad_pose = T_WC;
  bad_pose.translation().x() = std::numeric_limits<double>::infinity();
  REQUIRE_THROWS(explorer.integrate(world.render(explorer.options().camera, T_WC), bad_pose, 1.1));
  // Still usable: a later plan works and its trajectory is clear in the map.
  s.time = 1.2;
  REQUIRE_NOTHROW(explorer.plan(s));
  CHECK(real::isTrajectoryClear(explorer.map(), explorer.trajectory(), explorer.options().vehicle_radius));
}

TEST_CASE("A start inside an obstacle is an error naming the start", "[explorer]") {
  const ToyWorld world{real::Aabb{Vec3(0, 0, 0), Vec3(8, 6, 3)}, {Box{Vec3(1, 1, 0), Vec3(3, 3, 3)}}};
  real::Explorer explorer(optionsFor(world.room));
  const real::FlatState s = restAt(Vec3(1.2, 2, 1.5));  // 0.2 m behind the face x = 1
  const Eigen::Isometry3d T_WC = real::cameraPoseFromBody(Vec3(0.3, 2, 1.5), 0.0);
  explorer.integrate(world.render(explorer.options().camera, T_WC), T_WC, 0.0);
  // The box's face x = 1 is seen from outside; the start lies 0.2 m inside the box. The
  // take-off ball is only declared free where the map is unknown, so the occupied face voxels
  // inside the ball remain and the start is rejected.
  REQUIRE_THROWS_WITH(explorer.plan(s), Catch::Contains("inside an obstacle"));
}

TEST_CASE("Recovery options are validated, each bad value named", "[explorer][options]") {
  const real::Aabb room{Vec3(0, 0, 0), Vec3(8, 6, 3)};
  const auto rejects = [&](auto&& set, const std::string& message) {
    real::ExplorerOptions o = optionsFor(room);
    set(o.recovery);
    CHECK_THROWS_WITH(real::Explorer(o), Catch::Contains(message));
  };
  rejects([](real::RecoveryOptions& r) { r.turns_before_global = -1; },
          "ExplorerOptions.recovery.turns_before_global must be >= 0, got -1");
  rejects([](real::RecoveryOptions& r) { r.turn_headings = 1; }, "ExplorerOptions.recovery.turn_headings must be >= 2, got 1");
  rejects([](real::RecoveryOptions& r) { r.wait_turn = 0.0; }, "ExplorerOptions.recovery.wait_turn must be non-zero");
  rejects([](real::RecoveryOptions& r) { r.wait_turn = std::nan(""); }, "ExplorerOptions.recovery.wait_turn");
  rejects([](real::RecoveryOptions& r) { r.max_hold_turn = -0.5; }, "ExplorerOptions.recovery.max_hold_turn must be >= 0 rad, got -0.5");
  rejects([](real::RecoveryOptions& r) { r.max_hold_turn = std::nan(""); }, "ExplorerOptions.recovery.max_hold_turn");
  rejects([](real::RecoveryOptions& r) { r.escape_margin = -0.01; }, "ExplorerOptions.recovery.escape_margin must be >= 0");
  rejects([](real::RecoveryOptions& r) { r.graph_repairs = -2; }, "ExplorerOptions.recovery.graph_repairs must be >= 0, got -2");
  rejects([](real::RecoveryOptions& r) { r.same_cluster_distance = 0.0; },
          "ExplorerOptions.recovery.same_cluster_distance must be > 0");
  rejects([](real::RecoveryOptions& r) { r.bridge_join_distance = -1.0; },
          "ExplorerOptions.recovery.bridge_join_distance must be > 0");
  real::ExplorerOptions sight = optionsFor(room);
  sight.cluster_sight_points = 0;
  CHECK_THROWS_WITH(real::Explorer(sight), Catch::Contains("ExplorerOptions.cluster_sight_points must be >= 1, got 0"));
}

TEST_CASE("With the yaw following the velocity, the default fan is the widest that keeps the yaw rate",
          "[explorer][options]") {
  const real::Aabb room{Vec3(0, 0, 0), Vec3(8, 6, 3)};
  for (double v : {0.75, 1.5, 2.5, 3.5}) {
    real::ExplorerOptions o = optionsFor(room);
    o.heading = real::HeadingMode::FollowVelocity;
    o.v_max = v;
    const real::PeacockOptions p = o.resolved().peacock;
    CAPTURE(v, p.yaw_spread);
    CHECK(p.outermostYawRate() <= p.yaw_rate_max);
    CHECK(p.yaw_spread <= 0.5 * p.fov_horizontal);
    // One 0.05 rad step wider breaks the limit (or the 0.6 rad cap is reached).
    if (p.yaw_spread < 0.6 - 1e-9) {
      real::PeacockOptions wider = p;
      wider.yaw_spread += 0.05;
      CHECK((wider.outermostYawRate() > wider.yaw_rate_max || wider.yaw_spread > 0.5 * wider.fov_horizontal));
    }
    REQUIRE_NOTHROW(p.validate());
  }
}

TEST_CASE("With the leading yaw (the default), the fan spans kLeadYawSpread within half the FoV at any speed",
          "[explorer][options]") {
  const real::Aabb room{Vec3(0, 0, 0), Vec3(8, 6, 3)};
  for (double v : {0.75, 1.5, 2.5, 3.5}) {
    real::ExplorerOptions o = optionsFor(room);
    REQUIRE(o.heading == real::HeadingMode::Lead);
    o.v_max = v;
    const real::PeacockOptions p = o.resolved().peacock;
    CAPTURE(v);
    CHECK(p.heading == real::HeadingMode::Lead);
    CHECK(p.yaw_spread == Approx(real::ExplorerOptions::kLeadYawSpread));
    CHECK(p.yaw_acceleration_max == o.yaw_acceleration_max);
    REQUIRE_NOTHROW(p.validate());
  }
  real::ExplorerOptions narrow = optionsFor(room);
  narrow.camera = real::PinholeCamera::fromFov(0.8, 0.6, 160, 120, 6.0);
  CHECK(narrow.resolved().peacock.yaw_spread == Approx(0.4));
  // pair_within_view: half the vertical FoV, less the optical axis' pitch; a limit set is kept.
  narrow.pair_within_view = true;
  REQUIRE(narrow.resolved().global.sight_elevation_limit);
  CHECK(*narrow.resolved().global.sight_elevation_limit == Approx(0.3));
  real::ExplorerOptions pitched = narrow;
  pitched.T_BC.linear() = Eigen::AngleAxisd(0.2, Vec3::UnitY()).toRotationMatrix() * pitched.T_BC.linear();
  CHECK(*pitched.resolved().global.sight_elevation_limit == Approx(0.1));
  pitched.global.sight_elevation_limit = 0.5;
  CHECK(*pitched.resolved().global.sight_elevation_limit == 0.5);
  narrow.pair_within_view = false;
  CHECK(!narrow.resolved().global.sight_elevation_limit);
  real::ExplorerOptions clash = optionsFor(room);
  clash.heading = real::HeadingMode::FollowVelocity;
  clash.peacock.heading = real::HeadingMode::Lead;
  CHECK_THROWS_WITH(real::Explorer(clash), Catch::Contains("ExplorerOptions.peacock.heading"));
}

TEST_CASE("A module field the Explorer sets from a vehicle-wide value is not silently replaced",
          "[explorer][options]") {
  const real::Aabb room{Vec3(0, 0, 0), Vec3(8, 6, 3)};
  real::ExplorerOptions o = optionsFor(room);
  o.local.vehicle_radius = 0.55;  // the user meant the vehicle radius
  CHECK_THROWS_WITH(real::Explorer(o), Catch::Contains("ExplorerOptions.local.vehicle_radius is 0.55") &&
                                           Catch::Contains("set vehicle_radius instead"));
  o.local.vehicle_radius = o.vehicle_radius;  // the same value is no conflict
  CHECK_NOTHROW(real::Explorer(o));
  real::ExplorerOptions fast = optionsFor(room);
  fast.peacock.v_max = 2.5;
  CHECK_THROWS_WITH(real::Explorer(fast), Catch::Contains("ExplorerOptions.peacock.v_max is 2.5"));
  // What resolved() wrote is accepted back: the options of a running Explorer build another.
  real::Explorer first(optionsFor(room));
  CHECK_NOTHROW(real::Explorer(first.options()));
}
