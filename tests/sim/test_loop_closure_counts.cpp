// simulate() counts each loop closure as active (the agent was in its loop-closing mode, or
// left it less than active_closure_window metres ago) or passive, and says which in
// events.csv's detail.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "scripted_agent.hpp"

#include "real/sim/simulation.hpp"

using real::Vec3;
using namespace real::sim;
using real::sim::test::polynomialFlight;

namespace {

// Along a 20 x 6 m room at y = 3, z = 1, always facing +x at 1 m/s: out from x = 2 to 16
// ("local"), back to x = 2 flying backwards ("loop-closing"), out again ("local"). The way
// back and the second way out revisit the first at matched headings.
constexpr double kLeg = 14.0;  // [m] and [s]

AgentStep leg(const real::FlatState& s, real::Trajectory& trajectory) {
  AgentStep step;
  const int k = static_cast<int>(std::round(s.time / kLeg));
  const double direction = k % 2 == 0 ? 1.0 : -1.0;
  trajectory = polynomialFlight(s.time, kLeg, Vec3(k % 2 == 0 ? 2.0 : 16.0, 3.0, 1.0), Vec3(direction, 0, 0));
  step.mode = k == 1 ? "loop-closing" : "local";
  step.next_plan_time = s.time + kLeg;
  step.finished = k == 3;
  return step;
}

RunRecord fly(PlaceRecognitionRule rule) {
  real::Aabb interior;
  interior.min = Vec3(0, 0, 0);
  interior.max = Vec3(20, 6, 3);
  const World world = test::room(interior);
  test::ScriptedAgent agent(interior, 0.3, leg);
  SimulationOptions options;
  options.max_time = 60.0;
  options.seed = 4;
  // The planner flies the odometry, which loop closures never move: the script need not
  // replan after them.
  options.planner_frame = PlannerFrame::Odometry;
  options.estimator.place_recognition.rule = rule;
  // Little drift, so that the true path (whose length the window counts; the estimator's step
  // noise adds its own motion to it) is the planned one to well under a centimetre per metre.
  options.estimator.position_noise_per_metre = options.estimator.position_noise_per_radian = 1e-3;
  options.estimator.yaw_noise_per_metre = options.estimator.yaw_noise_per_radian = 1e-5;
  return simulate(test::roomTask(world, interior, Vec3(2, 3, 1)), agent, options);
}

}  // namespace

TEST_CASE("Loop closures are counted active during a loop-closing flight and just after, else passive",
          "[sim][simulation]") {
  for (const auto rule : {PlaceRecognitionRule::Always, PlaceRecognitionRule::Model}) {
    CAPTURE(toString(rule));
    const RunRecord r = fly(rule);
    REQUIRE(r.outcome == RunRecord::Outcome::Complete);
    // At 1 m/s the loop-closing leg is [14, 28) s, and the 2 m window after it ends at 30 s.
    int active = 0, passive = 0;
    for (const RunEvent& e : r.events) {
      if (e.kind == "loop_missed") {
        CHECK(e.t >= kLeg);  // reported only in the active window
        CHECK(e.t <= 2 * kLeg + 2.1);
        CHECK(e.detail.rfind("keyframe ", 0) == 0);
      }
      if (e.kind != "loop_closure") continue;
      const bool in_window = e.t >= kLeg && e.t <= 2 * kLeg + 2.0 - 0.05;
      const bool after_window = e.t > 2 * kLeg + 2.0 + 0.05;
      CAPTURE(e.t, e.detail);
      const bool says_active = e.detail.find(" active") != std::string::npos;
      CHECK(says_active != (e.detail.find(" passive") != std::string::npos));  // one of the two
      if (in_window) CHECK(says_active);
      if (after_window || e.t < kLeg) CHECK_FALSE(says_active);
      // The model's closures say what chance they had.
      CHECK((e.detail.find(", p ") != std::string::npos) == (rule == PlaceRecognitionRule::Model));
      (says_active ? active : passive) += 1;
    }
    CHECK(r.loop_closures == active + passive);
    CHECK(r.loop_closures_active == active);
    CHECK(r.loop_closures_passive == passive);
    if (rule == PlaceRecognitionRule::Always) {
      // Every revisit qualifies: the way back closes about every loop_cooldown (3 m) once 10 m
      // of path separate it from the first pass, and so does the second way out.
      CHECK(active >= 2);
      CHECK(passive >= 2);
    }
  }
}
