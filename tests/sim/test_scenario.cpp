#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <random>

#include <real/sim/builtin_worlds.hpp>
#include <real/sim/depth_camera.hpp>
#include <real/sim/scenario.hpp>

#include "free_space.hpp"
#include "shared_worlds.hpp"

namespace fs = std::filesystem;
using real::Vec3;
using real::sim::Scenario;

namespace {

const fs::path kWorlds = real::sim::test::sharedWorlds();
constexpr double kDeg = 3.14159265358979323846 / 180.0;


/// Writes `yaml` as scenario.yaml in a fresh temporary folder that also holds an empty world
/// file w.world and a models/ folder; returns the yaml's path.
std::string writeScenario(const std::string& name, const std::string& yaml) {
  const fs::path dir = fs::temp_directory_path() / ("real_sim_scenario_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir / "models");
  std::ofstream(dir / "w.world") << "<sdf version='1.6'><world name='w'/></sdf>";
  std::ofstream(dir / "scenario.yaml") << yaml;
  return (dir / "scenario.yaml").string();
}

const std::string kGood =
    "world: w.world\nmodel_path: models\nbounds:\n  min: [0, 0, 0]\n  max: [10, 8, 3]\n"
    "start:\n  position: [1, 1, 1]\n  yaw: 0.5\nsensor:\n  fov_deg: [80, 60]\n  max_range: 5\n"
    "trajectory_length: 2\nresolution: 0.2\nyaw_rate_max: 0.8\nv_max: 1.25\n";

/// kGood with `from` replaced by `to`.
std::string goodWith(const std::string& from, const std::string& to) {
  std::string s = kGood;
  const std::size_t at = s.find(from);
  REQUIRE(at != std::string::npos);
  return s.replace(at, from.size(), to);
}

}  // namespace

TEST_CASE("Scenario reads every key, paths relative to the yaml", "[sim][scenario]") {
  const std::string file = writeScenario("good", kGood);
  const Scenario s = real::sim::loadScenario(file);
  const fs::path dir = fs::path(file).parent_path();
  CHECK(s.name == dir.filename().string());
  CHECK(s.world == (dir / "w.world").string());
  CHECK(s.model_paths == std::vector<std::string>{(dir / "models").string()});
  CHECK(s.bounds.min == Vec3(0, 0, 0));
  CHECK(s.bounds.max == Vec3(10, 8, 3));
  CHECK(s.start_p_W == Vec3(1, 1, 1));
  CHECK(s.start_yaw == 0.5);
  CHECK(s.h_fov == Approx(80 * kDeg));
  CHECK(s.v_fov == Approx(60 * kDeg));
  CHECK(s.max_range == 5.0);
  CHECK(s.trajectory_length == 2.0);
  CHECK(s.resolution == 0.2);
  CHECK(s.yaw_rate_max == 0.8);
  CHECK(s.v_max == std::vector<double>{1.25});
  const real::PinholeCamera cam = s.camera();
  CHECK(cam.horizontalFov() == Approx(80 * kDeg));
  CHECK(cam.max_range == 5.0);

  // Overrides are plain assignments, checked by validate().
  Scenario o = s;
  o.resolution = 0.1;
  o.v_max = {0.5, 3.5};
  CHECK_NOTHROW(o.validate());
  o.h_fov = 0.0;
  REQUIRE_THROWS_WITH(o.validate(), "Scenario.h_fov must be in (0, 3.1) rad, got 0");
  o = s;
  o.start_p_W = Vec3(11, 1, 1);
  REQUIRE_THROWS_WITH(o.validate(), Catch::StartsWith("Scenario.start_p_W (11, 1, 1) must lie inside Scenario.bounds"));
  o = s;
  o.v_max = {1.0, -1.0};
  REQUIRE_THROWS_WITH(o.validate(), "Scenario.v_max[1] must be > 0, got -1");
}

TEST_CASE("Malformed scenarios give errors naming the file and key", "[sim][scenario]") {
  auto fails = [](const std::string& name, const std::string& yaml, const std::string& message) {
    const std::string file = writeScenario(name, yaml);
    INFO(yaml);
    REQUIRE_THROWS_WITH(real::sim::loadScenario(file), Catch::Contains("scenario '" + file + "'") && Catch::Contains(message));
  };
  REQUIRE_THROWS_WITH(real::sim::loadScenario("/nonexistent/scenario.yaml"), "scenario '/nonexistent/scenario.yaml' does not exist");
  fails("syntax", "world: [w.world\nbounds: {", "malformed YAML at line");
  fails("missing_world", goodWith("world: w.world\n", ""), "key 'world' is missing");
  fails("absent_world", goodWith("w.world", "nothere.world"), "key 'world' names");
  fails("absent_models", goodWith("model_path: models", "model_path: nope"), "key 'model_path' names");
  fails("short_min", goodWith("min: [0, 0, 0]", "min: [0, 0]"), "key 'bounds.min' must be a list of 3 numbers, got 2");
  fails("text_number", goodWith("resolution: 0.2", "resolution: fine"), "key 'resolution' must be a number, got 'fine'");
  fails("list_number", goodWith("max_range: 5", "max_range: [5]"), "key 'sensor.max_range' must be a number");
  fails("typo_top", goodWith("resolution:", "resolutoin:"), "key 'resolutoin' is unknown");
  fails("typo_nested", goodWith("fov_deg:", "fov:"), "key 'sensor.fov' is unknown");
  fails("bad_fov", goodWith("fov_deg: [80, 60]", "fov_deg: [80]"), "key 'sensor.fov_deg' must be a list of 2 numbers, got 1");
  fails("negative", goodWith("resolution: 0.2", "resolution: -0.2"), "Scenario.resolution must be > 0, got -0.2");
  fails("outside", goodWith("position: [1, 1, 1]", "position: [1, 1, 5]"), "Scenario.start_p_W (1, 1, 5) must lie inside");
  fails("inverted", goodWith("max: [10, 8, 3]", "max: [10, 8, -3]"), "Scenario.bounds.max must exceed .min");
  fails("bad_seed", kGood + "world_seed: 1.5\n", "key 'world_seed' must be a non-negative integer, got '1.5'");
  fails("not_a_map", "- world\n", "must be a YAML mapping");
}

TEST_CASE("A scenario names a built-in world and its seed", "[sim][scenario]") {
  const Scenario s = real::sim::loadScenario(writeScenario("builtin", "world: builtin:maze\nworld_seed: 3\n"));
  CHECK(s.world == "builtin:maze");
  CHECK(s.world_seed == 3);
  CHECK(real::sim::loadScenarioWorld(s).vertices == real::sim::builtinMaze(3).world.vertices);
  Scenario unknown = s;
  unknown.world = "builtin:castle";
  REQUIRE_THROWS_WITH(real::sim::loadScenarioWorld(unknown), Catch::Contains("unknown world 'castle'"));
}

TEST_CASE("The shared small_maze scenario loads with its world and a free start", "[sim][scenario]") {
  if (!real::sim::test::haveWorld("small_maze", {"scenario.yaml", "small_maze.world", "models"})) return;
  const Scenario maze = real::sim::loadScenario((kWorlds / "small_maze" / "scenario.yaml").string());
  CHECK(maze.name == "small_maze");
  CHECK(maze.bounds.max == Vec3(24, 28, 3));
  CHECK(maze.start_p_W == Vec3(2, 2, 1));
  CHECK(maze.h_fov == Approx(90 * kDeg));
  CHECK(maze.v_fov == Approx(67.5 * kDeg));
  CHECK(maze.max_range == 6.0);
  CHECK(maze.trajectory_length == 2.5);
  CHECK(maze.v_max == std::vector<double>{0.75, 1.5, 2.5});
  const real::sim::World maze_world = real::sim::loadScenarioWorld(maze);
  CHECK(maze_world.shapes.size() == 38);
  CHECK(real::sim::test::clearance(maze_world, maze.start_p_W) > 0.4);  // exact box distances
}

TEST_CASE("The shared pittsburgh_mine scenario loads with its mesh and a free start", "[sim][scenario]") {
  if (!real::sim::test::haveWorld("pittsburgh_mine",
                                  {"scenario.yaml", "pittsburgh_mine.world", "models/pittsburgh_mine/pittsburgh_mine.dae"})) {
    return;
  }
  const Scenario mine = real::sim::loadScenario((kWorlds / "pittsburgh_mine" / "scenario.yaml").string());
  CHECK(mine.bounds.min == Vec3(-12, -35, 0));
  CHECK(mine.bounds.max == Vec3(138, 35, 2.75));
  CHECK(mine.max_range == 8.0);
  CHECK(mine.v_max == std::vector<double>{2.5, 3.5});
  const real::sim::World mine_world = real::sim::loadScenarioWorld(mine);
  CHECK(mine_world.triangles.size() == 13834);
  // The mesh start is free: no surface within 0.4 m in 500 seeded random directions.
  const real::sim::RayCaster caster(mine_world);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g;
  for (int i = 0; i < 500; ++i) CHECK_FALSE(caster.raycast(mine.start_p_W, Vec3(g(rng), g(rng), g(rng)), 0.4).hit);
}

TEST_CASE("A scenario with a repeated, complex or deeply nested key names the file and line", "[sim][scenario]") {
  auto fails = [](const std::string& name, const std::string& yaml, const std::string& message) {
    const std::string file = writeScenario(name, yaml);
    INFO(yaml);
    REQUIRE_THROWS_WITH(real::sim::loadScenario(file), "scenario '" + file + "': " + message);
  };
  // yaml-cpp keeps both and a lookup returns the first: 0.05 would have been silently ignored.
  fails("dup_top", kGood + "resolution: 0.05\n", "key 'resolution' appears twice (lines 13 and 16); keep one");
  fails("dup_nested", goodWith("  max_range: 5\n", "  max_range: 5\n  max_range: 7\n"),
        "key 'sensor.max_range' appears twice (lines 11 and 12); keep one");
  fails("complex", "? [1, 2]\n: 3\n", "a key at line 1 is a list; keys must be plain names");
  std::string deep;
  for (int i = 0; i < 3000; ++i) deep += "a: {";
  deep += std::string(3000, '}');
  const std::string file = writeScenario("deep", deep);
  REQUIRE_THROWS_WITH(real::sim::loadScenario(file), Catch::StartsWith("scenario '" + file + "': nests deeper than"));
  // A mapping that contains itself through an alias.
  const std::string cycle = writeScenario("cycle", "world: w.world\nbounds: &b {min: *b}\n");
  REQUIRE_THROWS_WITH(real::sim::loadScenario(cycle), Catch::Contains("an alias refers to a mapping that contains it"));
  // Two bytes from which yaml-cpp 0.7 reads endless empty documents (found by fuzzing: it ran
  // out of memory before): counted to 16 and refused.
  fails("endless", ",\n", "holds 16 or more YAML documents (separated by --- at line 1); it must be one");
}

TEST_CASE("A scenario number that is not finite or absurdly large names the key and the range", "[sim][scenario]") {
  auto fails = [](const std::string& name, const std::string& yaml, const std::string& message) {
    const std::string file = writeScenario(name, yaml);
    INFO(yaml);
    REQUIRE_THROWS_WITH(real::sim::loadScenario(file), "scenario '" + file + "': " + message);
  };
  fails("nan", goodWith("resolution: 0.2", "resolution: .nan"), "key 'resolution' must be a finite number, got '.nan'");
  fails("inf_list", goodWith("max: [10, 8, 3]", "max: [10, .inf, 3]"), "key 'bounds.max[1]' must be a finite number, got '.inf'");
  // 1e300 used to reach the planner and fail there as NaN polynomial coefficients.
  fails("huge_length", goodWith("trajectory_length: 2", "trajectory_length: 1e300"),
        "Scenario.trajectory_length must be in (0, 20] m, got 1e+300");
  fails("huge_rate", goodWith("yaw_rate_max: 0.8", "yaw_rate_max: 1e300"), "Scenario.yaw_rate_max must be in (0, 10] rad/s, got 1e+300");
  fails("huge_range", goodWith("max_range: 5", "max_range: 1e6"), "Scenario.max_range must be in (0, 100] m, got 1e+06");
  fails("huge_speed", goodWith("v_max: 1.25", "v_max: [1, 1e300]"), "Scenario.v_max[1] must be in (0, 20] m/s, got 1e+300");
  fails("huge_resolution", goodWith("resolution: 0.2", "resolution: 100"), "Scenario.resolution must be in (0, 5] m, got 100");
}

TEST_CASE("A scenario whose map would exceed the voxel limit is refused with its size", "[sim][scenario]") {
  // 10 x 8 x 3 m at 0.02 m: 500 x 400 x 150 = 30 M voxels, beyond the default 4 M.
  const std::string fine = writeScenario("fine", goodWith("resolution: 0.2", "resolution: 0.02"));
  REQUIRE_THROWS_WITH(real::sim::loadScenario(fine),
                      Catch::Contains("Scenario.bounds (0, 0, 0) .. (10, 8, 3) at Scenario.resolution 0.02 m hold 30000000 voxels") &&
                          Catch::Contains("more than SimulationLimits.max_voxels = 4000000"));
  // The scenario's own limits raise it, and are read as integers >= 1.
  const Scenario raised = real::sim::loadScenario(
      writeScenario("raised", goodWith("resolution: 0.2", "resolution: 0.02") + "limits: {max_voxels: 30000000, max_triangles: 5}\n"));
  CHECK(raised.limits.max_voxels == 30000000);
  CHECK(raised.limits.max_triangles == 5);
  const std::string bad = writeScenario("bad_limit", kGood + "limits: {max_voxels: 2.5}\n");
  REQUIRE_THROWS_WITH(real::sim::loadScenario(bad), Catch::Contains("key 'limits.max_voxels' must be an integer >= 1, got '2.5'"));
  const std::string typo = writeScenario("typo_limit", kGood + "limits: {max_voxel: 5}\n");
  REQUIRE_THROWS_WITH(real::sim::loadScenario(typo), Catch::Contains("key 'limits.max_voxel' is unknown"));
  // Huge bounds saturate instead of wrapping around to a small count.
  Scenario s;
  s.world = "builtin:maze";
  s.bounds.max = Vec3(1e300, 1e300, 1e300);
  REQUIRE_THROWS_WITH(s.validate(), Catch::Contains("hold more than 1.8e19 voxels"));
  CHECK(real::sim::voxelCount(real::Aabb{Vec3(0, 0, 0), Vec3(1e300, 1e300, 1)}, 0.1) == SIZE_MAX);
  CHECK(real::sim::voxelCount(real::Aabb{Vec3(0, 0, 0), Vec3(24, 28, 3)}, 0.3) == 80u * 93u * 10u);  // as the map counts: centres in V
}

TEST_CASE("A scenario's triangle limit reaches the world loader", "[sim][scenario]") {
  const std::string file = writeScenario("few_triangles", kGood + "limits: {max_triangles: 11}\n");
  const fs::path dir = fs::path(file).parent_path();
  std::ofstream(dir / "w.world") << "<sdf version='1.6'><world name='w'><model name='m'><static>true</static><link "
                                    "name='l'><collision name='c'><geometry><box><size>1 1 1</size></box></geometry>"
                                    "</collision></link></model></world></sdf>";
  const Scenario s = real::sim::loadScenario(file);
  REQUIRE_THROWS_WITH(real::sim::loadScenarioWorld(s), Catch::Contains("brings the world to 12 triangles") &&
                                                          Catch::Contains("SimulationLimits.max_triangles = 11"));
  Scenario enough = s;
  enough.limits.max_triangles = 12;
  CHECK(real::sim::loadScenarioWorld(enough).triangles.size() == 12);
}
