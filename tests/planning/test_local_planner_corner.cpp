// A corridor that turns a corner, approached at v_max: the Peacock fan with end headings along
// the chord (end_yaw_ratio 1) cannot turn far enough and reports Blocked; with arc-tangent end
// headings (end_yaw_ratio 2) the same bank grid finds a clear entry into the branch. Safety is
// checked independently of the planner by dense sampling against every non-Free voxel.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include <real/explorer/explorer_options.hpp>
#include <real/map/grid_map.hpp>
#include <real/planning/local_planner.hpp>
#include <real/trajectory/peacock_bank.hpp>

#include "fixtures.hpp"

using real::Aabb;
using real::GridMap;
using real::Occupancy;
using real::Vec3;

namespace {

constexpr double kWallX = 10.0;  ///< [m] the corridor along +x ends at this wall
constexpr double kWidth = 3.0;   ///< [m] corridor width (the maze's corridors are 3-4 m)

/// Everything Occupied except a corridor y in [-1.5, 1.5] along +x up to the wall and a branch
/// x in [7, 10] going +y: an L-shaped turn to the left, z in [0.3, 2.7].
GridMap corner() {
  GridMap map(Aabb{Vec3(0, -6, 0), Vec3(14, 12, 3)}, 0.3);
  map.fill(Occupancy::Occupied);
  map.setBox(Aabb{Vec3(0, -kWidth / 2, 0.3), Vec3(kWallX, kWidth / 2, 2.7)}, Occupancy::Free);
  map.setBox(Aabb{Vec3(kWallX - kWidth, -kWidth / 2, 0.3), Vec3(kWallX, 12, 2.7)}, Occupancy::Free);
  return map;
}

/// The Explorer's Peacock options (auto yaw spread for the ratio, wide second fan) at v_max,
/// with the yaw following the velocity (the paper's eq. 4) unless `heading` says otherwise.
real::PeacockOptions explorerPeacock(double end_yaw_ratio,
                                     real::HeadingMode heading = real::HeadingMode::FollowVelocity) {
  real::ExplorerOptions o;
  o.bounds = Aabb{Vec3(0, 0, 0), Vec3(24, 28, 3)};
  o.heading = heading;
  o.peacock.end_yaw_ratio = end_yaw_ratio;
  return o.resolved().peacock;
}

/// Every entry `plan` marked Clear keeps the 0.4 m radius from every Occupied and Unknown voxel
/// along its first step, sampled every 10 ms (real_test::denseBallFree, a brute-force scan).
void checkClearEntriesAreFree(const GridMap& map, const real::PlacedPeacockBank& placed,
                              const real::LocalPlanResult& plan) {
  for (int i = 0; i < placed.pitchCount(); ++i) {
    for (int j = 0; j < placed.yawCount(); ++j) {
      if (plan.state(i, j) != real::EntryState::Clear) continue;
      const auto& step = placed.firstStep_W(i, j);
      for (double t = 0.0; t <= step.duration(); t += 0.01) CHECK(real_test::denseBallFree(map, step.evaluate(t), 0.4));
    }
  }
}

real::FlatState cruising(double distance_to_wall) {
  real::FlatState s;
  s.p_W = Vec3(kWallX - distance_to_wall, 0.0, 1.5);
  s.v_W = Vec3(1.5, 0.0, 0.0);  // v_max along the corridor, heading along the velocity
  s.yaw = 0.0;
  s.time = 0.0;
  return s;
}

}  // namespace

TEST_CASE("Corridor corner at v_max with the yaw on the velocity: chord end headings are Blocked, arc end headings find a clear turn",
          "[planning][peacock]") {
  const GridMap map = corner();
  const real::LocalPlanner planner;  // default radius 0.4 m, yaw_rate_max 1 rad/s, as the Explorer
  const real::FrontierInViewQuery in_view = [] { return true; };
  // New frontier seen around the corner, in the branch.
  const std::vector<Vec3> f_new{Vec3(8.5, 2.5, 1.5), Vec3(8.5, 3.0, 1.5), Vec3(9.0, 2.5, 1.2)};
  // 3.0 and 3.25 m before the wall: measured, ratio 1 finds a clear entry only from 3.5 m on,
  // ratio 2 from 3.0 m on (the maze run's Blocked stops were 1-2.5 m from the wall ahead).
  const double distance = GENERATE(3.0, 3.25);
  const real::FlatState s = cruising(distance);

  const real::PeacockBank chord(explorerPeacock(1.0));
  const auto chord_plan = planner.plan(map, chord.placeFrom(s), f_new, in_view);
  CHECK(chord_plan.status == real::LocalPlanStatus::Blocked);
  CHECK_FALSE(chord_plan.chosen);

  const real::PeacockOptions arc_options = explorerPeacock(2.0);
  const real::PeacockBank arc(arc_options);
  const auto placed = arc.placeFrom(s);
  const auto arc_plan = planner.plan(map, placed, f_new, in_view);
  REQUIRE(arc_plan.status == real::LocalPlanStatus::Found);
  REQUIRE(arc_plan.chosen);
  const real::EntryIndex e = *arc_plan.chosen;
  // It turns into the branch: left (psi_j > 0), ending with a heading change of 2 psi_j, more
  // than the 0.3 rad the whole chord fan can turn.
  CHECK(arc.yaw(e.yaw) > 0.0);
  CHECK(std::abs(placed.endHeading(e.pitch, e.yaw) - 2.0 * arc.yaw(e.yaw)) < 1e-9);
  CHECK(placed.endHeading(e.pitch, e.yaw) > 0.3);

  // Safety, independent of the planner's sphere checks: the chosen first step, sampled every
  // 2 ms (<= 3 mm apart at <= 1.53 m/s: far below the 0.3 m voxel), keeps the 0.4 m radius
  // from every Occupied and Unknown voxel (real_test::denseBallFree, a brute-force voxel scan).
  // The bound is exact: the planner tests balls of
  // 0.4 m + sample reach, so no dense point may come closer than 0.4 m.
  const auto& seg = placed.firstStep_W(e.pitch, e.yaw);
  bool all_free = true;
  for (double t = 0.0; t <= seg.duration(); t += 0.002) all_free = all_free && real_test::denseBallFree(map, seg.evaluate(t), 0.4);
  CHECK(all_free);
  // And every other entry the planner marked Clear is clear by the same dense check.
  checkClearEntriesAreFree(map, placed, arc_plan);
}

TEST_CASE("Corridor corner at v_max with the leading yaw: the default chord fan turns into the branch",
          "[planning][peacock][lead]") {
  const GridMap map = corner();
  const real::LocalPlanner planner;
  const real::FrontierInViewQuery in_view = [] { return true; };
  const std::vector<Vec3> f_new{Vec3(8.5, 2.5, 1.5), Vec3(8.5, 3.0, 1.5), Vec3(9.0, 2.5, 1.2)};
  // 3.25 m before the wall, where the velocity-following chord fan above is Blocked (it finds
  // an entry from 3.5 m on; at 3.0 m the lead's chord fan is Blocked too).
  const double distance = 3.25;
  const real::FlatState s = cruising(distance);
  const real::PeacockOptions options = explorerPeacock(1.0, real::HeadingMode::Lead);
  REQUIRE(options.yaw_spread > 0.3);  // wider than the yaw rate allowed the paper's fan
  const real::PeacockBank bank(options);
  const auto placed = bank.placeFrom(s);
  const auto plan = planner.plan(map, placed, f_new, in_view);
  CAPTURE(distance);
  REQUIRE(plan.status == real::LocalPlanStatus::Found);
  REQUIRE(plan.chosen);
  CHECK(bank.yaw(plan.chosen->yaw) > 0.0);  // left, into the branch
  // The camera leads into the turn within the yaw-rate limit, from the yaw along the corridor.
  const real::Trajectory t = placed.firstStepTrajectory(plan.chosen->pitch, plan.chosen->yaw, 0.0);
  CHECK(t.sample(t.endTime()).yaw > 0.1);
  for (double u = 0.0; u <= t.endTime(); u += 0.01) CHECK(std::abs(t.sample(u).yaw_rate) <= options.yaw_rate_max);
  checkClearEntriesAreFree(map, placed, plan);
}
