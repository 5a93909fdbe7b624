#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

#include <real/explorer.hpp>

#include "toy_host.hpp"

using real::ExplorerMode;
using real::Trigger;
using real::Vec3;
using real::test::Box;
using real::test::ToyHost;
using real::test::ToyWorld;

// III.F: a global flight stops as soon as new frontier appears in the field of view. A long
// corridor explored from off-centre: after the near dead end the vehicle flies back (global)
// through known space towards the far end, whose unknown part comes into the camera's range
// while the flight is still under way.
TEST_CASE("New frontier in view during a global flight aborts it back to local", "[explorer]") {
  const ToyWorld world{real::Aabb{Vec3(0, 0, 0), Vec3(34, 3, 3)}, {}};
  real::Explorer explorer(real::test::toyOptions(world.room));
  ToyHost host{world, explorer};
  host.run(real::test::restAt(Vec3(9, 1.5, 1.5)), 400.0);
  int aborts = 0;
  for (std::size_t k = 1; k < host.plans.size(); ++k) {
    const auto& before = host.plans[k - 1].result;
    const auto& now = host.plans[k].result;
    UNSCOPED_INFO("t " << host.plans[k].t << " mode " << real::toString(now.mode) << " trigger " << real::toString(now.trigger));
    if (before.mode == ExplorerMode::Global && now.trigger == Trigger::NewFrontier) {
      ++aborts;
      CHECK(now.mode == ExplorerMode::Local);
    }
  }
  CHECK(aborts >= 1);
  CHECK(host.min_clearance >= explorer.options().vehicle_radius - 1e-6);
}

TEST_CASE("A global flight reports its goal reached once, at its arrival, and an aborted one never", "[explorer]") {
  // The corridor above, with the abort as it is and switched off (no F_new is ever enough):
  // the flight that was aborted then flies to its end. checkGoalReached checks every plan of
  // both runs: goal_reached at each arrival of a flight flown to its end, at no other plan
  // (simulate() counts global_arrivals from it).
  const ToyWorld world{real::Aabb{Vec3(0, 0, 0), Vec3(34, 3, 3)}, {}};
  for (const bool abort : {true, false}) {
    INFO("abort " << (abort ? "on" : "off"));
    real::ExplorerOptions o = real::test::toyOptions(world.room);
    if (!abort) o.abort_new_frontier = 1000000;
    real::Explorer explorer(o);
    ToyHost host{world, explorer};
    host.run(real::test::restAt(Vec3(9, 1.5, 1.5)), 400.0);
    const real::test::FlightEnds global = real::test::checkGoalReached(host, ExplorerMode::Global);
    INFO("global flights arrived " << global.arrived << ", replaced " << global.replaced);
    if (abort) {
      CHECK(global.replaced >= 1);
    } else {
      CHECK(global.arrived >= 1);
    }
  }
}

TEST_CASE("An abort from a hard-braking state never hands out a first step far above v_max", "[explorer]") {
  // The host reports, during every global flight, the vehicle braking hard (3 m/s^2 against
  // its heading, almost stopped) at the trajectory's position. A Peacock first step re-solved
  // for such a state must undo that deceleration within one step and can peak at several times
  // v_max; the abort must then keep the (checked) global flight instead of flying it.
  const ToyWorld world{real::Aabb{Vec3(0, 0, 0), Vec3(34, 3, 3)}, {}};
  real::Explorer explorer(real::test::toyOptions(world.room));
  ToyHost host{world, explorer};
  host.before_plan = [&](real::FlatState& s) {
    if (explorer.mode() != ExplorerMode::Global) return;
    const Vec3 heading(std::cos(s.yaw), std::sin(s.yaw), 0.0);
    s.v_W = 0.05 * heading;
    s.a_W = -3.0 * heading;
    s.j_W.setZero();
  };
  host.run(real::test::restAt(Vec3(9, 1.5, 1.5)), 400.0);
  int abort_tests = 0;
  double worst = 0.0;
  for (std::size_t k = 1; k < host.plans.size(); ++k) {
    const auto& p = host.plans[k];
    if (host.plans[k - 1].result.mode != ExplorerMode::Global) continue;
    ++abort_tests;
    if (p.result.trigger != Trigger::NewFrontier || p.trajectory.empty()) continue;
    for (double t = p.trajectory.startTime(); t <= p.trajectory.endTime(); t += 0.005) {
      worst = std::max(worst, p.trajectory.sample(t).v_W.norm());
    }
  }
  CHECK(abort_tests >= 1);  // global flights happened, with the hard-braking state
  // An abort flies only a step within the bank's rigorous speed bound from the reported
  // state, max(max_speed_ratio v_max, 0.05 m/s + 0.01 m/s); samples can only fall below a
  // peak, so 1e-9 m/s is rounding.
  CHECK(worst <= explorer.options().peacock.speedLimitFrom(0.05) + 1e-9);
  CHECK(host.min_clearance >= explorer.options().vehicle_radius - 1e-6);
}

TEST_CASE("A pose correction during a global flight flies on to the same goal from the corrected state",
          "[explorer][reanchor]") {
  // The corridor above with the abort off, so the flight back towards the far end runs long.
  // Mid-flight the host's estimator finds a 4 cm drift along the corridor: every node, every
  // past pose and the vehicle's own estimate move by it. With resume_after_correction the plan
  // at the corrected state is a new flight in Global mode, from that state, to the same goal
  // node (moved with the rest); without it, local exploration plans from there, as before.
  const ToyWorld world{real::Aabb{Vec3(0, 0, 0), Vec3(34, 3, 3)}, {}};
  const Vec3 drift(0.04, 0.0, 0.0);
  for (const bool resume : {true, false}) {
    INFO("resume_after_correction " << (resume ? "on" : "off"));
    real::ExplorerOptions o = real::test::toyOptions(world.room);
    o.abort_new_frontier = 1000000;
    o.resume_after_correction = resume;
    real::Explorer explorer(o);
    ToyHost host{world, explorer};
    bool corrected = false;
    Vec3 goal_then = Vec3::Zero();
    host.before_plan = [&](real::FlatState& s) {
      const real::Trajectory& t = explorer.trajectory();
      if (corrected || explorer.mode() != ExplorerMode::Global || t.endTime() - s.time < 2.0) return;
      std::vector<real::NodePoseCorrection> moved;
      for (std::size_t k = 0; k < explorer.graph().size(); ++k) {
        moved.push_back({k, explorer.graph().node(k).p_W + drift, explorer.graph().node(k).yaw});
      }
      goal_then = t.sample(t.endTime()).p_W;
      explorer.correctPoses(moved, [&](double, const Eigen::Isometry3d& T_WB) { return Eigen::Translation3d(drift) * T_WB; });
      s.p_W += drift;
      corrected = true;
    };
    std::optional<std::size_t> at;
    host.on_plan = [&](const real::test::PlanRecord&) {
      if (corrected && !at) at = host.plans.size();  // the index this record gets
    };
    host.run(real::test::restAt(Vec3(9, 1.5, 1.5)), 400.0);
    REQUIRE(corrected);
    REQUIRE(at);
    const real::test::PlanRecord& p = host.plans[*at];
    REQUIRE(p.result.status == real::PlanStatus::NewTrajectory);
    CHECK((p.trajectory.sample(p.t).p_W - p.state.p_W).norm() < 1e-6);  // from the corrected state
    const bool resumed = p.result.mode == ExplorerMode::Global && p.result.trigger == Trigger::Discontinuity;
    CHECK(resumed == resume);
    if (resume) {
      CHECK(!p.result.graph_path_W.empty());
      CHECK((p.trajectory.sample(p.trajectory.endTime()).p_W - (goal_then + drift)).norm() < 1e-6);
    }
    // Without it the local planner ran first (its own trigger, a dead end or a blocked corridor,
    // when it found no step and went global again).
    CHECK(host.min_clearance >= explorer.options().vehicle_radius - 1e-6);
  }
}

TEST_CASE("With carry_through_correction a pose correction moves the flight with it, unless that makes it unsafe",
          "[explorer][reanchor]") {
  // The corridor above, a global flight under way with at least 4 s left. The host's estimator
  // corrects every pose by D: a 4 cm shift and a turn about the vehicle's position. A small
  // turn keeps the moved flight clear: it is flown on, nothing replanned. A turn of 0.6 rad
  // swings the flight's far end into the wall: it is dropped, and the Explorer plans again
  // from the corrected state. With the option off every correction replans.
  const ToyWorld world{real::Aabb{Vec3(0, 0, 0), Vec3(34, 3, 3)}, {}};
  struct Case {
    bool carry;
    double angle;
    bool kept;
  };
  for (const Case& c : {Case{true, 0.01, true}, Case{true, 0.6, false}, Case{false, 0.01, false}}) {
    INFO("carry " << c.carry << ", turn " << c.angle << " rad");
    real::ExplorerOptions o = real::test::toyOptions(world.room);
    o.abort_new_frontier = 1000000;
    o.carry_through_correction = c.carry;
    real::Explorer explorer(o);
    ToyHost host{world, explorer};
    bool corrected = false;
    Eigen::Isometry3d D = Eigen::Isometry3d::Identity();
    real::Trajectory before;
    host.before_plan = [&](real::FlatState& s) {
      const real::Trajectory& t = explorer.trajectory();
      if (corrected || explorer.mode() != ExplorerMode::Global || t.endTime() - s.time < 4.0) return;
      D = Eigen::Translation3d(s.p_W + Vec3(0.04, 0, 0)) * Eigen::AngleAxisd(c.angle, Vec3::UnitZ()) *
          Eigen::Translation3d(-s.p_W);
      std::vector<real::NodePoseCorrection> moved;
      for (std::size_t k = 0; k < explorer.graph().size(); ++k) {
        moved.push_back({k, D * explorer.graph().node(k).p_W, explorer.graph().node(k).yaw + c.angle});
      }
      before = t;
      explorer.correctPoses(moved, [&](double, const Eigen::Isometry3d& T_WB) { return D * T_WB; });
      s.p_W = D * s.p_W;
      s.v_W = D.linear() * s.v_W;
      s.a_W = D.linear() * s.a_W;
      s.j_W = D.linear() * s.j_W;
      s.yaw += c.angle;
      corrected = true;
    };
    std::optional<std::size_t> at;
    real::Trajectory after;  // what the Explorer flies after its plan at the corrected state
    host.on_plan = [&](const real::test::PlanRecord&) {
      if (corrected && !at) {
        at = host.plans.size();
        after = explorer.trajectory();
      }
    };
    host.run(real::test::restAt(Vec3(9, 1.5, 1.5)), 400.0);
    REQUIRE(corrected);
    REQUIRE(at);
    const real::test::PlanRecord& p = host.plans[*at];
    CHECK((explorer.diagnostics().carried_corrections >= 1) == c.kept);
    if (c.kept) {
      CHECK(p.result.status == real::PlanStatus::Unchanged);
      CHECK(p.result.trigger != Trigger::Discontinuity);
      CHECK(p.result.mode == ExplorerMode::Global);
    } else {
      // Replanned from the corrected state: the flight resumed (Discontinuity), or, when no
      // flight to the goal is clear from there, whatever the local planner found first.
      REQUIRE(p.result.status == real::PlanStatus::NewTrajectory);
      CHECK((p.trajectory.sample(p.t).p_W - p.state.p_W).norm() < 1e-6);
      if (!c.carry) CHECK(p.result.trigger == Trigger::Discontinuity);
    }
    // A kept flight is the old one moved by D, instant by instant.
    if (c.kept) {
      for (double te = p.t; te <= before.endTime(); te += 0.1) {
        CHECK((after.sample(te).p_W - D * before.sample(te).p_W).norm() < 1e-6);
      }
    }
    CHECK(host.min_clearance >= explorer.options().vehicle_radius - 1e-6);
  }
}
