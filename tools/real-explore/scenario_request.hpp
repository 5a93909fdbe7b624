#pragma once

#include "real-explore/cli.hpp"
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
///    v_max becomes the single --vmax;
///  - the name is worldName(request).
/// Throws real::Error naming the file, key or field when the scenario cannot be read or the
/// result fails Scenario::validate() (e.g. a --start outside the scenario's bounds).
sim::Scenario resolveScenario(const RunRequest& request);

}  // namespace real::tool
