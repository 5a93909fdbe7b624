#pragma once

#include <functional>

#include "real-explore/cli.hpp"
#include "real-explore/progress.hpp"
#include "real/sim/run_record.hpp"

namespace real::tool {

/// The simulation loop's signature: run one exploration as `request` says (world, bounds,
/// start, v_max, planner, seed, max time, config, odometry), call `progress` as it goes, and
/// return everything measured. Throws real::Error for bad input files (exit status 2). It
/// writes nothing: the tool writes request.out_dir from the returned RunRecord (report.hpp).
/// It ends early as Outcome::Interrupted once interruptSignal() (signals.hpp) is set.
using RunOneFn = std::function<sim::RunRecord(const RunRequest& request, const ProgressCallback& progress)>;

/// The loop the real-explore executable calls (defined in tools/real-explore/run_one.cpp).
sim::RunRecord runOne(const RunRequest& request, const ProgressCallback& progress);

}  // namespace real::tool
