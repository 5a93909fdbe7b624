#pragma once

#include <optional>
#include <string>
#include <vector>

#include "real-explore/cli.hpp"
#include "real/explorer/explorer_options.hpp"
#include "real/baselines/options_yaml.hpp"
#include "real/sim/scenario.hpp"

namespace real::tool {

/// The scenario a run request describes, overrides applied, for the simulation loop
/// (then `real::sim::loadScenarioWorld(scenario)` gives its World):
///  - the base: loadScenario(--scenario), else the built-in world's scenario (--world
///    builtin:NAME, or the maze without --scenario and --world), else Scenario's defaults for
///    a bare --world file;
///  - --world replaces the base's world (a file path made absolute, or builtin:NAME);
///  - --model-path folders come first, then the scenario's own (searched in that order);
///  - --bounds and --start replace the base's, --max-triangles and --max-voxels its limits;
///    v_max becomes the single --vmax when given;
///  - the name is worldName(request).
/// Throws real::Error naming the file, key or field when the scenario cannot be read or the
/// result fails Scenario::validate() (e.g. a --start outside the scenario's bounds).
sim::Scenario resolveScenario(const RunRequest& request);

/// The planner options a run flies with, and where its v_max came from.
struct PlannerChoice {
  ExplorerOptions explorer;
  std::optional<PlannerOptionsFile> file;  ///< the --config file, when given
  std::string v_max_from;                  ///< "--vmax", "--config 'F'", "the scenario" or "the default"
};

/// The planner options of `request` in `scenario` (resolveScenario(request)), in this order:
/// the scenario's Table I values (real::sim::scenarioExplorerOptions) and its v_max when it
/// lists exactly one speed (a list is the speeds bench sweeps); then the --config file; then
/// --vmax, only when given. Throws real::Error naming the file, or the source of v_max, when
/// the options are invalid (e.g. a speed the Peacock bank's yaw rate cannot follow), and when
/// their bounds hold more voxels at their resolution than the scenario's limits allow.
PlannerChoice plannerOptions(const RunRequest& request, const sim::Scenario& scenario);

/// The speeds `bench` sweeps, in the same order of precedence: --vmax when given; else the
/// --config file's v_max when the file sets one; else the scenario's v_max list.
std::vector<double> benchSpeeds(const BenchRequest& bench);

}  // namespace real::tool
