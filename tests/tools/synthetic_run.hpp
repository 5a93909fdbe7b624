#pragma once

#include "real-explore/run_one.hpp"

namespace real::tool::test {

/// A deterministic stand-in for the simulation loop: a serpentine flight through a small
/// hand-built maze (GridMap), its drift, loop closures and timeline, all derived from the
/// request. Outcomes for bench tests: planner "nbvp" with seed 2 gets stuck, planner
/// "nearest-frontier" with seed 3 collides, and any run longer than --max-time times out.
/// It stops as Outcome::Interrupted once interruptSignal() is set. With the environment variable
/// REAL_SYNTHETIC_PACE = w it takes w wall seconds per simulated second, and first prints
/// "synthetic loop: flying" to standard error, so that a test can interrupt it mid-run.
sim::RunRecord syntheticRun(const RunRequest& request, const ProgressCallback& progress);

/// The exploration time syntheticRun() gives a run that completes [s].
double syntheticExplorationTime(const std::string& planner, std::uint64_t seed, double v_max);

}  // namespace real::tool::test
