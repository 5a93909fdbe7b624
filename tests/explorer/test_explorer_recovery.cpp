// The Explorer's recoveries: what happens when the map changes under a vehicle at rest.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <real/explorer.hpp>
#include <real/planning/escape.hpp>
#include <real/planning/trajectory_check.hpp>
#include <real/trajectory/braking.hpp>

#include "toy_host.hpp"

using real::ExplorerMode;
using real::PlanStatus;
using real::Vec3;
using real::VoxelIndex;
using real::test::Box;
using real::test::ToyHost;
using real::test::ToyWorld;

TEST_CASE("A voxel turning occupied inside the ball of a vehicle at rest leads to an escape, not Finished",
          "[explorer][escape]") {
  const ToyWorld world{real::Aabb{Vec3(0, 0, 0), Vec3(8, 6, 3)}, {}};
  real::ExplorerOptions o;
  o.bounds = world.room;
  o.v_max = 1.0;
  o.camera = real::PinholeCamera::fromFov(M_PI / 2, 67.5 * M_PI / 180, 48, 36, 6.0);
  o.map.clear_no_return = true;
  real::Explorer explorer(o);
  ToyHost host{world, explorer};
  real::FlatState s;
  s.p_W = Vec3(3.05, 3.05, 1.35);
  // Fly the start-up turn in place only: stop just before its end.
  host.run(s, 0.05);
  REQUIRE(host.plans.size() == 1);
  REQUIRE(host.plans[0].result.mode == ExplorerMode::Startup);
  const double t_end = host.plans[0].result.next_plan_time;
  host.run(explorer.trajectory().sample(0.1), t_end - 0.2);
  REQUIRE(explorer.mode() == ExplorerMode::Startup);
  real::FlatState rest = explorer.trajectory().sample(t_end);
  rest.time = t_end;
  REQUIRE(explorer.map().isSphereFree(rest.p_W, o.vehicle_radius));

  // A return lands in voxel (11, 10, 4) (x 3.3..3.6), 0.25 m from the vehicle: inside its 0.4 m
  // ball. Repeated until the map calls it occupied (as a wall end seen again would).
  const VoxelIndex v(11, 10, 4);
  const Vec3 hit = explorer.map().centerOf(v);
  for (int k = 0; k < 20 && explorer.map().occupancy(v) != real::Occupancy::Occupied; ++k) {
    explorer.integrate(std::vector<Vec3>{hit}, rest.p_W, t_end - 0.1 + 0.001 * k);
  }
  REQUIRE(explorer.map().occupancy(v) == real::Occupancy::Occupied);
  REQUIRE_FALSE(explorer.map().isSphereFree(rest.p_W, o.vehicle_radius));
  const double c0 = real::clearanceAt(explorer.map(), rest.p_W, o.vehicle_radius);

  const real::PlanResult r = explorer.plan(rest);
  // Without the escape the plan found no clear entry, no graph node joinable from here, and
  // reported Finished with frontier left all around.
  REQUIRE(r.status == PlanStatus::NewTrajectory);
  REQUIRE(r.mode == ExplorerMode::Local);
  REQUIRE(explorer.diagnostics().escapes == 1);
  const real::Trajectory& t = explorer.trajectory();
  REQUIRE((t.sample(t.startTime()).p_W - rest.p_W).norm() < 1e-9);
  REQUIRE((t.sample(t.endTime()).p_W - rest.p_W).norm() >= real::EscapeOptions{}.step - 1e-9);  // it moves
  // The escape keeps at least the start's clearance all along and ends with the ball free.
  for (int k = 0; k <= 200; ++k) {
    const Vec3 p = t.sample(t.startTime() + (t.endTime() - t.startTime()) * k / 200.0).p_W;
    REQUIRE(real::clearanceAt(explorer.map(), p, 1.0) >= 0.999 * c0 - 1e-9);
  }
  REQUIRE(explorer.map().isSphereFree(t.sample(t.endTime()).p_W, o.vehicle_radius));
}

TEST_CASE("A moving vehicle from which nothing is clear brakes along its motion instead of hovering in no time",
          "[explorer][recovery]") {
  const ToyWorld world{real::Aabb{Vec3(0, 0, 0), Vec3(10, 6, 3)}, {}};
  real::ExplorerOptions o = real::test::toyOptions(world.room);
  real::Explorer explorer(o);
  ToyHost host{world, explorer};
  host.run(real::test::restAt(Vec3(2.0, 3.0, 1.35)), 11.0);
  REQUIRE_FALSE(host.finished);
  // The first instant after the run at which the vehicle flies a local step at speed.
  const real::Trajectory flying = explorer.trajectory();
  const double t_run = host.flown.back().time;
  real::FlatState s;
  bool found = false;
  for (double t = t_run + 0.05; t < flying.endTime() && !found; t += 0.01) {
    s = flying.sample(t);
    s.time = t;
    found = explorer.mode() == ExplorerMode::Local && s.v_W.norm() > 0.5;
  }
  INFO("mode " << toString(explorer.mode()) << " t " << t_run << " to " << flying.endTime());
  REQUIRE(found);
  // A voxel beside the motion whose box lies between the vehicle radius and the trajectory
  // check's radius from the vehicle, free until now.
  const real::OccupancyMap& map = explorer.map();
  const double res = map.resolution();
  const double r_check = real::clearanceRadius(o.vehicle_radius, 0.1);
  const VoxelIndex c = map.voxelOf(s.p_W);
  std::optional<VoxelIndex> wall;
  for (int dx = -3; dx <= 3 && !wall; ++dx) {
    for (int dy = -3; dy <= 3 && !wall; ++dy) {
      for (int dz = -3; dz <= 3 && !wall; ++dz) {
        const VoxelIndex v = c + VoxelIndex(dx, dy, dz);
        const Vec3 lo = map.centerOf(v) - Vec3::Constant(0.5 * res);
        const double d = real::detail::distancePointBox(s.p_W, lo, lo + Vec3::Constant(res));
        const Vec3 dir = (map.centerOf(v) - s.p_W).normalized();
        if (d > o.vehicle_radius + 0.005 && d < r_check - 0.005 && std::abs(dir.dot(s.v_W.normalized())) < 0.5 &&
            map.occupancy(v) == real::Occupancy::Free) {
          wall = v;
        }
      }
    }
  }
  REQUIRE(wall);
  for (int k = 0; k < 20 && map.occupancy(*wall) != real::Occupancy::Occupied; ++k) {
    explorer.integrate(std::vector<Vec3>{map.centerOf(*wall)}, s.p_W, s.time - 0.02 + 0.0005 * k);
  }
  REQUIRE(map.occupancy(*wall) == real::Occupancy::Occupied);
  REQUIRE(map.isSphereFree(s.p_W, o.vehicle_radius));
  REQUIRE_FALSE(map.isSphereFree(s.p_W, r_check));

  const real::PlanResult r = explorer.plan(s);
  REQUIRE(r.status == PlanStatus::NewTrajectory);
  CHECK(explorer.diagnostics().unchecked_stops == 1);
  // Continuous with the state it was planned from (a hover here stopped 0.5+ m/s in no time),
  // straight along the motion, and at rest within the brake's stop distance.
  const real::Trajectory& t = explorer.trajectory();
  const real::FlatState start = t.sample(s.time);
  CHECK((start.p_W - s.p_W).norm() < 1e-9);
  CHECK((start.v_W - s.v_W).norm() < 1e-6);
  const real::FlatState end = t.endState();
  CHECK(real::isAtRest(end));
  const double stop = (end.p_W - s.p_W).norm();
  CHECK(stop > 0.0);
  CHECK(stop <= s.v_W.squaredNorm() / (2.0 * real::BrakingOptions{}.deceleration) + 1e-6);  // the nominal brake or a harder one
  CHECK((end.p_W - s.p_W).normalized().dot(s.v_W.normalized()) > 0.99);
  // The wall is beside the motion, so the stop keeps the vehicle's own ball free all along.
  for (int k = 0; k <= 100; ++k) {
    const double tk = t.startTime() + (t.endTime() - t.startTime()) * k / 100.0;
    REQUIRE(map.isSphereFree(t.sample(tk).p_W, o.vehicle_radius));
  }
}

TEST_CASE("With turn_in_flight a vehicle at rest facing a wall flies towards open space, turning on the way",
          "[explorer][recovery]") {
  // At rest 1 m from the wall x = 0, facing it, after the start-up turn has mapped the room.
  const ToyWorld world{real::Aabb{Vec3(0, 0, 0), Vec3(10, 6, 3)}, {}};
  for (const bool in_flight : {false, true}) {
    real::ExplorerOptions o = real::test::toyOptions(world.room);
    o.recovery.turn_in_flight = in_flight;
    real::Explorer explorer(o);
    std::vector<std::string> lines;
    explorer.setLogCallback([&lines](const std::string& l) { lines.push_back(l); });
    ToyHost host{world, explorer};
    host.run(real::test::restAt(Vec3(1.0, 3.0, 1.35), M_PI), 9.0);
    // The first plan after the start-up turn.
    const real::test::PlanRecord* after = nullptr;
    for (std::size_t k = 1; k < host.plans.size() && !after; ++k) {
      if (host.plans[k - 1].result.mode == ExplorerMode::Startup && host.plans[k].result.mode != ExplorerMode::Startup) {
        after = &host.plans[k];
      }
    }
    REQUIRE(after);
    INFO("turn_in_flight " << in_flight << ", plan at t " << after->t);
    REQUIRE(after->result.status == PlanStatus::NewTrajectory);
    REQUIRE(real::isAtRest(after->state));
    const real::Trajectory& t = after->trajectory;
    const real::FlatState start = t.sample(after->t);
    CHECK(std::abs(real::wrapAngle(start.yaw - after->state.yaw)) < 1e-9);
    CHECK(std::abs(start.yaw_rate) < 1e-9);
    const double moved = (t.sample(after->t + 2.5).p_W - after->state.p_W).norm();
    if (in_flight) {
      // A step away from the wall, the camera turning from the wall towards it.
      CHECK(std::any_of(lines.begin(), lines.end(),
                        [](const std::string& l) { return l.find("flying towards open space") != std::string::npos; }));
      CHECK(moved > 0.1);
      CHECK(t.sample(after->t + 2.5).p_W.x() > after->state.p_W.x());
      CHECK(std::abs(real::wrapAngle(t.sample(after->t + 2.5).yaw - after->state.yaw)) > 0.1);
      CHECK(real::isTrajectoryClear(explorer.map(), t.from(after->t), o.vehicle_radius));
    } else {
      CHECK(moved < 1e-9);  // the turn in place
    }
  }
  real::ExplorerOptions follow = real::test::toyOptions(world.room);
  follow.heading = real::HeadingMode::FollowVelocity;
  follow.recovery.turn_in_flight = true;
  CHECK_THROWS_WITH(follow.validate(), Catch::Contains("ExplorerOptions.recovery.turn_in_flight needs heading lead"));
}

TEST_CASE("turn_min_frontier keeps the turn towards open space where frontier is near and skips it elsewhere",
          "[explorer][recovery]") {
  // At rest 1 m from the wall x = 0, facing it, after the start-up turn: the room's far end
  // (9 m away) is beyond r_max = 6 m, so frontier lies behind the vehicle, and a step towards
  // it is clear only at another heading (the fan facing the wall has no clear entry).
  const ToyWorld world{real::Aabb{Vec3(0, 0, 0), Vec3(10, 6, 3)}, {}};
  const auto firstPlanAfterStartup = [&](int min_cells, std::vector<std::string>& lines, std::size_t& frontier_near) {
    real::ExplorerOptions o = real::test::toyOptions(world.room);
    o.recovery.turn_min_frontier = min_cells;
    real::Explorer explorer(o);
    explorer.setLogCallback([&lines](const std::string& l) { lines.push_back(l); });
    ToyHost host{world, explorer};
    std::optional<real::test::PlanRecord> after;
    host.on_plan = [&](const real::test::PlanRecord& r) {
      if (after || host.plans.empty() || host.plans.back().result.mode != ExplorerMode::Startup ||
          r.result.mode == ExplorerMode::Startup) {
        return;
      }
      after = r;
      frontier_near = 0;
      for (const Vec3& c : explorer.frontierCells()) {
        if ((c - r.state.p_W).norm() <= o.max_range) ++frontier_near;
      }
      lines.push_back("--- first plan after start-up");
    };
    host.run(real::test::restAt(Vec3(1.0, 3.0, 1.35), M_PI), 9.0);
    REQUIRE(after);
    return *after;
  };
  const auto after = [](const std::vector<std::string>& lines, const char* what) {
    const auto mark = std::find(lines.begin(), lines.end(), "--- first plan after start-up");
    return std::any_of(lines.begin(), mark, [&](const std::string& l) { return l.find(what) != std::string::npos; });
  };
  std::vector<std::string> any_lines, one_lines, many_lines;
  std::size_t near_any = 0, near_one = 0, near_many = 0;
  const real::test::PlanRecord any = firstPlanAfterStartup(0, any_lines, near_any);
  const real::test::PlanRecord one = firstPlanAfterStartup(1, one_lines, near_one);
  REQUIRE(near_one > 0);
  // 0 (the default) and 1 turn in place there: frontier is near.
  CHECK(after(any_lines, "turning in place towards open space"));
  CHECK(after(one_lines, "turning in place towards open space"));
  CHECK((any.trajectory.sample(any.t + 2.0).p_W - any.state.p_W).norm() < 1e-9);
  CHECK((one.trajectory.sample(one.t + 2.0).p_W - one.state.p_W).norm() < 1e-9);
  // More cells than lie within r_max at all: no heading is worth the turn, the global
  // planner is asked at once.
  const int more = static_cast<int>(near_one) + 1;
  const real::test::PlanRecord many = firstPlanAfterStartup(more, many_lines, near_many);
  CHECK_FALSE(after(many_lines, "turning in place towards open space"));
  CHECK(after(many_lines, "local exploration stopped"));
  real::ExplorerOptions bad = real::test::toyOptions(world.room);
  bad.recovery.turn_min_frontier = -1;
  CHECK_THROWS_WITH(bad.validate(), "ExplorerOptions.recovery.turn_min_frontier must be >= 0, got -1");
}

TEST_CASE("A vehicle walled in turns in place at most max_hold_turn while it waits", "[explorer]") {
  // A 4 x 4 m cell with a 0.3 m slit in its east wall: through it the camera sees the room
  // beyond, frontier the vehicle (radius 0.4 m) cannot reach, so the Explorer holds and looks
  // again, again and again. Under drift every turn in place moves the estimate (yawing is what
  // makes a visual estimator drift, III.G), so the turns while waiting are bounded: once
  // max_hold_turn is turned in a row, the vehicle hovers facing where it is.
  const ToyWorld world{real::Aabb{Vec3(0, 0, 0), Vec3(12, 6, 3)},
                       {Box{Vec3(0.7, 0.7, 0), Vec3(1.0, 5.3, 3)}, Box{Vec3(0.7, 0.7, 0), Vec3(5.3, 1.0, 3)},
                        Box{Vec3(0.7, 5.0, 0), Vec3(5.3, 5.3, 3)}, Box{Vec3(5.0, 0.7, 0), Vec3(5.3, 2.85, 3)},
                        Box{Vec3(5.0, 3.15, 0), Vec3(5.3, 5.3, 3)}}};
  for (const double bound : {2.0 * M_PI, 1e9}) {
    INFO("max_hold_turn " << bound);
    real::ExplorerOptions o = real::test::toyOptions(world.room);
    o.recovery.max_hold_turn = bound;
    real::Explorer explorer(o);
    ToyHost host{world, explorer};
    host.run(real::test::restAt(Vec3(3, 3, 1.5)), 240.0);
    // Yaw turned in place (below 5 cm/s) over the last 120 s, once the cell is explored.
    double turned = 0.0;
    for (std::size_t k = 1; k < host.flown.size(); ++k) {
      if (host.flown[k].time < 120.0 || host.flown[k].v_W.norm() > 0.05) continue;
      turned += std::abs(real::wrapAngle(host.flown[k].yaw - host.flown[k - 1].yaw));
    }
    CHECK_FALSE(host.finished);  // frontier is left: not "complete"
    CHECK(host.min_clearance >= o.vehicle_radius - 1e-6);
    if (bound < 1e6) {
      CHECK(turned <= bound + o.recovery.wait_turn + 1e-6);
    } else {
      CHECK(turned > 4.0 * M_PI);  // without the bound it keeps turning
    }
  }
}

namespace {

/// An L of 2.4 m wide corridors in a 10 x 8 m room: east along y = 2, then north along
/// x = 6.8 from its end wall at x = 8.
ToyWorld cornerWorld() {
  return ToyWorld{real::Aabb{Vec3(0, 0, 0), Vec3(10, 8, 3)},
                  {Box{Vec3(0, 0, 0), Vec3(10, 0.8, 3)}, Box{Vec3(0, 0, 0), Vec3(0.8, 8, 3)},
                   Box{Vec3(8.0, 0, 0), Vec3(10, 8, 3)}, Box{Vec3(0, 7.2, 0), Vec3(10, 8, 3)},
                   Box{Vec3(0, 3.2, 0), Vec3(5.6, 8, 3)}}};
}

}  // namespace

TEST_CASE("At a corner with new frontier in view and no clear step, the vehicle moves towards the frontier",
          "[explorer][recovery]") {
  const ToyWorld world = cornerWorld();
  for (const bool approach : {true, false}) {
    INFO("approach_frontier " << approach);
    real::ExplorerOptions o = real::test::toyOptions(world.room);
    o.recovery.approach_frontier = approach;
    real::Explorer explorer(o);
    // The trajectory handed out when the Explorer says it approaches, with the cell it heads for.
    std::vector<std::pair<real::Trajectory, Vec3>> moves;
    explorer.setLogCallback([&](const std::string& line) {
      const auto at = line.find("approaching new frontier: ");
      if (at == std::string::npos) return;
      Vec3 cell;
      REQUIRE(std::sscanf(line.c_str() + line.find("towards (", at), "towards (%lf, %lf, %lf)", &cell.x(), &cell.y(),
                          &cell.z()) == 3);
      moves.emplace_back(explorer.trajectory(), cell);
    });
    ToyHost host{world, explorer};
    host.run(real::test::restAt(Vec3(1.8, 2.0, 1.5)), 120.0);
    CHECK(host.min_clearance >= o.vehicle_radius - 1e-6);
    CHECK(static_cast<int>(moves.size()) == explorer.diagnostics().approaches);
    if (!approach) {
      CHECK(moves.empty());
      continue;
    }
    REQUIRE_FALSE(moves.empty());
    // Each is a straight move at the vehicle's height from rest to rest, at least
    // approach_min_length and at most a step long, towards the cell and no nearer to it than
    // approach_standoff, clear like every trajectory handed out.
    const real::ExplorerOptions r = o.resolved();
    for (const auto& [t, cell] : moves) {
      const Vec3 a = t.sample(t.startTime()).p_W, b = t.sample(t.endTime()).p_W;
      const Vec3 d = b - a;
      CHECK(d.norm() >= r.recovery.approach_min_length - 1e-9);
      CHECK(d.norm() <= r.peacock.trajectory_length + 1e-9);
      CHECK(std::abs(d.z()) < 1e-9);
      CHECK(std::abs(cell.z() - a.z()) < 1e-3);  // the cell's heading at the vehicle's height
      CHECK((cell - b).norm() < (cell - a).norm() - d.norm() + 1e-3);  // straight at the cell
      CHECK((cell - b).norm() >= r.recovery.approach_standoff - 1e-3);
      CHECK(t.sample(t.startTime()).v_W.norm() < 1e-9);
      CHECK(t.sample(t.endTime()).v_W.norm() < 1e-9);
      for (int k = 0; k <= 100; ++k) {
        const Vec3 q = t.sample(t.startTime() + (t.endTime() - t.startTime()) * k / 100.0).p_W;
        CHECK((q - a).cross(d).norm() <= 1e-6 * d.norm());
      }
      CHECK(real::isTrajectoryClear(explorer.map(), t, o.vehicle_radius));
    }
  }
}

TEST_CASE("Approach options are validated by name", "[explorer][recovery]") {
  real::ExplorerOptions o = real::test::toyOptions(cornerWorld().room);
  o.recovery.approaches_before_turn = -1;
  CHECK_THROWS_WITH(o.validate(), "ExplorerOptions.recovery.approaches_before_turn must be >= 0, got -1");
  o = real::test::toyOptions(cornerWorld().room);
  o.recovery.approach_min_length = 0.0;
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("ExplorerOptions.recovery.approach_min_length"));
  o = real::test::toyOptions(cornerWorld().room);
  o.recovery.approach_standoff = -0.5;
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("ExplorerOptions.recovery.approach_standoff"));
}

namespace {

/// Voxels of `map` inside its bounds that are not Unknown.
std::size_t knownVoxels(const real::OccupancyMap& map) {
  const real::Aabb& b = map.bounds();
  const double res = map.resolution();
  std::size_t known = 0;
  for (double z = b.min.z() + 0.5 * res; z < b.max.z(); z += res)
    for (double y = b.min.y() + 0.5 * res; y < b.max.y(); y += res)
      for (double x = b.min.x() + 0.5 * res; x < b.max.x(); x += res)
        if (map.occupancy(map.voxelOf(Vec3(x, y, z))) != real::Occupancy::Unknown) ++known;
  return known;
}

}  // namespace

TEST_CASE("Before exploration is finished, the clusters given up get another round; until then the run is the same",
          "[explorer][recovery]") {
  // With max_cluster_visits 1 a cluster is given up after one flight to it that did not explore
  // it. Where such clusters are all that is left, recovery.given_up_rounds 0 finishes at once;
  // 1 gives them one more round: the two runs are the same up to that plan (the Explorer is
  // deterministic), the second does not finish there, says so once, and ends knowing at least
  // as much of the map.
  const std::vector<std::pair<const char*, ToyWorld>> worlds{
      {"corner", cornerWorld()},
      {"room facing a wall", ToyWorld{real::Aabb{Vec3(0, 0, 0), Vec3(10, 10, 3)}, {Box{Vec3(4.6, 0, 0), Vec3(10, 10, 3)}}}},
      {"L of 3.2 m arms", ToyWorld{real::Aabb{Vec3(0, 0, 0), Vec3(14, 14, 3)}, {Box{Vec3(0, 3.2, 0), Vec3(10.8, 14, 3)}}}}};
  int rounds_seen = 0;
  for (const auto& [name, world] : worlds) {
    INFO(name);
    struct Outcome {
      bool finished = false;
      double end = 0.0;
      std::size_t plans = 0, known = 0;
      int rounds = 0, round_lines = 0;
      double min_clearance = 0.0;
      std::vector<std::pair<double, Vec3>> plan_states;  ///< time and position of every plan
    };
    Outcome out[2];
    for (const int rounds : {0, 1}) {
      real::ExplorerOptions o = real::test::toyOptions(world.room);
      o.max_cluster_visits = 1;
      o.recovery.given_up_rounds = rounds;
      real::Explorer explorer(o);
      int lines = 0;
      explorer.setLogCallback([&lines](const std::string& l) {
        if (l.find("another round") != std::string::npos) ++lines;
      });
      ToyHost host{world, explorer};
      host.run(real::test::restAt(Vec3(2.0, 2.0, 1.5)), 400.0);
      out[rounds] = Outcome{host.finished, host.plans.empty() ? 0.0 : host.plans.back().t, host.plans.size(),
                            knownVoxels(explorer.map()), explorer.diagnostics().given_up_rounds, lines,
                            host.min_clearance, {}};
      for (const auto& r : host.plans) out[rounds].plan_states.emplace_back(r.t, r.state.p_W);
    }
    INFO("rounds 0: finished " << out[0].finished << " at " << out[0].end << ", known " << out[0].known
                               << "; rounds 1: finished " << out[1].finished << " at " << out[1].end << ", known "
                               << out[1].known << ", rounds " << out[1].rounds);
    CHECK(out[0].rounds == 0);
    CHECK(out[0].round_lines == 0);
    CHECK(out[1].rounds == out[1].round_lines);
    CHECK(out[1].rounds <= 1);
    CHECK(out[0].min_clearance >= 0.4 - 1e-6);
    CHECK(out[1].min_clearance >= 0.4 - 1e-6);
    if (out[1].rounds == 0) continue;
    ++rounds_seen;
    REQUIRE(out[0].finished);  // a round begins only where the run without it finished
    CHECK(out[1].plans > out[0].plans);
    for (std::size_t k = 0; k < out[0].plans; ++k) {  // the same run up to the last plan of the first
      REQUIRE(k < out[1].plan_states.size());
      CHECK(out[1].plan_states[k].first == out[0].plan_states[k].first);
      CHECK(out[1].plan_states[k].second == out[0].plan_states[k].second);
    }
    CHECK(out[1].end > out[0].end);
    CHECK(out[1].known >= out[0].known);
  }
  CHECK(rounds_seen >= 1);
}
