// How a simulated run ends, end to end through simulate() with scripted agents: a crash stops
// the loop at the moment of contact, and the stuck rule ends a run that makes no coverage
// progress.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "scripted_agent.hpp"

#include "real/sim/simulation.hpp"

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
  ScriptedAgent agent(interior, 0.3, [&](const FlatState& s, Trajectory& t) {
    t = polynomialFlight(s.time, 20.0, s.p_W, Vec3(speed, 0, 0));  // would leave the room at t ~ 8 s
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
