// The simulation loop behind `real-explore run`: scenario -> world -> planner -> simulate().
#include "real-explore/run_one.hpp"

#include <memory>

#include "real-explore/scenario_request.hpp"
#include "real/explorer.hpp"
#include "real/io/options_yaml.hpp"
#include "real/sim/agent.hpp"
#include "real/sim/baseline_agents.hpp"
#include "real/sim/scenario.hpp"
#include "real/sim/simulation.hpp"

namespace real::tool {

sim::RunRecord runOne(const RunRequest& request, const ProgressCallback& progress) {
  const sim::Scenario scenario = resolveScenario(request);
  const sim::World world = sim::loadScenarioWorld(scenario);

  // Planner options: the scenario's Table I values, then the --config file, then --vmax.
  ExplorerOptions options = sim::scenarioExplorerOptions(scenario);
  if (request.config_path) options = loadExplorerOptions(*request.config_path, options);
  options.v_max = request.v_max;
  options.validate();

  // REAL, REAL without loop-closing, or a baseline on the same vehicle (docs/baselines.md).
  std::shared_ptr<sim::Agent> agent = sim::makeAgent(request.planner, options, request.seed);

  sim::SimulationOptions sim_options = sim::plannerSimulationOptions(options);
  sim_options.max_time = request.max_time_s;
  sim_options.seed = request.seed;
  sim_options.estimator.perfect_odometry = request.perfect_odometry;
  if (request.odometry_frame) sim_options.planner_frame = sim::PlannerFrame::Odometry;
  const sim::SimulationTask task = sim::scenarioTask(scenario, world, options.v_max);

  const sim::ProgressCallback forward = [&progress](const sim::Progress& p) {
    if (progress) progress(Progress{p.t, p.coverage, p.mode, p.speed});
  };
  sim::RunRecord record = sim::simulate(task, *agent, sim_options, forward);
  record.planner = request.planner;
  record.map = std::shared_ptr<const MapView>(agent, &agent->map());
  return record;
}

}  // namespace real::tool
