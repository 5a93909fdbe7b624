#include "real-explore/cli.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include <CLI/CLI.hpp>

#include "real/core/error.hpp"
#include "real/explorer/explorer_options.hpp"
#include "real/sim/builtin_worlds.hpp"

namespace real::tool {
namespace {

namespace fs = std::filesystem;

[[noreturn]] void bad(const std::string& flag, const std::string& what, const std::string& value) {
  throw Error(flag + " must be " + what + ", got '" + value + "'");
}

std::optional<double> toNumber(const std::string& text) {
  const char* begin = text.c_str();
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(begin, &end);
  if (text.empty() || end != begin + text.size() || errno == ERANGE || !std::isfinite(v)) return std::nullopt;
  return v;
}

double parseNumber(const std::string& flag, const std::string& text, const std::string& what) {
  const auto v = toNumber(text);
  if (!v) bad(flag, what, text);
  return *v;
}

double parsePositive(const std::string& flag, const std::string& text) {
  const double v = parseNumber(flag, text, "a number > 0");
  if (!(v > 0.0)) bad(flag, "a number > 0", text);
  return v;
}

/// A number in (0, max]: a flag's own range, so that an absurd value (1e300) is named at the
/// flag rather than deep in the planner.
double parsePositive(const std::string& flag, const std::string& text, double max, const std::string& unit) {
  const std::string what = "a number in (0, " + formatNumber(max) + "] " + unit;
  const double v = parseNumber(flag, text, what);
  if (!(v > 0.0) || v > max) bad(flag, what, text);
  return v;
}

// The flags' ranges (docs/usage.md, "run flags"): far beyond any sensible run, small enough that
// nothing downstream overflows or runs for ever.
constexpr double kMaxSpeed = ExplorerOptions::kMaxSpeed;  // [m/s] --vmax, the planner's own limit
constexpr double kMaxSimTime = 1e6;          // [s] --max-time, 11.6 simulated days
constexpr double kMaxTrackingLag = 10.0;     // [s] --tracking-lag
constexpr double kMaxCoordinate = 1e5;       // [m] |x|, |y|, |z| of --bounds and --start
constexpr double kTwoPi = 6.283185307179586;  // [rad] |yaw| of --start

bool withinCoordinates(const std::vector<double>& v, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    if (std::abs(v[i]) > kMaxCoordinate) return false;
  }
  return true;
}

long long parseInteger(const std::string& flag, const std::string& text, long long min,
                       const std::string& what) {
  const char* begin = text.c_str();
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(begin, &end, 10);
  if (text.empty() || end != begin + text.size() || errno == ERANGE || v < min) {
    bad(flag, what, text);
  }
  return v;
}

std::vector<std::string> splitCommas(const std::string& text) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream in(text);
  while (std::getline(in, part, ',')) parts.push_back(part);
  if (!text.empty() && text.back() == ',') parts.emplace_back();
  return parts;
}

std::vector<double> parseNumbers(const std::string& flag, const std::string& text, std::size_t n,
                                 const std::string& what) {
  const std::vector<std::string> parts = splitCommas(text);
  if (parts.size() != n) bad(flag, what, text);
  std::vector<double> values;
  for (const std::string& p : parts) {
    const auto v = toNumber(p);
    if (!v) bad(flag, what, text);  // name the whole value: which part is wrong is then visible
    values.push_back(*v);
  }
  return values;
}

std::string requireDirectory(const std::string& flag, const std::string& path) {
  if (!fs::is_directory(path)) throw Error(flag + " names no folder: '" + path + "'");
  return path;
}

std::string requireFile(const std::string& flag, const std::string& path) {
  if (!fs::is_regular_file(path)) throw Error(flag + " names no readable file: '" + path + "'");
  return path;
}

constexpr const char* kBuiltinPrefix = "builtin:";

/// A world file, or builtin:<name> with a name real::sim::builtinWorld() knows.
std::string requireWorld(const std::string& world) {
  if (world.rfind(kBuiltinPrefix, 0) != 0) return requireFile("--world", world);
  const std::string name = world.substr(std::string(kBuiltinPrefix).size());
  const auto names = sim::builtinWorldNames();
  if (std::find(names.begin(), names.end(), name) == names.end()) {
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "builtin:" : ", builtin:") + n;
    bad("--world", "a world file or one of " + list, world);
  }
  return world;
}

std::string requirePlanner(const std::string& flag, const std::string& name) {
  const auto& names = plannerNames();
  if (std::find(names.begin(), names.end(), name) == names.end()) {
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
    bad(flag, "one of " + list, name);
  }
  return name;
}

/// Options of the world, the vehicle and the replay, shared by run and bench; strings until validated.
struct WorldFlags {
  std::string scenario, world, bounds, start, max_time, config, tracking_lag, max_triangles, max_voxels,
      place_recognition = "model", replay_rate;
  std::vector<std::string> model_paths;
  bool perfect_odometry = false;
  bool odometry_frame = false;
  bool no_replay = false;
  CLI::Option* scenario_opt = nullptr;
  CLI::Option* world_opt = nullptr;
  CLI::Option* bounds_opt = nullptr;
  CLI::Option* start_opt = nullptr;
  CLI::Option* max_time_opt = nullptr;
  CLI::Option* config_opt = nullptr;
  CLI::Option* tracking_lag_opt = nullptr;
  CLI::Option* max_triangles_opt = nullptr;
  CLI::Option* max_voxels_opt = nullptr;
  CLI::Option* replay_rate_opt = nullptr;

  void add(CLI::App& app) {
    scenario_opt = app.add_option("--scenario", scenario, "scenario.yaml: world, bounds, start, sensor");
    world_opt = app.add_option("--world", world, "SDF world file, or builtin:maze / builtin:beams (overrides the scenario's world)");
    app.add_option("--model-path", model_paths, "directory searched for model:// URIs (repeatable)")
        ->allow_extra_args(false);
    bounds_opt = app.add_option("--bounds", bounds, "exploration volume xmin,ymin,zmin,xmax,ymax,zmax [m]");
    start_opt = app.add_option("--start", start, "start pose x,y,z,yaw [m, rad]");
    max_time_opt = app.add_option("--max-time", max_time, "simulated seconds before timeout (default 1200)");
    config_opt = app.add_option("--config", config, "planner options YAML");
    app.add_flag("--perfect-odometry", perfect_odometry, "estimated pose = true pose (no drift)");
    app.add_flag("--odometry-frame", odometry_frame,
                 "plan in the odometry frame, which loop closures never move (default: the corrected estimate)");
    tracking_lag_opt = app.add_option("--tracking-lag", tracking_lag,
                                      "fly the setpoints through a first-order lag of this time constant [s], yaw "
                                      "rate limited (default: exactly)");
    max_triangles_opt = app.add_option("--max-triangles", max_triangles,
                                       "refuse a world of more triangles (default: the scenario's limits, 1000000)");
    max_voxels_opt = app.add_option("--max-voxels", max_voxels,
                                    "refuse bounds holding more voxels at the resolution (default: the scenario's "
                                    "limits, 4000000)");
    app.add_option("--place-recognition", place_recognition,
                   "which revisits close a loop: model (bag-of-words recall falling with the viewpoint change, "
                   "default) or always (every revisit within 1.5 m and 0.5 rad, the former rule)");
    replay_rate_opt = app.add_option("--replay-rate", replay_rate,
                                     "frames of replay.html per simulated second [Hz] (default 1)");
    app.add_flag("--no-replay", no_replay, "write no replay.html (and record nothing for it)");
  }

  /// The first of these flags the command line gave, "" when none.
  std::string firstGiven() const {
    for (const CLI::Option* o : {scenario_opt, world_opt, bounds_opt, start_opt, max_time_opt, config_opt, tracking_lag_opt,
                                 max_triangles_opt, max_voxels_opt}) {
      if (o->count()) return o->get_name();
    }
    if (!model_paths.empty()) return "--model-path";
    if (perfect_odometry) return "--perfect-odometry";
    if (odometry_frame) return "--odometry-frame";
    return "";
  }

  void apply(RunRequest& r) const {
    if (scenario_opt->count()) r.scenario_path = requireFile("--scenario", scenario);
    if (world_opt->count()) r.world_path = requireWorld(world);
    for (const std::string& dir : model_paths) {
      if (!fs::is_directory(dir)) throw Error("--model-path names no directory: '" + dir + "'");
      r.model_paths.push_back(dir);
    }
    if (bounds_opt->count()) {
      const auto v = parseNumbers("--bounds", bounds, 6, "xmin,ymin,zmin,xmax,ymax,zmax (6 numbers)");
      if (!withinCoordinates(v, 6)) {
        bad("--bounds", "xmin,ymin,zmin,xmax,ymax,zmax with every |value| <= " + formatNumber(kMaxCoordinate) + " m", bounds);
      }
      Aabb box;
      box.min = Vec3(v[0], v[1], v[2]);
      box.max = Vec3(v[3], v[4], v[5]);
      if (!(box.max.array() > box.min.array()).all()) {
        bad("--bounds", "xmin,ymin,zmin,xmax,ymax,zmax with max > min on every axis", bounds);
      }
      r.bounds = box;
    }
    if (start_opt->count()) {
      const auto v = parseNumbers("--start", start, 4, "x,y,z,yaw (4 numbers)");
      if (!withinCoordinates(v, 3) || std::abs(v[3]) > kTwoPi) {
        bad("--start", "x,y,z,yaw with |x|, |y|, |z| <= " + formatNumber(kMaxCoordinate) + " m and |yaw| <= 2 pi", start);
      }
      r.start = StartPose{Vec3(v[0], v[1], v[2]), v[3]};
      if (r.bounds && !r.bounds->contains(r.start->p_W)) {
        throw Error("--start '" + start + "' lies outside --bounds '" + bounds + "'");
      }
    }
    if (r.world_path && !r.builtinWorldName() && !r.scenario_path && (!r.bounds || !r.start)) {
      throw Error("--world '" + *r.world_path +
                  "' without --scenario needs --bounds and --start (a world file has neither)");
    }
    if (max_time_opt->count()) r.max_time_s = parsePositive("--max-time", max_time, kMaxSimTime, "s");
    if (config_opt->count()) r.config_path = requireFile("--config", config);
    r.perfect_odometry = perfect_odometry;
    r.odometry_frame = odometry_frame;
    if (tracking_lag_opt->count()) {
      r.tracking_lag_s = parsePositive("--tracking-lag", tracking_lag, kMaxTrackingLag, "s");
    }
    if (max_triangles_opt->count()) {
      r.max_triangles = static_cast<std::size_t>(parseInteger("--max-triangles", max_triangles, 1, "an integer >= 1"));
    }
    if (max_voxels_opt->count()) {
      r.max_voxels = static_cast<std::size_t>(parseInteger("--max-voxels", max_voxels, 1, "an integer >= 1"));
    }
    if (place_recognition != "model" && place_recognition != "always") {
      bad("--place-recognition", "model or always", place_recognition);
    }
    r.place_recognition = place_recognition;
    if (replay_rate_opt->count()) {
      if (no_replay) throw Error("--replay-rate '" + replay_rate + "' and --no-replay contradict each other");
      r.replay_rate_hz = parsePositive("--replay-rate", replay_rate);
      if (r.replay_rate_hz > 100.0) bad("--replay-rate", "a rate in (0, 100] Hz", replay_rate);
    }
    r.replay = !no_replay;
  }
};

std::string exact(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

}  // namespace

const std::vector<std::string>& plannerNames() {
  static const std::vector<std::string> names{"real", "real-nolc", "nearest-frontier", "nbvp"};
  return names;
}

std::string formatNumber(double value) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%g", value);
  return buf;
}

std::optional<std::string> RunRequest::builtinWorldName() const {
  if (usesBuiltinWorld()) return std::string("maze");
  if (world_path && world_path->rfind(kBuiltinPrefix, 0) == 0) {
    return world_path->substr(std::string(kBuiltinPrefix).size());
  }
  return std::nullopt;
}

std::string worldName(const RunRequest& r) {
  if (const auto builtin = r.builtinWorldName()) return "builtin_" + *builtin;
  if (r.world_path) return fs::path(*r.world_path).stem().string();
  if (r.scenario_path) {
    const fs::path p = fs::absolute(*r.scenario_path).lexically_normal();
    if (p.filename() == "scenario.yaml" && p.has_parent_path() &&
        !p.parent_path().filename().empty()) {
      return p.parent_path().filename().string();
    }
    return p.stem().string();
  }
  return "builtin_maze";  // not reached: no scenario and no world is the built-in maze
}

std::string defaultRunDir(const RunRequest& r) {
  detail::require(r.v_max.has_value(), "defaultRunDir needs the run's v_max (plannerOptions() resolves it)");
  return "real-explore-" + worldName(r) + "-" + r.planner + "-v" + formatNumber(*r.v_max) + "-s" +
         std::to_string(r.seed);
}

std::string defaultBenchDir(const RunRequest& base) { return "real-explore-bench-" + worldName(base); }

CommandLine parseCommandLine(const std::vector<std::string>& args_in) {
  std::vector<std::string> args = args_in;
  if (args.size() <= 1) args = {args.empty() ? "real-explore" : args[0], "run"};
  const std::string& command = args[1];
  if (command != "run" && command != "bench" && !command.empty() && command[0] != '-') {
    throw Error("unknown command '" + command + "': use 'run' or 'bench'");
  }

  CLI::App app{"real-explore: autonomous exploration with REAL in a headless simulator", "real-explore"};
  app.require_subcommand(1, 1);

  CLI::App* run = app.add_subcommand("run", "one exploration run");
  WorldFlags run_world;
  run_world.add(*run);
  std::string vmax, planner = "real", seed, out, log;
  bool quiet = false, force = false;
  CLI::Option* vmax_opt = run->add_option("--vmax", vmax, "maximum speed v_max [m/s] (default: the scenario's, the --config file's, else 1.5)");
  run->add_option("--planner", planner, "real, real-nolc, nearest-frontier or nbvp (default real)");
  CLI::Option* seed_opt = run->add_option("--seed", seed, "random seed (default 1)");
  CLI::Option* out_opt = run->add_option("--out", out, "output folder (default real-explore-<world>-<planner>-v<vmax>-s<seed>)");
  run->add_flag("--force", force, "write into a non-empty --out that holds no earlier run of this command");
  run->add_flag("--quiet", quiet, "print nothing but errors");
  CLI::Option* log_opt = run->add_option("--log", log, "write the planner's diagnostic lines to this file (- for standard error)");

  CLI::App* bench = app.add_subcommand("bench", "a sweep: planners x speeds x seeds, as child processes");
  WorldFlags bench_world;
  bench_world.add(*bench);
  std::string b_vmax, b_planners, b_runs, b_jobs, b_out, b_resume, b_collect;
  bool b_quiet = false, b_force = false, b_list = false;
  CLI::Option* b_vmax_opt = bench->add_option("--vmax", b_vmax, "speeds [m/s] (default: the scenario's)");
  CLI::Option* b_planners_opt = bench->add_option("--planners", b_planners, "planners (default real,real-nolc)");
  CLI::Option* b_runs_opt = bench->add_option("--runs", b_runs, "seeds 1..N per planner and speed (default 10)");
  CLI::Option* b_jobs_opt = bench->add_option("--jobs", b_jobs, "runs in parallel (default 1)");
  CLI::Option* b_out_opt = bench->add_option("--out", b_out, "output folder (default real-explore-bench-<world>)");
  CLI::Option* b_resume_opt = bench->add_option("--resume", b_resume, "finish the sweep in this folder, skipping complete runs");
  CLI::Option* b_collect_opt = bench->add_option("--collect", b_collect, "write results.csv, table.md, ape.png from this folder's runs");
  bench->add_flag("--list-jobs", b_list, "print one self-contained 'real-explore run' command per run, run nothing");
  bench->add_flag("--force", b_force, "write into a non-empty --out, running every run again");
  bench->add_flag("--quiet", b_quiet, "print nothing but errors");

  std::vector<std::string> rest(args.rbegin(), args.rend() - 1);  // CLI11 wants them reversed
  CommandLine cl;
  try {
    app.parse(rest);
  } catch (const CLI::CallForHelp&) {
    cl.kind = CommandLine::Kind::Help;
    cl.help = run->parsed() ? run->help() : bench->parsed() ? bench->help() : app.help();
    return cl;
  } catch (const CLI::ParseError& e) {
    throw Error(std::string("bad command line: ") + e.what());
  }

  if (run->parsed()) {
    cl.kind = CommandLine::Kind::Run;
    RunRequest& r = cl.run;
    run_world.apply(r);
    if (vmax_opt->count()) r.v_max = parsePositive("--vmax", vmax, kMaxSpeed, "m/s");
    r.planner = requirePlanner("--planner", planner);
    if (seed_opt->count()) {
      r.seed = static_cast<std::uint64_t>(parseInteger("--seed", seed, 0, "an integer >= 0"));
    }
    r.quiet = quiet;
    r.force = force;
    if (log_opt->count()) {
      if (log.empty()) bad("--log", "a file name, or - for standard error", log);
      r.log_path = log;
    }
    if (out_opt->count()) {
      if (out.empty()) bad("--out", "a folder name", out);
      r.out_dir = out;
    }
    return cl;
  }

  cl.kind = CommandLine::Kind::Bench;
  BenchRequest& b = cl.bench;
  b.quiet = b_quiet;
  b.force = b_force;
  b.list_jobs = b_list;
  if (b_jobs_opt->count()) b.jobs = static_cast<int>(parseInteger("--jobs", b_jobs, 1, "an integer >= 1"));
  if (b.jobs > 1024) bad("--jobs", "at most 1024", b_jobs);
  if (b_resume_opt->count() || b_collect_opt->count()) {
    // The sweep comes from the folder's bench.json: a flag that would change it is an error.
    const std::string flag = b_resume_opt->count() ? "--resume" : "--collect";
    std::string other = bench_world.firstGiven();
    for (const CLI::Option* o : {b_vmax_opt, b_planners_opt, b_runs_opt, b_out_opt}) {
      if (other.empty() && o->count()) other = o->get_name();
    }
    if (other.empty() && b_force) other = "--force";
    if (b_resume_opt->count() && b_collect_opt->count()) other = "--collect";
    if (b_collect_opt->count() && other.empty() && b_list) other = "--list-jobs";
    if (b_collect_opt->count() && other.empty() && b_jobs_opt->count()) other = "--jobs";
    if (!other.empty()) {
      throw Error(flag + " takes the sweep from DIR/bench.json and cannot be combined with " + other);
    }
    if (b_resume_opt->count()) {
      b.resume_dir = requireDirectory("--resume", b_resume);
      b.out_dir = b_resume;
    } else {
      b.collect_dir = requireDirectory("--collect", b_collect);
      b.out_dir = b_collect;
    }
    return cl;
  }
  bench_world.apply(b.base);
  if (b_vmax_opt->count()) {
    for (const std::string& v : splitCommas(b_vmax)) {
      const double speed = parsePositive("--vmax", v, kMaxSpeed, "m/s");
      for (double earlier : b.v_max_list) {
        // Equal as printed means one folder for both (runs/<planner>-v<vmax>-s<seed>).
        if (formatNumber(earlier) == formatNumber(speed)) {
          bad("--vmax", "a list without repetitions (" + formatNumber(speed) + " m/s appears twice)", b_vmax);
        }
      }
      b.v_max_list.push_back(speed);
    }
    if (b.v_max_list.empty()) bad("--vmax", "a list of numbers > 0", b_vmax);
  }
  if (b_planners_opt->count()) {
    b.planners.clear();
    for (const std::string& p : splitCommas(b_planners)) {
      requirePlanner("--planners", p);
      if (std::find(b.planners.begin(), b.planners.end(), p) != b.planners.end()) {
        bad("--planners", "a list without repetitions", b_planners);
      }
      b.planners.push_back(p);
    }
    if (b.planners.empty()) bad("--planners", "a list of planners", b_planners);
  }
  if (b_runs_opt->count()) b.runs = static_cast<int>(parseInteger("--runs", b_runs, 1, "an integer >= 1"));
  if (b.runs > 100000) bad("--runs", "at most 100000", b_runs);
  b.out_dir = b_out_opt->count() ? b_out : defaultBenchDir(b.base);
  if (b.out_dir.empty()) bad("--out", "a folder name", b_out);
  return cl;
}

namespace {

std::string absolutePath(const std::string& path) { return fs::absolute(path).lexically_normal().string(); }

/// The world flags of `r` (shared by run and bench), paths absolute.
std::vector<std::string> worldArguments(const RunRequest& r) {
  std::vector<std::string> a;
  const auto add = [&a](const std::string& flag, const std::string& value) {
    a.push_back(flag);
    a.push_back(value);
  };
  if (r.scenario_path) add("--scenario", absolutePath(*r.scenario_path));
  if (r.world_path) add("--world", r.builtinWorldName() ? *r.world_path : absolutePath(*r.world_path));
  for (const std::string& dir : r.model_paths) add("--model-path", absolutePath(dir));
  if (r.bounds) {
    const Aabb& b = *r.bounds;
    add("--bounds", exact(b.min.x()) + "," + exact(b.min.y()) + "," + exact(b.min.z()) + "," +
                        exact(b.max.x()) + "," + exact(b.max.y()) + "," + exact(b.max.z()));
  }
  if (r.start) {
    const StartPose& s = *r.start;
    add("--start", exact(s.p_W.x()) + "," + exact(s.p_W.y()) + "," + exact(s.p_W.z()) + "," + exact(s.yaw));
  }
  add("--max-time", exact(r.max_time_s));
  if (r.config_path) add("--config", absolutePath(*r.config_path));
  if (r.perfect_odometry) a.push_back("--perfect-odometry");
  if (r.odometry_frame) a.push_back("--odometry-frame");
  if (r.tracking_lag_s) add("--tracking-lag", exact(*r.tracking_lag_s));
  if (r.max_triangles) add("--max-triangles", std::to_string(*r.max_triangles));
  if (r.max_voxels) add("--max-voxels", std::to_string(*r.max_voxels));
  add("--place-recognition", r.place_recognition);
  if (r.replay) {
    add("--replay-rate", exact(r.replay_rate_hz));
  } else {
    a.push_back("--no-replay");
  }
  return a;
}

}  // namespace

std::vector<std::string> canonicalRunArguments(const RunRequest& r) {
  std::vector<std::string> a{"run"};
  const std::vector<std::string> world = worldArguments(r);
  a.insert(a.end(), world.begin(), world.end());
  if (r.v_max) {
    a.push_back("--vmax");
    a.push_back(exact(*r.v_max));
  }
  a.insert(a.end(), {"--planner", r.planner, "--seed", std::to_string(r.seed)});
  return a;
}

std::vector<std::string> toRunArguments(const RunRequest& r) {
  std::vector<std::string> a = canonicalRunArguments(r);
  if (!r.out_dir.empty()) a.insert(a.end(), {"--out", absolutePath(r.out_dir)});
  if (r.force) a.push_back("--force");
  if (r.quiet) a.push_back("--quiet");
  return a;
}

std::vector<std::string> canonicalBenchArguments(const BenchRequest& b) {
  detail::require(!b.v_max_list.empty(), "canonicalBenchArguments needs the sweep's speeds (benchSpeeds() resolves them)");
  std::vector<std::string> a{"bench"};
  const std::vector<std::string> world = worldArguments(b.base);
  a.insert(a.end(), world.begin(), world.end());
  std::string planners, speeds;
  for (const std::string& p : b.planners) planners += (planners.empty() ? "" : ",") + p;
  for (double v : b.v_max_list) speeds += (speeds.empty() ? "" : ",") + exact(v);
  a.insert(a.end(), {"--planners", planners, "--vmax", speeds, "--runs", std::to_string(b.runs)});
  return a;
}

std::string shellQuote(const std::string& text) {
  const bool plain = !text.empty() && std::all_of(text.begin(), text.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || std::string("_./:=,+-@%").find(c) != std::string::npos;
  });
  if (plain) return text;
  std::string q = "'";
  for (char c : text) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string shellJoin(const std::vector<std::string>& words) {
  std::string line;
  for (const std::string& w : words) line += (line.empty() ? "" : " ") + shellQuote(w);
  return line;
}

}  // namespace real::tool
