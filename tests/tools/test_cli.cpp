#include <catch2/catch.hpp>

#include <fstream>

#include "real-explore/cli.hpp"
#include "real/core/error.hpp"
#include "tool_test_util.hpp"

using namespace real;
using namespace real::tool;
using Catch::Matchers::Contains;

namespace {

CommandLine parse(std::vector<std::string> args) {
  args.insert(args.begin(), "real-explore");
  return parseCommandLine(args);
}

}  // namespace

TEST_CASE("No arguments run the built-in maze with defaults into a named folder", "[tool][cli]") {
  const CommandLine cl = parse({});
  REQUIRE(cl.kind == CommandLine::Kind::Run);
  CHECK(cl.run.usesBuiltinWorld());
  CHECK(cl.run.planner == "real");
  CHECK_FALSE(cl.run.v_max);  // the scenario's, the --config file's or ExplorerOptions' (runCommand decides)
  CHECK(cl.run.seed == 1);
  CHECK_FALSE(cl.run.quiet);
  CHECK_FALSE(cl.run.force);
  CHECK(cl.run.out_dir.empty());  // named once v_max is known
  RunRequest r = cl.run;
  r.v_max = 1.5;
  CHECK(defaultRunDir(r) == "real-explore-builtin_maze-real-v1.5-s1");
}

TEST_CASE("Every run flag lands in RunRequest", "[tool][cli]") {
  const auto dir = test::freshDir("cli_flags");
  std::filesystem::create_directories(dir / "small_maze" / "models");
  std::filesystem::create_directories(dir / "more_models");
  std::ofstream(dir / "small_maze" / "scenario.yaml") << "world: x\n";
  std::ofstream(dir / "planner.yaml") << "{}\n";
  const CommandLine cl =
      parse({"run", "--scenario", (dir / "small_maze" / "scenario.yaml").string(), "--model-path",
             (dir / "small_maze" / "models").string(), "--model-path", (dir / "more_models").string(), "--bounds",
             "0,0,0,24,28,3", "--start", "2,2,1,0.5", "--vmax", "0.75", "--planner", "nbvp", "--seed", "7",
             "--max-time", "300", "--config", (dir / "planner.yaml").string(), "--perfect-odometry", "--odometry-frame", "--tracking-lag", "0.25", "--place-recognition", "always", "--quiet"});
  REQUIRE(cl.kind == CommandLine::Kind::Run);
  const RunRequest& r = cl.run;
  CHECK(r.scenario_path == (dir / "small_maze" / "scenario.yaml").string());
  REQUIRE(r.model_paths.size() == 2);
  CHECK(r.model_paths[1] == (dir / "more_models").string());
  REQUIRE(r.bounds);
  CHECK(r.bounds->min == Vec3(0, 0, 0));
  CHECK(r.bounds->max == Vec3(24, 28, 3));
  REQUIRE(r.start);
  CHECK(r.start->p_W == Vec3(2, 2, 1));
  CHECK(r.start->yaw == 0.5);
  CHECK(r.v_max == 0.75);
  CHECK(r.planner == "nbvp");
  CHECK(r.seed == 7);
  CHECK(r.max_time_s == 300.0);
  CHECK(r.config_path == (dir / "planner.yaml").string());
  CHECK(r.perfect_odometry);
  CHECK(r.odometry_frame);
  CHECK(r.tracking_lag_s == 0.25);
  CHECK(r.place_recognition == "always");
  CHECK(r.quiet);
  // The world is named after the scenario's folder.
  CHECK(r.out_dir.empty());
  CHECK(defaultRunDir(r) == "real-explore-small_maze-nbvp-v0.75-s7");
}

TEST_CASE("Bad values name the flag and the value", "[tool][cli]") {
  const std::vector<std::pair<std::vector<std::string>, std::vector<std::string>>> cases{
      {{"run", "--vmax", "abc"}, {"--vmax", "'abc'"}},
      {{"run", "--vmax", "0"}, {"--vmax", "'0'"}},
      {{"run", "--vmax", "nan"}, {"--vmax", "'nan'"}},
      {{"run", "--vmax", "1.5x"}, {"--vmax", "'1.5x'"}},
      {{"run", "--planner", "astar"}, {"--planner", "'astar'", "nearest-frontier"}},
      {{"run", "--seed", "-1"}, {"--seed", "'-1'"}},
      {{"run", "--seed", "1.5"}, {"--seed", "'1.5'"}},
      {{"run", "--max-time", "-5"}, {"--max-time", "'-5'"}},
      {{"run", "--tracking-lag", "-0.2"}, {"--tracking-lag", "'-0.2'"}},
      {{"run", "--place-recognition", "never"}, {"--place-recognition", "'never'", "model or always"}},
      {{"run", "--bounds", "0,0,0,1,1"}, {"--bounds", "'0,0,0,1,1'"}},
      {{"run", "--bounds", "0,0,0,1,1,-1"}, {"--bounds", "'0,0,0,1,1,-1'", "max > min"}},
      {{"run", "--start", "1,2,3"}, {"--start", "'1,2,3'"}},
      {{"run", "--bounds", "0,0,0,5,5,3", "--start", "6,1,1,0"}, {"--start", "'6,1,1,0'", "outside"}},
      {{"run", "--scenario", "/nonexistent/scenario.yaml"}, {"--scenario", "'/nonexistent/scenario.yaml'"}},
      {{"run", "--world", "/nonexistent.world"}, {"--world", "'/nonexistent.world'"}},
      {{"run", "--model-path", "/nonexistent"}, {"--model-path", "'/nonexistent'"}},
      {{"run", "--config", "/nonexistent.yaml"}, {"--config", "'/nonexistent.yaml'"}},
      {{"run", "--speed", "2"}, {"--speed"}},
      {{"walk"}, {"walk"}},
      {{"bench", "--runs", "0"}, {"--runs", "'0'"}},
      {{"bench", "--jobs", "two"}, {"--jobs", "'two'"}},
      {{"bench", "--vmax", "1,x"}, {"--vmax", "'x'"}},
      {{"bench", "--vmax", "1,,2"}, {"--vmax", "''"}},
      {{"bench", "--planners", "real,foo"}, {"--planners", "'foo'"}},
      {{"bench", "--planners", "real,real"}, {"--planners", "'real,real'"}},
      // Ranges at the flag: an absurd number never reaches the planner.
      {{"run", "--vmax", "1e300"}, {"--vmax must be a number in (0, 20] m/s", "'1e300'"}},
      {{"run", "--vmax", "21"}, {"--vmax", "'21'"}},
      {{"run", "--max-time", "1e300"}, {"--max-time", "'1e300'"}},
      {{"run", "--tracking-lag", "1e300"}, {"--tracking-lag", "'1e300'"}},
      {{"run", "--bounds", "0,0,0,1e300,8,3"}, {"--bounds", "'0,0,0,1e300,8,3'", "100000"}},
      {{"run", "--start", "2,2,1,1e300"}, {"--start", "'2,2,1,1e300'", "yaw"}},
      {{"run", "--start", "2,-2e5,1,0"}, {"--start", "'2,-2e5,1,0'"}},
      {{"bench", "--vmax", "1,1e300"}, {"--vmax", "'1e300'"}},
      // Two speeds that print alike would share one folder and give duplicate rows.
      {{"bench", "--vmax", "1.5,1.5"}, {"--vmax must be a list without repetitions", "'1.5,1.5'"}},
      {{"bench", "--vmax", "0.75,1.5,1.5000001"}, {"--vmax", "repetitions", "'0.75,1.5,1.5000001'"}},
      // --resume and --collect take the sweep from the folder.
      {{"bench", "--resume", "/nonexistent/sweep"}, {"--resume", "'/nonexistent/sweep'"}},
      {{"bench", "--resume", ".", "--vmax", "1"}, {"--resume", "cannot be combined with --vmax"}},
      {{"bench", "--collect", ".", "--jobs", "2"}, {"--collect", "cannot be combined with --jobs"}},
      {{"bench", "--collect", ".", "--resume", "."}, {"cannot be combined with --collect"}},
      {{"bench", "--resume", ".", "--force"}, {"--resume", "--force"}},
      {{"run", "--out", ""}, {"--out", "''"}},
  };
  for (const auto& [args, needles] : cases) {
    INFO(args.back());
    try {
      parse(args);
      FAIL("no error for " + args.back());
    } catch (const Error& e) {
      for (const std::string& n : needles) CHECK_THAT(e.what(), Contains(n));
    }
  }
}

TEST_CASE("A world file alone needs bounds and start", "[tool][cli]") {
  const auto dir = test::freshDir("cli_world");
  std::ofstream(dir / "maze.world") << "<sdf/>\n";
  const std::string world = (dir / "maze.world").string();
  REQUIRE_THROWS_WITH(parse({"run", "--world", world}), Contains("--world") && Contains("--bounds"));
  const CommandLine cl = parse({"run", "--world", world, "--bounds", "0,0,0,5,5,3", "--start", "1,1,1,0", "--vmax", "1.5"});
  CHECK(defaultRunDir(cl.run) == "real-explore-maze-real-v1.5-s1");
}

TEST_CASE("Built-in worlds are named builtin colon name", "[tool][cli]") {
  const CommandLine cl = parse({"run", "--world", "builtin:beams", "--seed", "2", "--vmax", "1.5"});
  CHECK(cl.run.builtinWorldName() == std::string("beams"));
  CHECK(defaultRunDir(cl.run) == "real-explore-builtin_beams-real-v1.5-s2");
  CHECK(parse({}).run.builtinWorldName() == std::string("maze"));
  REQUIRE_THROWS_WITH(parse({"run", "--world", "builtin:cave"}),
                      Contains("--world") && Contains("'builtin:cave'") && Contains("builtin:maze"));
}

TEST_CASE("Bench flags parse into lists and defaults", "[tool][cli]") {
  const CommandLine d = parse({"bench"});
  REQUIRE(d.kind == CommandLine::Kind::Bench);
  CHECK(d.bench.v_max_list.empty());  // the scenario's speeds (benchSpeeds)
  CHECK(d.bench.planners == std::vector<std::string>{"real", "real-nolc"});
  CHECK(d.bench.runs == 10);
  CHECK(d.bench.jobs == 1);
  CHECK(d.bench.out_dir == "real-explore-bench-builtin_maze");

  const CommandLine cl = parse({"bench", "--vmax", "0.75,2.5", "--planners", "nbvp,real", "--runs", "3",
                                "--jobs", "2", "--out", "sweep", "--max-time", "60", "--perfect-odometry"});
  CHECK(cl.bench.v_max_list == std::vector<double>{0.75, 2.5});
  CHECK(cl.bench.planners == std::vector<std::string>{"nbvp", "real"});
  CHECK(cl.bench.runs == 3);
  CHECK(cl.bench.jobs == 2);
  CHECK(cl.bench.out_dir == "sweep");
  CHECK(cl.bench.base.max_time_s == 60.0);
  CHECK(cl.bench.base.perfect_odometry);
  CHECK(cl.bench.base.place_recognition == "model");  // the default
  CHECK_FALSE(cl.bench.force);
  CHECK_FALSE(cl.bench.list_jobs);

  const CommandLine r = parse({"bench", "--resume", ".", "--jobs", "3", "--list-jobs"});
  CHECK(r.bench.resume_dir == std::string("."));
  CHECK(r.bench.jobs == 3);
  CHECK(r.bench.list_jobs);
  CHECK(parse({"bench", "--collect", "."}).bench.collect_dir == std::string("."));
  CHECK(parse({"bench", "--force", "--list-jobs"}).bench.force);
}

TEST_CASE("Shell quoting leaves plain words alone and survives any character", "[tool][cli]") {
  CHECK(shellJoin({"/usr/bin/real-explore", "run", "--bounds", "0,0,0,8,8,3", "--vmax", "1.5"}) ==
        "/usr/bin/real-explore run --bounds 0,0,0,8,8,3 --vmax 1.5");
  CHECK(shellQuote("out dir") == "'out dir'");
  CHECK(shellQuote("it's") == "'it'\\''s'");
  CHECK(shellQuote("") == "''");
  CHECK(shellQuote("$HOME;rm") == "'$HOME;rm'");
}

TEST_CASE("toRunArguments reproduces the request", "[tool][cli]") {
  const auto dir = test::freshDir("cli_roundtrip");
  std::ofstream(dir / "w.world") << "<sdf/>\n";
  RunRequest r;
  r.world_path = (dir / "w.world").string();
  r.model_paths = {dir.string()};
  Aabb b;
  b.min = Vec3(-1.25, 0.1, 0);
  b.max = Vec3(10.0 / 3.0, 7, 2.75);
  r.bounds = b;
  r.start = StartPose{Vec3(0.3, 0.7, 1.1), -2.0 / 3.0};
  r.v_max = 0.1 + 0.2;  // not exactly representable in few digits
  r.planner = "real-nolc";
  r.seed = 12345678901ull;
  r.max_time_s = 99.5;
  r.perfect_odometry = true;
  r.odometry_frame = true;
  r.tracking_lag_s = 1.0 / 3.0;
  r.max_triangles = 123;
  r.max_voxels = 4567;
  r.place_recognition = "always";
  r.out_dir = (dir / "out dir").string();
  r.quiet = true;
  std::vector<std::string> args = toRunArguments(r);
  args.insert(args.begin(), "real-explore");
  const RunRequest q = parseCommandLine(args).run;
  CHECK(q.world_path == r.world_path);
  CHECK(q.model_paths == r.model_paths);
  CHECK(q.bounds->min == r.bounds->min);
  CHECK(q.bounds->max == r.bounds->max);
  CHECK(q.start->p_W == r.start->p_W);
  CHECK(q.start->yaw == r.start->yaw);
  CHECK(q.v_max == r.v_max);
  CHECK(q.planner == r.planner);
  CHECK(q.seed == r.seed);
  CHECK(q.max_time_s == r.max_time_s);
  CHECK(q.perfect_odometry);
  CHECK(q.odometry_frame);
  CHECK(q.tracking_lag_s == r.tracking_lag_s);
  CHECK(q.max_triangles == r.max_triangles);
  CHECK(q.max_voxels == r.max_voxels);
  CHECK(q.place_recognition == "always");
  CHECK(q.out_dir == r.out_dir);
  CHECK(q.quiet);
  CHECK_FALSE(q.scenario_path);
  CHECK_FALSE(q.config_path);
}
