// Global, loop-closing and return-home flights of the Explorer: refined from the moving state
// (III.H, eq. 10), clear, continuous, not stopping at graph nodes.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <real/explorer.hpp>

#include "../planning/fixtures.hpp"
#include "toy_host.hpp"

using real::ExplorerMode;
using real::PlanStatus;
using real::Trigger;
using real::Vec3;
using real::test::Box;
using real::test::checkGoalReached;
using real::test::FlightEnds;
using real::test::PlanRecord;
using real::test::ToyHost;
using real::test::ToyWorld;

namespace {

real::ExplorerOptions optionsFor(const real::Aabb& bounds) { return real::test::toyOptions(bounds); }
using real::test::restAt;

/// Number of samples (2 cm of arc apart) whose ball of `radius` touches a voxel of the
/// Explorer's map that is not known Free, by brute force over the voxels.
std::size_t blockedSamples(const real::MapView& map, const real::Trajectory& t, double radius) {
  std::size_t blocked = 0;
  for (const Vec3& p : t.samplePoints(0.02).points_W) blocked += real_test::denseBallFree(map, p, radius) ? 0 : 1;
  return blocked;
}

/// Largest p, v, a, j difference between the new and the previous trajectory at the switch.
double switchJump(const PlanRecord& r) {
  if (r.previous.empty()) return 0.0;
  const real::FlatState a = r.previous.sample(r.t), b = r.trajectory.sample(r.t);
  return std::max({(a.p_W - b.p_W).norm(), (a.v_W - b.v_W).norm(), (a.a_W - b.a_W).norm(),
                   (a.j_W - b.j_W).norm()});
}

/// Total heading change [rad] along a polyline.
double turning(const std::vector<Vec3>& w) {
  double sum = 0.0;
  for (std::size_t i = 1; i + 1 < w.size(); ++i) {
    const Vec3 in = (w[i] - w[i - 1]).normalized(), out = (w[i + 1] - w[i]).normalized();
    sum += std::acos(std::clamp(in.dot(out), -1.0, 1.0));
  }
  return sum;
}

/// Speed where a trajectory passes p_W at a piece boundary (the refinement passes every
/// graph node there); NaN when it does not pass it.
double speedAt(const real::Trajectory& t, const Vec3& p_W) {
  for (const real::TrajectoryPiece& piece : t.pieces()) {
    const real::FlatState s = t.sample(piece.start_time);
    if ((s.p_W - p_W).norm() < 1e-6) return s.v_W.norm();
  }
  return std::nan("");
}

/// [rad] Turns gentle enough that a refined flight keeps speed through them. Sharper corners in
/// tight corridors need repair midpoints close to the node, and the curve slows there.
constexpr double kGentleTurn = M_PI / 3;

}  // namespace

TEST_CASE("Global flights round a corner are refined, clear and join the flight continuously",
          "[explorer][flight]") {
  // An L of two 14 m long arms. The vehicle starts in arm B facing the corner and does not turn
  // in place, so arm B behind it stays unknown: it explores round the corner to the end of
  // arm A, and the way back to the frontier behind its start turns the corner. Whether a graph
  // path turns the corner, or cuts it on a diagonal the 1 m node spacing offers, depends on the
  // whole course of the run (a change in the last digits of one polynomial changes it), so the
  // counts are taken over seven arm widths and every flight of every run is checked (three
  // were enough until turns in place got faster: the same three runs then offered 2 gentle
  // interior nodes instead of 9).
  int global_flights = 0, corner_flights = 0, refined_corner_flights = 0, interior_nodes = 0, fast_nodes = 0;
  double worst_jump = 0.0, fastest = 0.0, min_clearance = std::numeric_limits<double>::infinity();
  real::ExplorerOptions o = optionsFor(real::Aabb{Vec3(0, 0, 0), Vec3(14, 14, 3)});
  o.startup.spin_angle = 0.0;
  // Small clusters stay targets here: with the default of 12 cells the seven runs end sooner
  // and offer 4 gentle interior nodes (3 passed fast) instead of 6 (5 fast), too few for the
  // 80 % below to say much.
  o.min_cluster_size = 4;
  for (const double width : {3.2, 3.3, 3.4, 3.5, 3.6, 3.7, 3.8}) {
    const ToyWorld world{o.bounds, {Box{Vec3(0, width, 0), Vec3(14 - width, 14, 3)}}};
    real::Explorer explorer(o);
    ToyHost host{world, explorer};
    host.on_plan = [&](const PlanRecord& r) {
      if (r.result.status != PlanStatus::NewTrajectory || r.result.mode != ExplorerMode::Global) return;
      ++global_flights;
      // (a) clear with the vehicle radius in the map it was planned on (occupied and unknown).
      CHECK(blockedSamples(explorer.map(), r.trajectory, o.vehicle_radius) == 0);
      // (b) continuous in p, v, a, j with what was flown (1e-6: rounding of the polynomials).
      worst_jump = std::max(worst_jump, switchJump(r));
      double fl = 0.0;
      for (double s = r.t; s <= r.trajectory.endTime(); s += 0.01) {
        fl = std::max(fl, r.trajectory.sample(s).v_W.norm());
      }
      fastest = std::max(fastest, fl);
      if (turning(r.result.graph_path_W) > M_PI / 3) {
        ++corner_flights;
        // (c) no stop on the way: the vehicle passes the graph nodes where the path turns by less
        // than kGentleTurn at more than 0.3 v_max (the stop-and-go stand-in stopped at each).
        // The first node is left out: how fast it is passed depends on the state the flight
        // starts from (it may have to reverse first).
        // Refined from the moving state, or (after a brake) from rest on a path re-planned from
        // the rest point: its nodes are those of graph_path_W that the trajectory passes.
        const std::string& why = explorer.diagnostics().last_reason;
        const bool moving = why.find("refined from the current state") != std::string::npos;
        const bool braked = why.find("refined from rest") != std::string::npos;
        if (moving || braked) {
          ++refined_corner_flights;
          const std::vector<Vec3>& w = r.result.graph_path_W;
          for (std::size_t i = 2; i + 1 < w.size(); ++i) {
            const Vec3 in = (w[i] - w[i - 1]).normalized(), out = (w[i + 1] - w[i]).normalized();
            if (std::acos(std::clamp(in.dot(out), -1.0, 1.0)) > kGentleTurn) continue;
            const double v = speedAt(r.trajectory, w[i]);
            if (braked && !std::isfinite(v)) continue;  // not on the re-planned path
            CHECK(std::isfinite(v));
            fast_nodes += v > 0.3 * o.v_max ? 1 : 0;
            ++interior_nodes;
          }
        }
      }
    };
    host.run(restAt(Vec3(14 - width / 2, 5.5, 1.5), -M_PI / 2), 500.0);
    min_clearance = std::min(min_clearance, host.min_clearance);
  }
  INFO("global flights " << global_flights << ", round the corner " << corner_flights);
  REQUIRE(corner_flights >= 1);
  CHECK(refined_corner_flights >= 1);
  CHECK(interior_nodes >= 1);
  // Not every one need be: a flight whose corners needed 5 rounds of repair midpoints slowed
  // to 0.06 m/s at one gentle node in an earlier version of this run, and a flight refined
  // from rest after a brake passes a 54 degree node 3.8 m before its end at 0.18 m/s (known
  // limitations, docs/architecture.md; 4 of 5 are passed fast). The stop-and-go stand-in
  // would pass none of them above 0.3 v_max.
  INFO("gentle interior nodes " << interior_nodes << ", passed fast " << fast_nodes);
  CHECK(fast_nodes >= 0.8 * interior_nodes);
  CHECK(worst_jump < 1e-6);
  // The rigorous bound planGraphFlight keeps (1e-9: rounding of the polynomial evaluation).
  CHECK(fastest <= o.flight.speed_factor * o.v_max * (1 + 1e-9));
  CHECK(min_clearance >= o.vehicle_radius - 1e-6);
}

TEST_CASE("Return home flies back to the start and ends there at rest", "[explorer][flight]") {
  // The enclosed room of the Finished test in test_explorer.cpp.
  const ToyWorld world{real::Aabb{Vec3(0, 0, 0), Vec3(8, 6, 3)}, {}};
  real::ExplorerOptions o = optionsFor(world.room);
  o.return_home = true;
  real::Explorer explorer(o);
  ToyHost host{world, explorer};
  int home_flights = 0;
  host.on_plan = [&](const PlanRecord& r) {
    if (r.result.status != PlanStatus::NewTrajectory || r.result.mode != ExplorerMode::ReturnHome) return;
    ++home_flights;
    CHECK(blockedSamples(explorer.map(), r.trajectory, o.vehicle_radius) == 0);
    CHECK(switchJump(r) < 1e-6);
  };
  const Vec3 start(2, 2, 1.5);
  const double start_yaw = 0.3;
  host.run(restAt(start, start_yaw), 400.0);
  REQUIRE(host.finished);
  CHECK(home_flights >= 1);
  CHECK(host.plans.back().result.trigger == Trigger::GoalReached);
  CHECK(checkGoalReached(host, ExplorerMode::ReturnHome).arrived >= 1);  // and the last plan says so
  CHECK(host.plans.back().result.goal_reached);
  // The host flies the trajectory exactly, so the end state is the trajectory's end: node 0,
  // which the Explorer placed at the start. 1 cm covers the controller step of the toy host.
  const real::FlatState end = host.flown.back();
  CHECK((end.p_W - start).norm() < 0.01);
  CHECK(end.v_W.norm() < 1e-3);
  CHECK(std::abs(real::wrapAngle(end.yaw - start_yaw)) < 1e-3);
  CHECK(host.min_clearance >= o.vehicle_radius - 1e-6);
}

// A loop around a block flown one way round: the vehicle starts facing +x without turning in
// place, so the corridor behind it stays unknown and it comes back along it in the direction
// it left, where eq. 7's yaw factor is ~1 > kappa.
TEST_CASE("A loop flown the same way round triggers loop-closing, and never when disabled",
          "[explorer][flight][loop]") {
  const ToyWorld world{real::Aabb{Vec3(0, 0, 0), Vec3(14, 14, 3)}, {Box{Vec3(3.5, 3.5, 0), Vec3(10.5, 10.5, 3)}}};
  for (const bool enabled : {true, false}) {
    INFO("loop closing " << (enabled ? "on" : "off"));
    real::ExplorerOptions o = optionsFor(world.room);
    o.loop_closing = enabled;
    o.startup.spin_angle = 0.0;
    real::Explorer explorer(o);
    ToyHost host{world, explorer};
    std::vector<std::size_t> lc_starts;
    host.on_plan = [&](const PlanRecord& r) {
      if (r.result.trigger != Trigger::LoopCandidate) return;
      CHECK(blockedSamples(explorer.map(), r.trajectory, o.vehicle_radius) == 0);
      CHECK(switchJump(r) < 1e-6);
      lc_starts.push_back(host.plans.size());  // index this record will get
    };
    host.run(restAt(Vec3(7, 1.75, 1.5)), 500.0);
    CHECK(host.min_clearance >= o.vehicle_radius - 1e-6);
    if (!enabled) {
      CHECK_FALSE(host.sawMode(ExplorerMode::LoopClosing));
      CHECK(explorer.diagnostics().loop_closures_started == 0);
      continue;
    }
    REQUIRE(host.sawMode(ExplorerMode::LoopClosing));
    REQUIRE(!lc_starts.empty());
    // Every loop flight handed out ends at its LC node n_LC* with that node's yaw psi (eq. 9);
    // every one flown to the end (no new trajectory handed out before its end time; the first
    // plan at or after it is the arrival) arrives there (the host flies exactly; 1e-3 covers
    // rounding). The arrival's trigger is GoalReached, or what local exploration found there
    // at once (a dead end when nothing is left in view). A flight may also end early when new
    // frames block its remaining path (PathBlocked); at least one must arrive.
    int arrivals = 0;
    for (const std::size_t start : lc_starts) {
      const PlanRecord& lc = host.plans[start];
      REQUIRE(!lc.result.graph_path_W.empty());
      const Vec3 target = lc.result.graph_path_W.back();
      std::size_t k = 0;
      for (std::size_t i = 0; i < explorer.graph().size(); ++i) {
        if ((explorer.graph().node(i).p_W - target).norm() < (explorer.graph().node(k).p_W - target).norm()) k = i;
      }
      REQUIRE((explorer.graph().node(k).p_W - target).norm() < 1e-9);
      const double psi = explorer.graph().node(k).yaw;
      const real::FlatState end = lc.trajectory.sample(lc.trajectory.endTime());
      CHECK((end.p_W - target).norm() < 1e-6);
      CHECK(std::abs(real::wrapAngle(end.yaw - psi)) < 1e-6);
      const double end_time = lc.trajectory.endTime();
      std::size_t arrival = start + 1;
      bool replaced = false;
      for (; arrival < host.plans.size() && host.plans[arrival].t < end_time - 1e-9; ++arrival) {
        replaced = replaced || host.plans[arrival].result.status == PlanStatus::NewTrajectory;
      }
      if (replaced || arrival == host.plans.size()) continue;
      ++arrivals;
      CHECK((host.plans[arrival].state.p_W - target).norm() < 1e-3);
      CHECK(std::abs(real::wrapAngle(host.plans[arrival].state.yaw - psi)) < 1e-3);
    }
    CHECK(arrivals >= 1);
    // Each of those arrivals says so in PlanResult::goal_reached, whatever its trigger.
    CHECK(checkGoalReached(host, ExplorerMode::LoopClosing).arrived == arrivals);
  }
}

TEST_CASE("A slowing step takes the vehicle on where no step of the bank is clear at speed; it is clear and slower",
          "[explorer][local]") {
  // The L of the test above: arm B flown towards the corner at v_max, where the fan's steps
  // meet the walls. With slow_step_ratio the Explorer tries the shorter, slower bank before it
  // goes global; every slowing step is checked like any other and never speeds up.
  int slow_steps = 0, checked = 0, blocked = 0;
  double worst_jump = 0.0, min_clearance = std::numeric_limits<double>::infinity();
  for (const double ratio : {0.0, 0.5}) {
    real::ExplorerOptions o = optionsFor(real::Aabb{Vec3(0, 0, 0), Vec3(14, 14, 3)});
    o.startup.spin_angle = 0.0;
    o.slow_step_ratio = ratio;
    int run_slow = 0;
    for (const double width : {3.2, 3.5, 3.8}) {
      const ToyWorld world{o.bounds, {Box{Vec3(0, width, 0), Vec3(14 - width, 14, 3)}}};
      real::Explorer explorer(o);
      std::vector<std::string> lines;
      explorer.setLogCallback([&lines](const std::string& l) { lines.push_back(l); });
      ToyHost host{world, explorer};
      int seen = 0;
      host.on_plan = [&](const PlanRecord& r) {
        const int now = explorer.diagnostics().slow_steps;
        if (now == seen) return;
        seen = now;
        ++checked;
        REQUIRE(r.result.status == PlanStatus::NewTrajectory);
        CHECK(r.result.mode == ExplorerMode::Local);
        CHECK_FALSE(real::isAtRest(r.state));
        blocked += blockedSamples(explorer.map(), r.trajectory.from(r.t), o.vehicle_radius) > 0 ? 1 : 0;
        worst_jump = std::max(worst_jump, switchJump(r));
        // Never faster than it came in (the slow bank's bound from a fast start, 0.01 m/s).
        double fastest = 0.0;
        for (double s = r.t; s <= r.trajectory.endTime(); s += 0.01) {
          fastest = std::max(fastest, r.trajectory.sample(s).v_W.norm());
        }
        CHECK(fastest <= std::max(1.02 * ratio * o.v_max, r.state.v_W.norm() + 0.01) + 1e-9);
        CHECK(real::isAtRest(r.trajectory.sample(r.trajectory.endTime())));
      };
      host.run(restAt(Vec3(14 - width / 2, 12.5, 1.5), -M_PI / 2), 120.0);
      min_clearance = std::min(min_clearance, host.min_clearance);
      run_slow += explorer.diagnostics().slow_steps;
      if (ratio > 0.0) {
        CHECK(explorer.diagnostics().slow_steps ==
              std::count_if(lines.begin(), lines.end(),
                            [](const std::string& l) { return l.find("a slowing step") != std::string::npos; }));
      }
    }
    INFO("slow_step_ratio " << ratio << ": " << run_slow << " slowing steps");
    if (ratio == 0.0) CHECK(run_slow == 0);
    else CHECK(run_slow >= 1);
    slow_steps += run_slow;
  }
  CHECK(checked == slow_steps);
  CHECK(blocked == 0);
  CHECK(worst_jump < 1e-6);
  CHECK(min_clearance >= 0.4);
  real::ExplorerOptions bad = optionsFor(real::Aabb{Vec3(0, 0, 0), Vec3(14, 14, 3)});
  bad.slow_step_ratio = 1.0;
  CHECK_THROWS_WITH(bad.validate(), "ExplorerOptions.slow_step_ratio must be in [0, 1), got 1");
}

TEST_CASE("With slow_step_at_rest a vehicle at rest where no step of the bank fits flies a slowing step instead of "
          "turning in place; it is clear, starts at rest and stays within the slow bank's speed",
          "[explorer][local]") {
  // The vehicle starts at rest facing a wall 2.6 m ahead across a room 4.6 m deep: every first
  // step of the bank (2.5 m, and the vehicle's 0.4 m ball) ends in the wall, so the first plan
  // from rest finds frontier in view and nothing clear (Blocked). The slowing bank's half-length
  // steps fit, with second steps turning along the wall. Without slow_step_at_rest (or without
  // slow_step_ratio) the Explorer turns in place there instead; no slowing step starts at rest.
  const real::Aabb bounds{Vec3(0, 0, 0), Vec3(10, 10, 3)};
  const ToyWorld world{bounds, {Box{Vec3(4.6, 0, 0), Vec3(10, 10, 3)}}};
  struct Setting {
    double ratio;
    bool at_rest;
  };
  for (const Setting setting : {Setting{0.0, true}, Setting{0.5, false}, Setting{0.5, true}}) {
    real::ExplorerOptions o = optionsFor(bounds);
    o.startup.spin_angle = 0.0;
    o.slow_step_ratio = setting.ratio;
    o.slow_step_at_rest = setting.at_rest;
    real::Explorer explorer(o);
    std::vector<std::string> lines;
    explorer.setLogCallback([&lines](const std::string& l) { lines.push_back(l); });
    ToyHost host{world, explorer};
    int from_rest = 0, seen = 0;
    std::optional<bool> first_local_is_slow;
    host.on_plan = [&](const PlanRecord& r) {
      const int now = explorer.diagnostics().slow_steps;
      const bool slow = now != seen;
      seen = now;
      if (!first_local_is_slow && r.result.mode == ExplorerMode::Local && real::isAtRest(r.state) &&
          r.result.status == PlanStatus::NewTrajectory) {
        first_local_is_slow = slow;
      }
      if (!slow) return;
      if (!real::isAtRest(r.state)) return;
      ++from_rest;
      REQUIRE(r.result.status == PlanStatus::NewTrajectory);
      CHECK(r.result.mode == ExplorerMode::Local);
      CHECK(blockedSamples(explorer.map(), r.trajectory.from(r.t), o.vehicle_radius) == 0);
      CHECK(switchJump(r) < 1e-6);
      double fastest = 0.0;
      for (double t = r.t; t <= r.trajectory.endTime(); t += 0.01) {
        fastest = std::max(fastest, r.trajectory.sample(t).v_W.norm());
      }
      CHECK(fastest <= 1.02 * setting.ratio * o.v_max + 1e-9);
      CHECK(real::isAtRest(r.trajectory.sample(r.trajectory.endTime())));
    };
    host.run(restAt(Vec3(2.0, 2.0, 1.5), 0.0), 30.0);
    INFO("slow_step_ratio " << setting.ratio << ", slow_step_at_rest " << setting.at_rest << ": " << from_rest
                            << " slowing steps from rest");
    CHECK(host.min_clearance >= o.vehicle_radius - 1e-6);
    CHECK(from_rest == std::count_if(lines.begin(), lines.end(), [](const std::string& l) {
            return l.find("no clear step from rest") != std::string::npos;
          }));
    if (setting.ratio > 0.0 && setting.at_rest) {
      CHECK(from_rest >= 1);
      REQUIRE(first_local_is_slow.has_value());
      CHECK(*first_local_is_slow);  // the very first plan from rest, facing the wall
    } else {
      CHECK(from_rest == 0);
    }
  }
}
