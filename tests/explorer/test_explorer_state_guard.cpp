// What Explorer::plan() does with a state it cannot fly from: far beyond the vehicle's limits,
// or where the map says the vehicle cannot be.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <string>

#include <real/explorer.hpp>
#include <real/planning/trajectory_check.hpp>

#include "toy_host.hpp"

using real::ExplorerMode;
using real::FlatState;
using real::PlanStatus;
using real::Vec3;
using real::test::Box;
using real::test::ToyHost;
using real::test::ToyWorld;

namespace {

/// An 8 x 6 m room flown until the Explorer is in local exploration, and the state at its next
/// replanning point (a plan is due there, so a refused state is not merely "early").
struct Flown {
  ToyWorld world{real::Aabb{Vec3(0, 0, 0), Vec3(8, 6, 3)}, {Box{Vec3(5, 0, 0), Vec3(6, 4, 3)}}};
  real::Explorer explorer{real::test::toyOptions(world.room)};
  FlatState due;

  explicit Flown(double seconds) {
    ToyHost host{world, explorer};
    host.run(real::test::restAt(Vec3(2, 2, 1.5)), seconds);
    REQUIRE(!host.plans.empty());
    const double t = host.plans.back().result.next_plan_time;
    due = explorer.trajectory().sample(t);
    due.time = t;
  }
};

/// Everything plan() stores that a refused state must leave as it was.
struct Snapshot {
  ExplorerMode mode;
  double start, end;
  Vec3 end_W;
  std::size_t nodes;
  std::string reason;

  explicit Snapshot(const real::Explorer& e)
      : mode(e.mode()),
        start(e.trajectory().startTime()),
        end(e.trajectory().endTime()),
        end_W(e.trajectory().endState().p_W),
        nodes(e.graph().size()),
        reason(e.diagnostics().last_reason) {}

  bool operator==(const Snapshot& o) const {
    return mode == o.mode && start == o.start && end == o.end && end_W == o.end_W && nodes == o.nodes &&
           reason == o.reason;
  }
};

}  // namespace

TEST_CASE("A state far beyond the vehicle's limits is refused by name, and nothing changes",
          "[explorer][state]") {
  Flown f(12.0);
  REQUIRE(f.explorer.mode() == ExplorerMode::Local);
  const Snapshot before(f.explorer);
  const Vec3 x = Vec3::UnitX();
  // 1e5 m/s used to take 2.4 GB and 5.6 s of scoring a Peacock fan kilometres long, 1e6 m/s to
  // end in std::bad_alloc; the accelerations and jerk below produced fans as long.
  FlatState s = f.due;
  for (double speed : {1e5, 1e6, 1e300}) {
    s.v_W = speed * x;
    REQUIRE_THROWS_WITH(f.explorer.plan(s), Catch::Contains("Explorer.plan state.v_W has magnitude " + real::detail::toString(speed)) &&
                                                Catch::Contains("state_limits.speed_ratio 4 x v_max 1 = 4 m/s"));
  }
  s = f.due;
  s.a_W = 1e7 * x;
  REQUIRE_THROWS_WITH(f.explorer.plan(s), Catch::Contains("state.a_W has magnitude 1e+07") &&
                                              Catch::Contains("state_limits.max_acceleration 1000 m/s^2"));
  s = f.due;
  s.j_W = -1e9 * x;
  REQUIRE_THROWS_WITH(f.explorer.plan(s), Catch::Contains("state.j_W has magnitude 1e+09") &&
                                              Catch::Contains("state_limits.max_jerk 100000 m/s^3"));
  s = f.due;
  s.yaw_rate = -1e6;
  REQUIRE_THROWS_WITH(f.explorer.plan(s), Catch::Contains("state.yaw_rate has magnitude 1e+06") &&
                                              Catch::Contains("state_limits.yaw_rate_ratio 4 x yaw_rate_max 1 = 4 rad/s"));
  CHECK(Snapshot(f.explorer) == before);

  // Still usable, at the very time of the refused calls (they did not count as plans): the
  // plan from the true state hands out what the map allows.
  REQUIRE_NOTHROW(f.explorer.plan(f.due));
  CHECK(real::isTrajectoryClear(f.explorer.map(), f.explorer.trajectory().from(f.due.time),
                                f.explorer.options().vehicle_radius));
}

TEST_CASE("A state at the limits is planned from, and whatever it gets is clear", "[explorer][state]") {
  // At the limits (4 v_max, 1000 m/s^2, 1e5 m/s^3, 4 yaw_rate_max) the Peacock steps re-solved from the state
  // run far out of the room; the local planner's checks stay within the room's map and near
  // the start, so the plan's memory stays bounded (about 100 MB, 1 s here, against 2.4 GB at
  // 1e5 m/s before), and every step through unknown space is refused.
  Flown f(12.0);
  const real::StateLimitOptions& l = f.explorer.options().state_limits;
  FlatState s = f.due;
  s.v_W = Vec3(l.speed_ratio * f.explorer.options().v_max, 0, 0);
  s.a_W = Vec3(0, -l.max_acceleration, 0);
  s.j_W = Vec3(0, 0, l.max_jerk);
  s.yaw_rate = l.yaw_rate_ratio * f.explorer.options().yaw_rate_max;
  const real::PlanResult r = f.explorer.plan(s);
  if (r.status == PlanStatus::NewTrajectory) {
    CHECK(real::isTrajectoryClear(f.explorer.map(), f.explorer.trajectory().from(s.time),
                                  f.explorer.options().vehicle_radius));
  }
}

TEST_CASE("State limits are validated, each bad value named", "[explorer][options][state]") {
  const real::Aabb room{Vec3(0, 0, 0), Vec3(8, 6, 3)};
  real::ExplorerOptions o = real::test::toyOptions(room);
  o.state_limits.speed_ratio = 0.0;
  CHECK_THROWS_WITH(real::Explorer(o), Catch::Contains("ExplorerOptions.state_limits.speed_ratio must be > 0, got 0"));
  o = real::test::toyOptions(room);
  o.state_limits.max_acceleration = std::nan("");
  CHECK_THROWS_WITH(real::Explorer(o), Catch::Contains("ExplorerOptions.state_limits.max_acceleration must be > 0"));
  o = real::test::toyOptions(room);
  o.state_limits.yaw_rate_ratio = std::numeric_limits<double>::infinity();
  CHECK_THROWS_WITH(real::Explorer(o), Catch::Contains("ExplorerOptions.state_limits.yaw_rate_ratio must be > 0, got inf"));
  o = real::test::toyOptions(room);
  o.state_limits.max_jerk = -1.0;
  CHECK_THROWS_WITH(real::Explorer(o), Catch::Contains("ExplorerOptions.state_limits.max_jerk must be > 0, got -1"));
}

TEST_CASE("A state inside a wall, in unknown space or outside V gets no trajectory: it is refused by name",
          "[explorer][state]") {
  // By 60 s the face x = 5 of the solid box (x 5..6, y 0..4) is mapped. Each position below is
  // one no trajectory can leave with vehicle_radius clear; the Explorer used to hand out a turn
  // in place there (NewTrajectory), a trajectory inside the wall.
  Flown f(60.0);
  const real::OccupancyMap& map = f.explorer.map();
  const Vec3 in_face(5.05, 2, 1.5), inside(5.5, 2, 1.5), outside(50, 2, 1.5);
  REQUIRE(map.occupancy(map.voxelOf(in_face)) == real::Occupancy::Occupied);
  REQUIRE(map.occupancy(map.voxelOf(inside)) == real::Occupancy::Unknown);
  const Snapshot before(f.explorer);
  const auto at = [&](const Vec3& p_W, const Vec3& v_W) {
    FlatState s = real::test::restAt(p_W, f.due.yaw);
    s.v_W = v_W;
    s.time = f.due.time;
    return s;
  };
  CHECK_THROWS_WITH(f.explorer.plan(at(in_face, Vec3::Zero())),
                    Catch::Contains("Explorer.plan state.p_W (5.05, 2, 1.5) is in a voxel the map holds occupied"));
  CHECK_THROWS_WITH(f.explorer.plan(at(in_face, Vec3(1, 0, 0))), Catch::Contains("holds occupied"));
  CHECK_THROWS_WITH(f.explorer.plan(at(inside, Vec3::Zero())),
                    Catch::Contains("(5.5, 2, 1.5) is in a voxel the map holds unknown: no trajectory from there"));
  CHECK_THROWS_WITH(f.explorer.plan(at(outside, Vec3::Zero())),
                    Catch::Contains("(50, 2, 1.5) is outside the exploration volume"));
  // Of their own type, so a host can hold the vehicle on these and still stop on misuse.
  CHECK_THROWS_AS(f.explorer.plan(at(in_face, Vec3::Zero())), real::UnplannableState);
  CHECK_THROWS_AS(f.explorer.plan(at(inside, Vec3::Zero())), real::UnplannableState);
  CHECK_THROWS_AS(f.explorer.plan(at(outside, Vec3::Zero())), real::UnplannableState);
  FlatState fast = at(Vec3(2, 2, 1.5), Vec3(1e3, 0, 0));
  CHECK_THROWS_AS(f.explorer.plan(fast), real::UnplannableState);
  FlatState nan = at(Vec3(2, 2, 1.5), Vec3::Zero());
  nan.yaw = std::nan("");
  CHECK_THROWS(f.explorer.plan(nan));
  try {
    f.explorer.plan(nan);
  } catch (const real::UnplannableState&) {
    FAIL("a NaN state is misuse, not a state to hold on");
  } catch (const real::Error&) {
  }
  CHECK(Snapshot(f.explorer) == before);

  // A far-off state in known free space is a discontinuity (an estimator's jump), not an error:
  // the plan starts from it, and what it hands out is clear.
  FlatState jump = f.due;
  jump.p_W = Vec3(2, 2, 1.5);
  REQUIRE(map.occupancy(map.voxelOf(jump.p_W)) == real::Occupancy::Free);
  const real::PlanResult r = f.explorer.plan(jump);
  REQUIRE(r.status == PlanStatus::NewTrajectory);
  CHECK((f.explorer.trajectory().sample(jump.time).p_W - jump.p_W).norm() < 1e-9);
  CHECK(real::isTrajectoryClear(map, f.explorer.trajectory().from(jump.time), f.explorer.options().vehicle_radius));
}
