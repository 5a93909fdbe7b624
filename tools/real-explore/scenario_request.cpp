#include "real-explore/scenario_request.hpp"

#include <filesystem>

#include "real/sim/builtin_worlds.hpp"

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
  s.v_max = {r.v_max};
  s.name = worldName(r);
  s.validate();
  return s;
}

}  // namespace real::tool
