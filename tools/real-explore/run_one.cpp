// The simulation loop behind `real-explore run`: scenario -> world -> planner -> simulate().
#include "real-explore/run_one.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>

#include "real-explore/scenario_request.hpp"
#include "real-explore/signals.hpp"
#include "real/explorer.hpp"
#include "real/baselines/options_yaml.hpp"
#include "real/sim/agent.hpp"
#include "real/baselines/agents.hpp"
#include "real/sim/scenario.hpp"
#include "real/sim/simulation.hpp"

namespace real::tool {

namespace {

/// The file's `nbvp:` and `nearest_frontier:` sections on top of the vehicle the Explorer's
/// options give (both parsed whatever the planner, so a typo never waits for another run);
/// the run's v_max (plannerOptions(): --vmax when given) and --seed keep the last word.
sim::BaselineOptions baselineOptions(const PlannerOptionsFile& file, const std::string& path,
                                     const ExplorerOptions& options, std::uint64_t seed) {
  const auto section = [&path](const std::string& name, auto&& parse) {
    try {
      return parse();
    } catch (const Error& e) {
      throw Error("options file '" + path + "', section '" + name + "': " + e.what());
    }
  };
  sim::BaselineOptions b;
  NbvpOptions nbvp = sim::nbvpOptionsFrom(options, seed);
  if (!file.nbvp.empty()) nbvp = section("nbvp", [&] { return parseNbvpOptions(file.nbvp, nbvp); });
  nbvp.vehicle.v_max = options.v_max;
  nbvp.seed = seed;
  b.nbvp = nbvp;
  NearestFrontierOptions nf = sim::nearestFrontierOptionsFrom(options);
  if (!file.nearest_frontier.empty()) {
    nf = section("nearest_frontier", [&] { return parseNearestFrontierOptions(file.nearest_frontier, nf); });
  }
  nf.vehicle.v_max = options.v_max;
  b.nearest_frontier = nf;
  return b;
}

}  // namespace

sim::RunRecord runOne(const RunRequest& request, const ProgressCallback& progress) {
  const sim::Scenario scenario = resolveScenario(request);
  const sim::World world = sim::loadScenarioWorld(scenario);

  // Planner options: the scenario's Table I values and speed, then the --config file, then --vmax.
  const PlannerChoice choice = plannerOptions(request, scenario);
  const ExplorerOptions& options = choice.explorer;
  const std::optional<PlannerOptionsFile>& file = choice.file;

  // REAL, REAL without loop-closing, or a baseline on the same vehicle (docs/baselines.md).
  const sim::BaselineOptions baselines = file ? baselineOptions(*file, *request.config_path, options, request.seed)
                                              : sim::BaselineOptions{};
  std::shared_ptr<sim::Agent> agent = sim::makeAgent(request.planner, options, request.seed, baselines);

  sim::SimulationOptions sim_options = sim::plannerSimulationOptions(options);
  sim_options.max_time = request.max_time_s;
  sim_options.seed = request.seed;
  sim_options.estimator.perfect_odometry = request.perfect_odometry;
  sim_options.estimator.place_recognition.rule = sim::placeRecognitionRuleFromString(request.place_recognition);
  sim_options.stop = [] { return interruptSignal() != 0; };
  if (request.odometry_frame) sim_options.planner_frame = sim::PlannerFrame::Odometry;
  if (request.tracking_lag_s) {
    sim::VehicleOptions vehicle;
    vehicle.tracking = sim::VehicleOptions::Tracking::FirstOrderLag;
    vehicle.time_constant = *request.tracking_lag_s;
    vehicle.yaw_rate_max = options.yaw_rate_max;
    sim_options.vehicle = vehicle;
  }
  std::ofstream log_file;
  if (request.log_path && *request.log_path != "-") {
    log_file.open(*request.log_path, std::ios::trunc);  // before the run: a bad path loses no simulation
    if (!log_file) throw Error("--log '" + *request.log_path + "' cannot be written: " + std::strerror(errno));
  }
  if (request.log_path) {
    std::ostream& out = *request.log_path == "-" ? std::cerr : log_file;
    sim_options.log = [&out](const std::string& line) { out << line << '\n'; };
  }
  if (request.replay) {
    sim::ReplayOptions replay;
    replay.rate = request.replay_rate_hz;
    sim_options.replay = replay;
  }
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
