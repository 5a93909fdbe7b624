// REAL in the shared pittsburgh_mine (../shared/worlds; skipped when absent). The 3 m wide
// entrance drift (|y| < 3 m) runs 75 m east, with side drifts branching north from it. Global
// flights into a side drift used to be aborted, in their turn before departure, into local
// steps back along the entrance drift towards slivers of new frontier; REAL flew that drift
// back and forth (docs/architecture.md, "Abort of a global flight"). With perfect odometry,
// seed 1, 2.5 m/s it first gets 10 m away from it at t = 268.9 s with the paper's abort
// (18.6 % coverage at 600 s; 342 s and 19.5 % with the 4-cell clusters before faf457b); with
// ExplorerOptions::abort_back_min_cells = 20 (a step that leads back must lead to 20 new
// cells) at t = 187.1 s (30.9 % at 600 s, either cluster size). One seed of a closed loop:
// the bound of 250 s sits between the two.
#include <catch2/catch.hpp>

#include <cmath>

#include "shared_worlds.hpp"

#include "real/explorer.hpp"
#include "real/sim/agent.hpp"
#include "real/sim/scenario.hpp"
#include "real/sim/simulation.hpp"

using namespace real::sim;

TEST_CASE("In the mine, abort_back_min_cells takes REAL out of the entrance drift early", "[sim][mine]") {
  if (!test::haveWorld("pittsburgh_mine", {"scenario.yaml", "pittsburgh_mine.world"})) return;
  const Scenario scenario = loadScenario((test::sharedWorlds() / "pittsburgh_mine" / "scenario.yaml").string());
  const World world = loadScenarioWorld(scenario);
  real::ExplorerOptions options = scenarioExplorerOptions(scenario);
  options.v_max = 2.5;
  options.abort_back_min_cells = 20;
  const auto agent = makeExplorerAgent(options);
  SimulationOptions sim = plannerSimulationOptions(options);
  sim.max_time = 250.0;
  sim.seed = 1;
  sim.estimator.perfect_odometry = true;  // the planner's behaviour, not the drift
  const RunRecord record = simulate(scenarioTask(scenario, world, 2.5), *agent, sim);

  // 10 m north or south of the entrance drift's axis: only a side or cross drift gets there.
  double first = -1.0;
  for (const auto& sample : record.trajectory_gt) {
    if (std::abs(sample.p_W.y()) > 10.0) {
      first = sample.t;
      break;
    }
  }
  INFO("outcome " << toString(record.outcome) << ", coverage " << record.coverage << ", path " << record.path_length_m << " m");
  CHECK(first > 0.0);
  CHECK(record.collisions == 0);
}
