#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include "real-explore/scenario_request.hpp"
#include "real/core/error.hpp"
#include "real/sim/builtin_worlds.hpp"
#include "tool_test_util.hpp"

using namespace real;
using namespace real::tool;
using Catch::Matchers::Contains;

TEST_CASE("Without a world the request resolves to the built-in maze's scenario", "[tool][scenario]") {
  RunRequest r;
  r.v_max = 2.5;
  const sim::Scenario s = resolveScenario(r);
  const sim::Scenario maze = sim::builtinWorld("maze").scenario;
  CHECK(s.world == maze.world);
  CHECK(s.bounds.max == maze.bounds.max);
  CHECK(s.start_p_W == maze.start_p_W);
  CHECK(s.v_max == std::vector<double>{2.5});
  CHECK(s.name == "builtin_maze");
}

TEST_CASE("Command-line overrides replace the scenario's values", "[tool][scenario]") {
  const std::string yaml = std::string(REAL_SHARED_DIR) + "/worlds/small_maze/scenario.yaml";
  if (!std::filesystem::exists(yaml)) {
    WARN("shared worlds absent, skipped: " << yaml);
    return;
  }
  const auto dir = test::freshDir("scenario_overrides");
  RunRequest r;
  r.scenario_path = yaml;
  r.model_paths = {dir.string()};
  Aabb b;
  b.min = Vec3(0, 0, 0);
  b.max = Vec3(12, 14, 3);
  r.bounds = b;
  r.start = StartPose{Vec3(2, 3, 1), 0.5};
  r.v_max = 0.75;
  const sim::Scenario base = sim::loadScenario(yaml);
  const sim::Scenario s = resolveScenario(r);
  CHECK(s.world == base.world);
  REQUIRE(s.model_paths.size() == base.model_paths.size() + 1);
  CHECK(s.model_paths.front() == std::filesystem::absolute(dir).lexically_normal().string());
  CHECK(s.bounds.max == Vec3(12, 14, 3));
  CHECK(s.start_p_W == Vec3(2, 3, 1));
  CHECK(s.start_yaw == 0.5);
  CHECK(s.v_max == std::vector<double>{0.75});
  CHECK(s.max_range == base.max_range);  // untouched settings stay the scenario's
  CHECK(s.name == "small_maze");

  // A start outside the scenario's bounds is caught by Scenario::validate().
  RunRequest bad;
  bad.scenario_path = yaml;
  bad.start = StartPose{Vec3(100, 2, 1), 0.0};
  REQUIRE_THROWS_WITH(resolveScenario(bad), Contains("start_p_W"));
}

TEST_CASE("A built-in world by name and a bare world file", "[tool][scenario]") {
  RunRequest r;
  r.world_path = "builtin:beams";
  const sim::Scenario s = resolveScenario(r);
  CHECK(s.world == "builtin:beams");
  CHECK(s.bounds.max == sim::builtinWorld("beams").scenario.bounds.max);

  const auto dir = test::freshDir("scenario_world");
  std::ofstream(dir / "room.world") << "<sdf/>\n";
  RunRequest w;
  w.world_path = (dir / "room.world").string();
  Aabb b;
  b.min = Vec3(-1, -1, 0);
  b.max = Vec3(5, 5, 2);
  w.bounds = b;
  w.start = StartPose{Vec3(0, 0, 1), 0.0};
  const sim::Scenario f = resolveScenario(w);
  CHECK(f.world == (dir / "room.world").string());
  CHECK(f.bounds.min == Vec3(-1, -1, 0));
  CHECK(f.name == "room");
}

TEST_CASE("The scenario's limits give way to --max-voxels and --max-triangles", "[tool][scenario]") {
  RunRequest r;  // the built-in maze: 24 x 28 x 3 m at 0.3 m, 74,400 voxels
  r.max_voxels = 74400;
  r.max_triangles = 7;
  const sim::Scenario s = resolveScenario(r);
  CHECK(s.limits.max_voxels == 74400);
  CHECK(s.limits.max_triangles == 7);
  r.max_voxels = 74399;
  REQUIRE_THROWS_WITH(resolveScenario(r), Contains("hold 74400 voxels") && Contains("SimulationLimits.max_voxels = 74399"));
}
