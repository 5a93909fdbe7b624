#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "real/core/types.hpp"

namespace real::tool {

/// Where the vehicle starts: position and heading in the world frame W.
struct StartPose {
  Vec3 p_W = Vec3::Zero();  ///< [m]
  double yaw = 0.0;         ///< [rad] about +z
};

/// The planners `--planner` accepts, in the order the help text lists them.
const std::vector<std::string>& plannerNames();

/// One exploration run, as `real-explore run` was asked for it. Every value is validated by
/// parseCommandLine(); the simulation loop can rely on it (files exist, numbers finite, ...).
struct RunRequest {
  std::optional<std::string> scenario_path;  ///< --scenario: a scenario.yaml
  std::optional<std::string> world_path;     ///< --world: an SDF world file (overrides the scenario's) or "builtin:<name>"
  std::vector<std::string> model_paths;      ///< --model-path, repeatable: model:// search dirs
  std::optional<Aabb> bounds;                ///< [m] --bounds: exploration volume V
  std::optional<StartPose> start;            ///< --start x,y,z,yaw
  /// [m/s] --vmax; absent: the scenario's speed when it lists one, else the --config file's
  /// v_max, else ExplorerOptions' (plannerOptions() in scenario_request.hpp resolves it).
  std::optional<double> v_max;
  std::string planner = "real";              ///< --planner, one of plannerNames()
  std::uint64_t seed = 1;                    ///< --seed: drift and sensor noise seed
  double max_time_s = 1200.0;                ///< [s] --max-time, simulated seconds
  std::optional<std::string> config_path;    ///< --config: planner options YAML
  bool perfect_odometry = false;             ///< --perfect-odometry: no drift
  /// --odometry-frame: the planner flies in the estimator's odometry frame, which loop
  /// closures never move (sim::PlannerFrame::Odometry); default: the loop-corrected estimate.
  bool odometry_frame = false;
  /// [s] --tracking-lag TAU: the vehicle follows the setpoints through a first-order lag of
  /// time constant TAU, yaw limited to the planner's yaw rate (sim::SimulationOptions::vehicle);
  /// default: exactly.
  std::optional<double> tracking_lag_s;
  /// --max-triangles / --max-voxels: the scenario's sim::SimulationLimits, overridden.
  std::optional<std::size_t> max_triangles, max_voxels;
  /// --log FILE: the planner's diagnostic lines, each with its simulated time, go to FILE ("-":
  /// standard error); default: nowhere.
  std::optional<std::string> log_path;
  /// --place-recognition: which revisits close a loop in the simulated estimator, "model"
  /// (sim::PlaceRecognitionRule::Model, the default) or "always" (the former always-detect rule).
  std::string place_recognition = "model";
  bool replay = true;                        ///< write replay.html (--no-replay: not, and record nothing for it)
  double replay_rate_hz = 1.0;               ///< [Hz] --replay-rate: replay frames per simulated second
  std::string out_dir;                       ///< --out; empty: defaultRunDir() once v_max is known
  bool quiet = false;                        ///< --quiet: nothing but errors
  /// --force: write into a non-empty --out that holds no earlier run of this command.
  bool force = false;

  /// Built-in maze when neither --scenario nor --world is given.
  bool usesBuiltinWorld() const { return !scenario_path && !world_path; }
  /// The real::sim::builtinWorld() name to run: "maze" without --scenario and --world, NAME
  /// for --world builtin:NAME, nullopt when the world comes from a file.
  std::optional<std::string> builtinWorldName() const;
};

/// A sweep over planners x speeds x seeds 1..runs, as `real-explore bench` was asked for it.
struct BenchRequest {
  RunRequest base;  ///< the world options shared by every run (v_max, planner, seed, out unused)
  /// [m/s] --vmax a,b,c, no two alike; empty: the --config file's v_max when it sets one, else
  /// the scenario's speeds (benchSpeeds() in scenario_request.hpp resolves it).
  std::vector<double> v_max_list;
  std::vector<std::string> planners{"real", "real-nolc"};    ///< --planners a,b
  int runs = 10;                                             ///< --runs N: seeds 1..N
  int jobs = 1;                                              ///< --jobs J: runs at once
  std::string out_dir;                                       ///< --out, or defaultBenchDir()
  bool quiet = false;                                        ///< --quiet
  bool force = false;      ///< --force: write into a non-empty --out, running every run again
  bool list_jobs = false;  ///< --list-jobs: print one `run` command per run instead of running them
  /// --resume DIR: the sweep saved in DIR/bench.json, skipping the runs already complete.
  std::optional<std::string> resume_dir;
  /// --collect DIR: only results.csv, table.md and ape.png from DIR's run folders.
  std::optional<std::string> collect_dir;
};

/// The world's short name used in folder names and metrics.json: the scenario's folder name
/// for `.../NAME/scenario.yaml`, else the file's stem; "builtin_<name>" for a built-in world
/// ("builtin_maze" without --scenario and --world).
std::string worldName(const RunRequest& request);

/// `real-explore-<world>-<planner>-v<vmax>-s<seed>`, e.g. `real-explore-small_maze-real-v1.5-s1`.
std::string defaultRunDir(const RunRequest& request);
/// `real-explore-bench-<world>`.
std::string defaultBenchDir(const RunRequest& base);

/// `%g` without locale surprises: 1.5 -> "1.5", 0.75 -> "0.75", 2 -> "2".
std::string formatNumber(double value);

/// What the command line asked for.
struct CommandLine {
  enum class Kind { Run, Bench, Help };
  Kind kind = Kind::Help;
  RunRequest run;      ///< when kind == Run
  BenchRequest bench;  ///< when kind == Bench
  std::string help;    ///< when kind == Help: the text to print
};

/// Parses `real-explore [run|bench] ...` (argv[0] is the program name). No arguments at all
/// means `run` with defaults. Throws real::Error whose message names the flag and the bad
/// value ("--vmax must be a number > 0, got 'abc'"); the caller maps that to exit status 2.
CommandLine parseCommandLine(const std::vector<std::string>& args);

/// The `run` arguments that reproduce `request` (for bench's child processes); parsing them
/// gives back an equal request, file and folder paths made absolute.
std::vector<std::string> toRunArguments(const RunRequest& request);

/// The `run` arguments that define what a run computes: toRunArguments() without --out, --quiet
/// and --force. Two requests with equal canonical arguments give the same results (but for
/// wall-clock times); command.txt in a run's folder holds them.
std::vector<std::string> canonicalRunArguments(const RunRequest& request);

/// The arguments `bench` needs to recreate `bench`'s sweep (saved in bench.json): the world
/// flags, --planners, --vmax (which must be resolved) and --runs; no --out, --jobs or --quiet.
std::vector<std::string> canonicalBenchArguments(const BenchRequest& bench);

/// `text` quoted for a POSIX shell when it holds anything but letters, digits and `_./:=,+-@%`.
std::string shellQuote(const std::string& text);
/// The words quoted by shellQuote() and joined by spaces: one command line.
std::string shellJoin(const std::vector<std::string>& words);

}  // namespace real::tool
