// How a simulated run ends and how it spends simulated time, end to end through simulate()
// with scripted agents: a crash stops the loop at the moment of contact, the stuck rule ends a
// run that makes no coverage progress, and TimeMode::ChargeCompute keeps the vehicle on its old
// trajectory for the charged compute time.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <functional>

#include "scripted_agent.hpp"

#include "real/sim/simulation.hpp"
#include "real/sim/world_builder.hpp"

using real::FlatState;
using real::Trajectory;
using real::Vec3;
using namespace real::sim;
using namespace real::sim::test;

namespace {

int count(const RunRecord& r, const std::string& kind) {
  return static_cast<int>(std::count_if(r.events.begin(), r.events.end(), [&](const RunEvent& e) { return e.kind == kind; }));
}

}  // namespace

TEST_CASE("Flying into a wall ends the run as a collision at the moment of contact", "[sim][simulation]") {
  const real::Aabb interior{Vec3(0, 0, 0), Vec3(12, 6, 3)};
  const World world = room(interior);
  const Vec3 start(1.5, 3.0, 1.5);
  const double speed = 1.3;  // contact falls inside a 0.02 s step, not on its end
  // Straight at the wall, the camera turning at a steady rate (0: not turning).
  const double yaw_rate = GENERATE(0.0, 0.8);
  ScriptedAgent agent(interior, 0.3, [&](const FlatState& s, Trajectory& t) {
    t = polynomialFlight(s.time, 20.0, s.p_W, Vec3(speed, 0, 0), Vec3::Zero(), s.yaw, yaw_rate);  // leaves at t ~ 8 s
    return flyOn(s.time + 0.5);                                    // and keeps replanning the same
  });
  const SimulationOptions options = scriptedOptions(60.0);
  const RunRecord r = simulate(roomTask(world, interior, start), agent, options);

  // The body sphere (0.3 m) touches the wall's inner face x = 12 when its centre reaches 11.7.
  const double t_contact = (12.0 - options.body_radius - start.x()) / speed;
  REQUIRE(r.outcome == RunRecord::Outcome::Collision);
  REQUIRE(r.collisions == 1);
  REQUIRE(count(r, "collision") == 1);
  const RunEvent& crash = r.events.back();
  REQUIRE(crash.kind == "collision");  // nothing happened after it
  // Bisection on the swept sphere finds the contact to ~1e-15 of a step; 1e-9 s covers the
  // time interpolation and the rounding of t after ~390 steps.
  CHECK(crash.t == Approx(t_contact).margin(1e-9));
  CHECK(crash.p_W.x() == Approx(12.0 - options.body_radius).margin(1e-9));
  // The loop stopped there: simulated time, the last frame, the last plan and the last
  // recorded pose are no later than the contact, and the vehicle never got deeper.
  CHECK(r.sim_time_s == crash.t);
  CHECK(r.timeline.back().t == crash.t);
  CHECK(agent.frame_times.back() <= crash.t);
  CHECK(agent.plan_states.back().time <= crash.t);
  CHECK(r.trajectory_gt.back().t <= crash.t);
  for (const auto& p : r.trajectory_gt) CHECK(p.p_W.x() < 12.0 - options.body_radius);
  // The path flown ends at the contact.
  CHECK(r.path_length_m == Approx(crash.p_W.x() - start.x()).margin(1e-9));
  // The motion metrics see the steady 1.3 m/s and yaw rate up to the contact, not the cut
  // last step (whose contact point carries the step's end yaw).
  INFO("yaw rate " << yaw_rate << ": max speed ratio " << r.max_speed_ratio << ", max accel " << r.max_accel
                   << ", max yaw rate " << r.max_yaw_rate);
  CHECK(r.max_speed_ratio * r.v_max <= speed * (1 + 1e-6));
  CHECK(r.max_accel < 1.0);
  CHECK(r.max_yaw_rate <= yaw_rate * (1 + 1e-6) + 1e-9);
  CHECK(r.max_yaw_rate >= yaw_rate * (1 - 1e-3));
}

TEST_CASE("No coverage progress for the stuck time ends the run as stuck", "[sim][simulation]") {
  const real::Aabb interior{Vec3(0, 0, 0), Vec3(6, 6, 3)};
  const World world = room(interior);
  const Vec3 start(3.0, 3.0, 1.5);
  // A hovering agent that maps a 2 m cube round the start (truly free) at t = 50 s, then
  // nothing more: its last progress is at 50 s, so the default 300 s rule fires at 350 s.
  ScriptedAgent agent(interior, 0.3, [](const FlatState& s, Trajectory& t) {
    t = polynomialFlight(s.time, 2000.0, s.p_W, Vec3::Zero());
    return flyOn(s.time + 10.0);
  });
  const double mapped_at = 50.0;
  agent.on_frame = [&](real::GridMap& map, double time) {
    if (time >= mapped_at - 1e-9) map.setBox(real::Aabb{start - Vec3::Constant(1.0), start + Vec3::Constant(1.0)}, real::Occupancy::Free);
  };
  SimulationOptions options = scriptedOptions(1000.0);
  REQUIRE(options.stuck_time == 300.0);
  const RunRecord r = simulate(roomTask(world, interior, start), agent, options);
  INFO("outcome " << toString(r.outcome) << " at " << r.sim_time_s << " s, coverage " << r.coverage);
  REQUIRE(r.outcome == RunRecord::Outcome::Stuck);
  REQUIRE(r.coverage > options.stuck_progress);  // the one progress step counted
  REQUIRE(count(r, "stuck") == 1);
  CHECK(r.events.back().kind == "stuck");
  // The progress is sampled at the 1 s timeline sample at 50 s; the rule is checked every
  // 0.02 s step, so the run ends on the first step at or after 350 s (1e-9: rounding of t).
  CHECK(r.sim_time_s >= mapped_at + options.stuck_time - 1e-9);
  CHECK(r.sim_time_s < mapped_at + options.stuck_time + options.step + 1e-9);
  CHECK(r.events.back().t == r.sim_time_s);
}

TEST_CASE("ChargeCompute keeps the vehicle on the old trajectory for the charged compute time", "[sim][simulation]") {
  const real::Aabb interior{Vec3(0, 0, 0), Vec3(12, 8, 3)};
  const World world = room(interior);
  const Vec3 start(1.5, 1.5, 1.5);
  // Plan 1 (t = 0): fly +x at 1 m/s, replan at 2 s. Plan 2: fly +y at 1 m/s from the state
  // handed in, and ask again at once. Plan 3: keep flying.
  const double replan_at = 2.0, compute = 0.3;
  const auto script = [&](const FlatState& s, Trajectory& t) {
    if (s.time < replan_at - 1e-6) {
      t = polynomialFlight(s.time, 5.0, s.p_W, Vec3(1, 0, 0));
      return flyOn(replan_at);
    }
    if (t.sample(s.time).v_W.x() > 0.5) {
      t = polynomialFlight(s.time, 4.0, s.p_W, Vec3(0, 1, 0));
      return flyOn(s.time + 0.05);
    }
    return flyOn();
  };
  const auto run = [&](TimeMode mode, ScriptedAgent& agent) {
    SimulationOptions options = scriptedOptions(4.0);
    options.time_mode = mode;
    options.sensor_rate = 50.0;  // a recorded pose every 0.02 s step
    options.compute_time = [compute](const AgentStep&, double) { return compute; };
    return simulate(roomTask(world, interior, start), agent, options);
  };
  const Trajectory old_W = polynomialFlight(0.0, 5.0, start, Vec3(1, 0, 0));

  SECTION("charged: old trajectory until plan time + compute, then the new one") {
    ScriptedAgent agent(interior, 0.3, script);
    const RunRecord r = run(TimeMode::ChargeCompute, agent);
    REQUIRE(agent.plan_states.size() == 3);
    const double t2 = agent.plan_states[1].time, t3 = agent.plan_states[2].time;
    CHECK(t2 == Approx(replan_at).margin(1e-9));
    // The second plan asked to be called again 0.05 s later; the next call waits for the switch.
    CHECK(t3 >= t2 + compute - 1e-9);
    CHECK(t3 < t2 + compute + 0.02 + 1e-9);
    // The charged time is what the latency records hold.
    REQUIRE(r.local_planning_ms.size() == 3);
    for (double ms : r.local_planning_ms) CHECK(ms == Approx(compute * 1e3));
    const Trajectory& new_W = agent.trajectory();
    int on_old = 0, on_new = 0, hovering = 0;
    for (const auto& p : r.trajectory_gt) {
      INFO("t = " << p.t);
      if (p.t > 1e-9 && p.t < compute - 1e-6) {
        // Before the first trajectory is ready the vehicle holds its start.
        REQUIRE((p.p_W - start).norm() < 1e-12);
        ++hovering;
      } else if (p.t > compute + 1e-6 && p.t < t2 + compute - 1e-6) {
        REQUIRE((p.p_W - old_W.sample(p.t).p_W).norm() < 1e-12);
        if (p.t >= t2 + 0.2 - 1e-6) ++on_old;  // 0.2 s after the plan: still the old one
      } else if (p.t > t2 + compute + 1e-6) {
        REQUIRE((p.p_W - new_W.sample(p.t).p_W).norm() < 1e-12);
        ++on_new;
      }
    }
    CHECK(hovering >= 10);
    CHECK(on_old >= 4);
    CHECK(on_new >= 50);
  }
  SECTION("deterministic: the new trajectory is flown from the plan on") {
    ScriptedAgent agent(interior, 0.3, script);
    const RunRecord r = run(TimeMode::Deterministic, agent);
    const double t2 = agent.plan_states.at(1).time;
    int on_new = 0;
    for (const auto& p : r.trajectory_gt) {
      if (p.t <= t2 + 1e-6) continue;
      INFO("t = " << p.t);
      REQUIRE((p.p_W - agent.trajectory().sample(p.t).p_W).norm() < 1e-12);
      ++on_new;
    }
    CHECK(on_new >= 50);
  }
}

TEST_CASE("A start inside a thick solid is rejected before simulating", "[sim][simulation]") {
  // The centre of a 4 x 4 x 2.8 m block is 1.4 m from every face: the body sphere and the
  // clearance ball fit there, so only the solid's inside tells it apart from free space.
  const real::Aabb interior{Vec3(0, 0, 0), Vec3(12, 12, 3)};
  World world = room(interior);
  addBox(world, Vec3(6, 6, 1.4), Vec3(4, 4, 2.8), 0.0, "block");
  bool planned = false;
  ScriptedAgent agent(interior, 0.3, [&](const FlatState& s, Trajectory& t) {
    planned = true;
    t = polynomialFlight(s.time, 5.0, s.p_W, Vec3::Zero());
    return flyOn();
  });
  REQUIRE_THROWS_WITH(simulate(roomTask(world, interior, Vec3(6, 6, 1.4)), agent, scriptedOptions(5.0)),
                      Catch::Contains("start_W (6, 6, 1.4) is inside an obstacle") && Catch::Contains("'block'"));
  CHECK_FALSE(planned);
  CHECK(agent.frame_times.empty());
  // Beside the block the same world is a valid task.
  CHECK_NOTHROW(simulate(roomTask(world, interior, Vec3(2, 2, 1.4)), agent, scriptedOptions(0.5)));
}

TEST_CASE("SimulationOptions.stop ends the run as interrupted with what it measured", "[sim][simulation]") {
  const real::Aabb interior{Vec3(0, 0, 0), Vec3(12, 6, 3)};
  const World world = room(interior);
  const auto script = [](const FlatState& s, Trajectory& t) {
    t = polynomialFlight(s.time, 20.0, s.p_W, Vec3(0.3, 0, 0));
    return flyOn(s.time + 0.5);
  };
  const auto run = [&](std::function<bool()> stop) {
    ScriptedAgent agent(interior, 0.3, script);
    SimulationOptions options = scriptedOptions(6.0);
    options.stop = std::move(stop);
    return simulate(roomTask(world, interior, Vec3(1.5, 3.0, 1.5)), agent, options);
  };
  const RunRecord full = run({});
  int polls = 0;
  const RunRecord stopped = run([&polls] { return ++polls > 100; });  // the 101st step: t = 2 s
  REQUIRE(full.outcome == RunRecord::Outcome::Timeout);
  REQUIRE(stopped.outcome == RunRecord::Outcome::Interrupted);
  CHECK(std::string(toString(stopped.outcome)) == "interrupted");
  CHECK(stopped.sim_time_s == Approx(2.0).margin(1e-9));
  CHECK(stopped.events.back().kind == "interrupted");
  CHECK(stopped.path_length_m > 0.5);  // measured up to there: 0.3 m/s for 2 s
  CHECK(stopped.path_length_m < full.path_length_m);
  // A stop that never fires changes nothing.
  const RunRecord never = run([] { return false; });
  CHECK(never.outcome == full.outcome);
  CHECK(never.path_length_m == full.path_length_m);
  CHECK(never.coverage == full.coverage);
  CHECK(never.trajectory_gt.size() == full.trajectory_gt.size());
}
