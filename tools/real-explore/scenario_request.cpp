#include "real-explore/scenario_request.hpp"

#include <filesystem>

#include "real/core/error.hpp"
#include "real/sim/agent.hpp"
#include "real/sim/builtin_worlds.hpp"
#include "real/sim/limits.hpp"

namespace real::tool {

sim::Scenario resolveScenario(const RunRequest& r) {
  namespace fs = std::filesystem;
  sim::Scenario s;
  if (r.scenario_path) {
    s = sim::loadScenario(*r.scenario_path);
  } else if (const auto builtin = r.builtinWorldName()) {
    s = sim::builtinWorld(*builtin).scenario;
  }
  if (r.world_path) {
    s.world = r.builtinWorldName() ? *r.world_path : fs::absolute(*r.world_path).lexically_normal().string();
  }
  std::vector<std::string> model_paths;
  for (const std::string& dir : r.model_paths) model_paths.push_back(fs::absolute(dir).lexically_normal().string());
  model_paths.insert(model_paths.end(), s.model_paths.begin(), s.model_paths.end());
  s.model_paths = model_paths;
  if (r.bounds) s.bounds = *r.bounds;
  if (r.start) {
    s.start_p_W = r.start->p_W;
    s.start_yaw = r.start->yaw;
  }
  if (r.max_triangles) s.limits.max_triangles = *r.max_triangles;
  if (r.max_voxels) s.limits.max_voxels = *r.max_voxels;
  if (r.v_max) s.v_max = {*r.v_max};
  s.name = worldName(r);
  s.validate();
  return s;
}

PlannerChoice plannerOptions(const RunRequest& request, const sim::Scenario& scenario) {
  PlannerChoice choice;
  ExplorerOptions& options = choice.explorer;
  options = sim::scenarioExplorerOptions(scenario);
  choice.v_max_from = "the default";
  if (scenario.v_max.size() == 1) {
    options.v_max = scenario.v_max.front();
    choice.v_max_from = "the scenario";
  }
  // The file is read at the speed the run will fly when --vmax decides it, so that its options
  // are checked at that speed rather than at one the run never uses.
  if (request.v_max) options.v_max = *request.v_max;
  if (request.config_path) {
    const double before = options.v_max;
    choice.file = loadPlannerOptionsFile(*request.config_path, options);
    options = choice.file->explorer;
    if (options.v_max != before) choice.v_max_from = "--config '" + *request.config_path + "'";
  }
  if (request.v_max) {
    options.v_max = *request.v_max;
    choice.v_max_from = "--vmax";
  }
  try {
    options.validate();
  } catch (const Error& e) {
    throw Error("planner options at v_max " + formatNumber(options.v_max) + " m/s (from " + choice.v_max_from +
                "): " + e.what());
  }
  // The file may change V or the resolution: the map the planner builds is held to the limits.
  sim::requireMapWithinLimits(options.bounds, options.resolution, scenario.limits, "ExplorerOptions");
  return choice;
}

std::vector<double> benchSpeeds(const BenchRequest& bench) {
  if (!bench.v_max_list.empty()) return bench.v_max_list;
  const sim::Scenario scenario = resolveScenario(bench.base);
  if (!bench.base.config_path) return scenario.v_max;
  // Does the file set v_max? Read it on top of two different speeds: a file that sets v_max
  // gives its own both times. (Both are speeds of the sweep, so the file must accept them.)
  const auto speedAfterFile = [&](double base_speed) {
    ExplorerOptions options = sim::scenarioExplorerOptions(scenario);
    options.v_max = base_speed;
    return loadPlannerOptionsFile(*bench.base.config_path, options).explorer.v_max;
  };
  const double first = speedAfterFile(scenario.v_max.front());
  if (scenario.v_max.size() == 1) return {first};
  return first == speedAfterFile(scenario.v_max[1]) ? std::vector<double>{first} : scenario.v_max;
}

}  // namespace real::tool
