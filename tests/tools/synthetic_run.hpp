#pragma once

#include "real-explore/run_one.hpp"

namespace real::tool::test {

/// A deterministic stand-in for the simulation loop: a serpentine flight through a small
/// hand-built maze (GridMap), its drift, loop closures and timeline, all derived from the
/// request. Outcomes for bench tests: planner "nbvp" with seed 2 gets stuck, planner
/// "nearest-frontier" with seed 3 collides, and any run longer than --max-time times out.
sim::RunRecord syntheticRun(const RunRequest& request, const ProgressCallback& progress);

/// The exploration time syntheticRun() gives a run that completes [s].
double syntheticExplorationTime(const std::string& planner, std::uint64_t seed, double v_max);

}  // namespace real::tool::test
