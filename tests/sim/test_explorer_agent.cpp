// REAL's Explorer as the simulator's agent (makeExplorerAgent): what it does when the Explorer
// refuses a state (real::UnplannableState), as a drifted estimate after a pose correction can be.
#include <catch2/catch.hpp>

#include <cmath>

#include "small_maze.hpp"

#include "real/explorer.hpp"
#include "real/sim/agent.hpp"
#include "real/sim/builtin_worlds.hpp"

using real::Vec3;
using namespace real::sim;
using real::test::smallMaze;

TEST_CASE("The Explorer agent holds the vehicle where the Explorer refuses the state, and plans again after",
          "[sim][agent]") {
  const BuiltinWorld& maze = smallMaze();
  real::ExplorerOptions options = scenarioExplorerOptions(maze.scenario);
  options.v_max = 1.5;
  const auto agent = makeExplorerAgent(options);
  std::vector<std::string> lines;
  agent->setLogCallback([&lines](const std::string& line) { lines.push_back(line); });
  real::FlatState s;
  s.p_W = maze.scenario.start_p_W;
  s.yaw = maze.scenario.start_yaw;
  const AgentStep first = agent->plan(s);
  REQUIRE(first.trigger != "hold");

  // Moving, 0.06 m above the volume's top (a correction lifted the estimate): the Explorer
  // throws UnplannableState; the agent brakes along the motion from the state itself.
  real::FlatState out = s;
  out.time = 1.0;
  out.p_W.z() = options.bounds.max.z() + 0.06;
  out.v_W = Vec3(1.2, 0.0, 0.0);
  out.yaw = 0.0;
  lines.clear();
  const AgentStep held = agent->plan(out);
  CHECK(held.trigger == "hold");
  CHECK(held.next_plan_time == Approx(1.5));
  REQUIRE(lines.size() == 1);
  CHECK(lines[0].find("outside the exploration volume") != std::string::npos);
  const real::Trajectory& brake = agent->trajectory();
  const real::FlatState b0 = brake.sample(1.0);
  CHECK((b0.p_W - out.p_W).norm() < 1e-9);
  CHECK((b0.v_W - out.v_W).norm() < 1e-9);
  CHECK(real::isAtRest(brake.endState()));
  CHECK(brake.endState().p_W.x() > out.p_W.x());  // straight on, not back to a hover
  CHECK(std::abs(brake.endState().p_W.y() - out.p_W.y()) < 1e-9);

  // The next state it can plan from gets the Explorer's own trajectory again.
  real::FlatState back = s;
  back.time = 2.0;
  const AgentStep resumed = agent->plan(back);
  CHECK(resumed.trigger != "hold");
  CHECK((agent->trajectory().sample(2.0).p_W - back.p_W).norm() < 1e-9);
}
