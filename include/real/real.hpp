#pragma once

/// Umbrella header of the real library: everything a host needs to embed the planner.
/// (The simulator, real::sim, has its own headers under real/sim/ and is not included here.)

#include "real/core/error.hpp"
#include "real/core/types.hpp"
#include "real/map/depth_image.hpp"
#include "real/map/grid_map.hpp"
#include "real/map/map_view.hpp"
#include "real/planning/astar.hpp"
#include "real/planning/global_planner.hpp"
#include "real/planning/loop_closing.hpp"
#include "real/planning/pose_graph.hpp"
#include "real/trajectory/braking.hpp"
#include "real/trajectory/min_snap_segment.hpp"
#include "real/trajectory/peacock_bank.hpp"
#include "real/trajectory/polynomial.hpp"
#include "real/trajectory/refinement.hpp"
#include "real/trajectory/trajectory.hpp"
#include "real/version.hpp"

namespace real {

/// The library's version as compiled into the binary (compare with REAL_VERSION_STRING to
/// detect a header / library mismatch).
const char* versionString();

}  // namespace real
